#!/usr/bin/env bash
# A run of `train` is fully described by its config.json: `train --config DIR/config.json` runs it again and writes
# the same episodes.csv and eval.csv, byte for byte. Settings given as flags are recorded, and a flag after
# --config overrides one setting. A run whose --checkpoint finished its last episode past train.steps records
# that, and is repeated without --checkpoint; a new run in an earlier run's --out leaves none of its records.
# Usage: train_config_rerun.sh TRAIN_PROGRAM SCRATCH_DIR
set -euo pipefail
train=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"

"$train" --env pendulum --algo mapg --heads 3 --seed 7 --steps 3000 --warmup 500 --agent.actor_hidden 32,32 \
  --noise.dt=0.01 --agent.tau 0.01 --eval-episodes 5 --sampler uniform,greedy --quiet --no-plot \
  --out "$dir/first" > "$dir/first.log"
python3 - "$dir/first/config.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
assert c["format"] == "mapg.train.config" and c["version"] == 2, c
assert c["agent"]["actor_hidden"] == [32, 32] and c["agent"]["tau"] == 0.01 and c["agent"]["heads"] == 3, c["agent"]
assert c["noise"]["type"] == "ornstein_uhlenbeck" and c["noise"]["dt"] == 0.01, c["noise"]
assert c["train"]["steps"] == 3000 and c["train"]["warmup_steps"] == 500, c["train"]
assert c["evaluation"]["samplers"] == ["uniform", "greedy"] and c["seed"] == 7, c
PY

"$train" --config "$dir/first/config.json" --quiet --no-plot --out "$dir/again" > "$dir/again.log"
for file in episodes.csv eval.csv eval-greedy.csv trace.csv; do
  cmp "$dir/first/$file" "$dir/again/$file" || { echo "$file differs in the run from config.json"; exit 1; }
done

# A flag after --config changes that setting, and the new record says so.
"$train" --config "$dir/first/config.json" --agent.tau=0.02 --quiet --no-plot --out "$dir/changed" > "$dir/changed.log"
python3 -c 'import json,sys; c=json.load(open(sys.argv[1])); assert c["agent"]["tau"] == 0.02 and c["agent"]["actor_hidden"] == [32, 32], c["agent"]' \
  "$dir/changed/config.json"
if cmp -s "$dir/first/episodes.csv" "$dir/changed/episodes.csv"; then echo "tau 0.02 gave the same episodes"; exit 1; fi

# A record's agent cannot be changed by a flag, and a version 1 record is refused; both before anything is written.
status=0; "$train" --config "$dir/first/config.json" --algo td3 --out "$dir/refused" 2> "$dir/refused.err" || status=$?
[ "$status" -eq 2 ] && grep -q "agent.name mapg" "$dir/refused.err" && [ ! -e "$dir/refused" ] ||
  { cat "$dir/refused.err"; echo "FAIL: a flag changed the record's agent (status $status)"; exit 1; }
echo '{"format": "mapg.train.config", "version": 1}' > "$dir/old.json"
status=0; "$train" --config "$dir/old.json" --out "$dir/refused" 2> "$dir/old.err" || status=$?
[ "$status" -ne 0 ] && grep -q "version 1" "$dir/old.err" && [ ! -e "$dir/refused" ] ||
  { cat "$dir/old.err"; echo "FAIL: a version 1 record was not refused (status $status)"; exit 1; }

# A preset run's record names its preset, and so does the record of the run again from it.
"$train" --env pendulum --algo ddpg --preset baselines2018 --seed 3 --steps 2000 --eval-episodes 2 --quiet --no-plot \
  --out "$dir/preset" > "$dir/preset.log"
"$train" --config "$dir/preset/config.json" --quiet --no-plot --out "$dir/preset-again" > "$dir/preset-again.log"
cmp "$dir/preset/episodes.csv" "$dir/preset-again/episodes.csv"
python3 - "$dir/preset/config.json" "$dir/preset-again/config.json" "$dir/bad-preset.json" <<'PY'
import json, sys
first, again = (json.load(open(path)) for path in sys.argv[1:3])
assert first["preset"] == "baselines2018" and again["preset"] == "baselines2018", (first["preset"], again["preset"])
first["preset"] = 5
json.dump(first, open(sys.argv[3], "w"))
PY
status=0; "$train" --config "$dir/bad-preset.json" --out "$dir/refused" 2> "$dir/bad-preset.err" || status=$?
[ "$status" -ne 0 ] && grep -q "preset: must be a preset's name or null (got 5)" "$dir/bad-preset.err" &&
  [ ! -e "$dir/refused" ] ||
  { cat "$dir/bad-preset.err"; echo "FAIL: a record's preset 5 was not refused (status $status)"; exit 1; }
# With --checkpoint a budget that ends inside an episode runs that episode to its end, and config.json says so
# (train.finish_last_episode): run again from it without --checkpoint, the run ends where the first did.
"$train" --env pendulum --algo ddpg --seed 4 --steps 1300 --warmup 500 --eval-episodes 2 --quiet --no-plot \
  --out "$dir/finished" --checkpoint "$dir/finished.ckpt" > "$dir/finished.log"
python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))["train"]; assert t["steps"] == 1300 and t["finish_last_episode"] is True, t' \
  "$dir/finished/config.json"
"$train" --config "$dir/finished/config.json" --quiet --no-plot --out "$dir/finished-again" > "$dir/finished-again.log"
for file in episodes.csv eval.csv; do
  cmp "$dir/finished/$file" "$dir/finished-again/$file" || { echo "$file differs in the finished run again"; exit 1; }
done
[ "$(tail -n 1 "$dir/finished-again/episodes.csv" | cut -d, -f2)" = 1400 ] ||
  { echo "the finished run again did not end at step 1400"; tail -n 1 "$dir/finished-again/episodes.csv"; exit 1; }

# A new run in the --out of an earlier one leaves none of the earlier run's records behind (the plot would draw
# them, rollout would roll out its agent.ckpt); files train does not write stay.
cp -r "$dir/first" "$dir/reused" && touch "$dir/reused/notes.txt"
"$train" --config "$dir/first/config.json" --seed 8 --sampler uniform --trace-episodes 0 --no-save-agent --quiet \
  --no-plot --out "$dir/reused" > "$dir/reused.log"
for file in eval-greedy.csv trace.csv agent.ckpt; do
  [ ! -e "$dir/reused/$file" ] || { echo "the new run left the earlier run's $file"; exit 1; }
done
[ -e "$dir/reused/notes.txt" ] || { echo "the new run removed a file train does not write"; exit 1; }
echo "train --config reproduced episodes.csv and eval.csv byte for byte, and kept the record's preset"
