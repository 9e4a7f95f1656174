#!/usr/bin/env bash
# A run of `train` checkpointed and resumed ends exactly like one uninterrupted run: the same episode records and the
# same evaluation. Checkpointed at step 4000 (an episode's end) and resumed to 8000; and checkpointed at the end of a
# budget that ends inside an episode (pendulum episodes are 200 steps: --steps 1300), which finishes that episode and
# saves at 1400, then resumed to 3000. Both evaluate every 1000 steps while training (evaluation.every), and the
# resumed run's eval_curve.csv is the uninterrupted run's. A3C on two threads, whose workers rarely end together,
# saves at its end too.
# A run saved at its last step and stopped before its records were written is resumed to those records, and so is a
# run of an older train (a config.json without the settings added since, a checkpoint without its label). Last, a
# run with evaluation.every has the episodes.csv and eval.csv of the same run without.
# Usage: train_resume.sh TRAIN_PROGRAM SCRATCH_DIR
set -euo pipefail
train=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
common=(--env pendulum --algo mapg --heads 3 --seed 5 --eval-episodes 5 --quiet --no-plot
  --evaluation.every 1000 --evaluation.periodic_episodes 2)

# resumed NAME FIRST SAVED TOTAL: a run to FIRST steps, saved at step SAVED, resumed to TOTAL equals one run to TOTAL.
resumed() {
  local name=$1 first=$2 saved=$3 total=$4
  "$train" "${common[@]}" --steps "$total" --out "$dir/$name-whole" > "$dir/$name-whole.log"
  "$train" "${common[@]}" --steps "$first" --out "$dir/$name-parts" --checkpoint "$dir/$name.ckpt" > "$dir/$name-first.log"
  [ -f "$dir/$name.ckpt" ] || { echo "$name: no checkpoint after $first steps:"; cat "$dir/$name-first.log"; exit 1; }
  grep -q "checkpoint: .* (step $saved)" "$dir/$name-first.log" ||
    { echo "$name: not saved at step $saved:"; cat "$dir/$name-first.log"; exit 1; }
  "$train" "${common[@]}" --steps "$total" --out "$dir/$name-parts" --resume "$dir/$name.ckpt" > "$dir/$name-second.log"
  grep -q "resuming from .* at step $saved" "$dir/$name-second.log"
  local whole resumed
  whole=$(grep '^evaluation:' "$dir/$name-whole.log")
  resumed=$(grep '^evaluation:' "$dir/$name-second.log")
  [ "$whole" = "$resumed" ] || { echo "$name: evaluation differs: '$whole' vs '$resumed'"; exit 1; }
  # Episode index, end step, length and return (columns 1-4) agree row for row; timings differ.
  diff <(cut -d, -f1-4 "$dir/$name-whole/episodes.csv") <(cut -d, -f1-4 "$dir/$name-parts/episodes.csv")
  [ "$(wc -l < "$dir/$name-whole/eval_curve.csv")" = $((total / 1000 + 1)) ] ||
    { echo "$name: not one evaluation per 1000 steps:"; cat "$dir/$name-whole/eval_curve.csv"; exit 1; }
  diff "$dir/$name-whole/eval_curve.csv" "$dir/$name-parts/eval_curve.csv"
  # summary.json names the best of those rows, the resumed run's too (it reads the rows from before its checkpoint).
  for run in whole parts; do
    /usr/bin/python3 - "$dir/$name-$run" <<'PY' || { echo "$name-$run: summary.json misnames the best evaluation"; exit 1; }
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/eval_curve.csv")))
best = max(rows, key=lambda r: float(r["mean"]))
periodic = json.load(open(sys.argv[1] + "/summary.json"))["periodic_evaluation"]
sys.exit(0 if periodic["best_step"] == int(best["step"]) and abs(periodic["best_mean"] - float(best["mean"])) < 1e-9 else 1)
PY
  done
  echo "$name: the resumed run equals the uninterrupted run: $resumed"
}
resumed boundary 4000 4000 8000
resumed inside 1300 1400 3000

"$train" --env pendulum --algo a3c --threads 2 --steps 1500 --seed 2 --eval-episodes 1 --quiet --no-plot \
  --out "$dir/a3c" --checkpoint "$dir/a3c.ckpt" > "$dir/a3c.log"
[ -f "$dir/a3c.ckpt" ] || { echo "A3C on two threads saved no checkpoint:"; cat "$dir/a3c.log"; exit 1; }
grep -q "checkpoint: .*a3c.ckpt (step [0-9]*)" "$dir/a3c.log"
echo "A3C on two threads: $(grep '^checkpoint:' "$dir/a3c.log")"

# A run saved at the step its training ends (here every 1000 steps, at an episode's end) and stopped before its
# records were written, as by a kill during the evaluation: resumed, it trains nothing more and records what the
# uninterrupted run recorded.
ended=(--env pendulum --algo ddpg --steps 4000 --seed 3 --eval-episodes 3 --quiet --no-plot --evaluation.every 1000
  --evaluation.periodic_episodes 2)
"$train" "${ended[@]}" --out "$dir/ended-whole" > "$dir/ended-whole.log"
"$train" "${ended[@]}" --out "$dir/ended" --checkpoint "$dir/ended.ckpt" --no-final-checkpoint --checkpoint-every 1000 \
  > /dev/null
rm "$dir/ended/summary.json" "$dir/ended/eval.csv"
"$train" "${ended[@]}" --out "$dir/ended" --checkpoint "$dir/ended.ckpt" --no-final-checkpoint --checkpoint-every 1000 \
  --resume "$dir/ended.ckpt" > "$dir/ended.log" || { cat "$dir/ended.log"; echo "the ended run was not resumed"; exit 1; }
grep -q "resuming from .* at step 4000" "$dir/ended.log" && grep -q "nothing is left to train" "$dir/ended.log" ||
  { cat "$dir/ended.log"; echo "the ended run did not resume at step 4000 without training"; exit 1; }
for f in episodes.csv eval.csv eval_curve.csv; do
  cmp -s "$dir/ended-whole/$f" "$dir/ended/$f" || { echo "the ended run's resumed $f differs"; exit 1; }
done
[ -f "$dir/ended/summary.json" ] || { echo "the ended run's resume wrote no summary.json"; exit 1; }
echo "a run saved at its last step and stopped before its records: resumed, $(grep '^evaluation:' "$dir/ended.log")"

# A run saved by an older train resumes: its config.json predates the settings added since, which read as their
# defaults, and its checkpoint has no label with the run's settings, so it is taken on config.json's word.
"$train" "${common[@]}" --steps 2000 --out "$dir/older" --checkpoint "$dir/older.ckpt" > /dev/null
/usr/bin/python3 - "$dir/older/config.json" "$dir/older.ckpt" <<'PY'
import json, struct, sys
config = json.load(open(sys.argv[1]))
del config["agent"]["simultaneous_gradients"], config["train"]["finish_last_episode"]
json.dump(config, open(sys.argv[1], "w"), indent=2)
data = open(sys.argv[2], "rb").read()
size = struct.unpack("<I", data[12:16])[0]
lines = data[16:16 + size].decode().split("\n")
assert any(line.startswith("label=") for line in lines)
header = "".join(line + "\n" for line in lines if line and not line.startswith("label="))
body = data[:12] + struct.pack("<I", len(header)) + header.encode() + data[16 + size:-8]
checksum = 0xcbf29ce484222325  # FNV-1a of everything before it, as train/checkpoint.hpp writes it
for byte in body:
    checksum = ((checksum ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
open(sys.argv[2], "wb").write(body + struct.pack("<Q", checksum))
PY
"$train" "${common[@]}" --steps 3000 --out "$dir/older" --resume "$dir/older.ckpt" > "$dir/older.log" 2>&1 ||
  { cat "$dir/older.log"; echo "a run of an older train was not resumed"; exit 1; }
grep -q "resuming from .* at step 2000" "$dir/older.log" || { cat "$dir/older.log"; exit 1; }
echo "a run of an older train, without the settings added since and its checkpoint's label: resumed"

# The evaluations while training leave the run as it is: the same episodes and final evaluation as without them.
plain=(--env pendulum --algo ddpg --steps 2000 --seed 3 --eval-episodes 3 --quiet --no-plot)
"$train" "${plain[@]}" --out "$dir/no-curve" > /dev/null
"$train" "${plain[@]}" --evaluation.every 500 --evaluation.periodic_episodes 2 --out "$dir/curve" > /dev/null
for f in episodes.csv eval.csv; do
  cmp -s "$dir/no-curve/$f" "$dir/curve/$f" || { echo "evaluation.every changed $f"; exit 1; }
done
[ "$(wc -l < "$dir/curve/eval_curve.csv")" = 5 ] || { echo "not 4 evaluations in 2000 steps"; exit 1; }
echo "evaluations while training: the run's episodes and evaluation unchanged"
