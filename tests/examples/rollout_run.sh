#!/usr/bin/env bash
# rollout --run DIR (train/rollout_run.hpp):
#   1. a run keeps its agent (DIR/agent.ckpt, without the replay), and rolling it out with the run's seed and first
#      sampler reproduces the run's evaluation returns exactly, one CSV row per step with the executed head;
#   2. every sampler: fixed:k executes head k at every step, and a multi-head agent records the heads' action σ;
#   3. other algorithms and envs: A3C on the pendulum, TD3 on the racing simulator, whose steps --video and --frames
#      draw from above; on Hopper the CSV has the joint positions, and --frames draws one picture per step;
#   4. refused with a message, writing no CSV: a run saved with --no-save-agent, a directory without a run, a
#      config.json that does not fit the checkpoint or does not name its env, a fixed head the agent does not have,
#      frames of a run on the pendulum.
# Usage: rollout_run.sh TRAIN_PROGRAM ROLLOUT_PROGRAM SCRATCH_DIR
set -euo pipefail
train=$1
rollout=$2
dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
quiet=(--quiet --no-plot)
# column FILE NAME: the values of CSV column NAME, one per line.
column() { /usr/bin/python3 -c 'import csv, sys; [print(r[sys.argv[2]]) for r in csv.DictReader(open(sys.argv[1]))]' "$@"; }

# 1. The run's own evaluation, replayed.
"$train" --env pendulum --algo mapg --heads 3 --steps 3000 --evaluation.episodes 4 "${quiet[@]}" --out "$dir/mapg" \
  > "$dir/mapg.log" 2>&1 || { cat "$dir/mapg.log"; fail "train failed"; }
[ -s "$dir/mapg/agent.ckpt" ] || fail "the run did not save agent.ckpt"
"$rollout" --run "$dir/mapg" --episodes 4 > "$dir/rollout.log" 2>&1 || { cat "$dir/rollout.log"; fail "rollout failed"; }
/usr/bin/python3 - "$dir/mapg/eval.csv" "$dir/mapg/rollout-uniform.csv" <<'PY' || fail "the rollout's returns differ from eval.csv"
import csv, sys
evaluation = [float(r["return"]) for r in csv.DictReader(open(sys.argv[1]))]
returns = {}
for r in csv.DictReader(open(sys.argv[2])):
    returns[int(r["episode"])] = returns.get(int(r["episode"]), 0.0) + float(r["reward"])
rollout = [returns[e] for e in sorted(returns)]
print("eval.csv", evaluation, "rollout", rollout)
sys.exit(0 if len(rollout) == len(evaluation) and all(abs(a - b) <= 1e-6 * max(1.0, abs(a)) for a, b in zip(evaluation, rollout)) else 1)
PY
[ "$(column "$dir/mapg/rollout-uniform.csv" step | wc -l)" = 800 ] || fail "not one row per step (4 episodes of 200)"
[ "$(column "$dir/mapg/rollout-uniform.csv" head | sort -u | wc -l)" -gt 1 ] || fail "uniform executed one head only"

# 2. Samplers.
"$rollout" --run "$dir/mapg" --sampler fixed:2 --out "$dir/fixed.csv" > /dev/null 2>&1 || fail "fixed:2 failed"
[ "$(column "$dir/fixed.csv" head | sort -u)" = 2 ] || fail "fixed:2 executed another head"
[ "$(column "$dir/fixed.csv" heads_action_sigma | awk '$1 > 0' | wc -l)" -gt 0 ] || fail "no heads' action sigma"
"$rollout" --run "$dir/mapg" --sampler greedy > /dev/null 2>&1 || fail "greedy failed"
[ -s "$dir/mapg/rollout-greedy.csv" ] || fail "no rollout-greedy.csv"

# 3. A3C on the pendulum, TD3 on the racing simulator.
for run in "a3c pendulum 20000" "td3 torcs 1500"; do
  set -- $run
  "$train" --env "$2" --algo "$1" --steps "$3" --evaluation.episodes 2 "${quiet[@]}" --out "$dir/$1" \
    > "$dir/$1.log" 2>&1 || { cat "$dir/$1.log"; fail "train --algo $1 failed"; }
  "$rollout" --run "$dir/$1" --episodes 2 > "$dir/$1-rollout.log" 2>&1 || { cat "$dir/$1-rollout.log"; fail "$1"; }
  mean=$(/usr/bin/python3 -c 'import json, sys; print("%.1f" % json.load(open(sys.argv[1]))["evaluations"][0]["mean"])' \
    "$dir/$1/summary.json")
  grep -q "rollout: *$mean ± " "$dir/$1-rollout.log" || { cat "$dir/$1-rollout.log"; fail "$1: not the run's $mean"; }
done

# The racing run drawn from above: one picture per step, and a video of as many frames at 1/control_period = 25/s.
"$rollout" --run "$dir/td3" --episodes 1 --video "$dir/torcs.mp4" --frames "$dir/torcs-frames" --out "$dir/torcs.csv" \
  > "$dir/torcs-film.log" 2>&1 || { cat "$dir/torcs-film.log"; fail "rollout --run --video on the racing run failed"; }
rows=$(column "$dir/torcs.csv" step | wc -l)
[ "$(ls "$dir/torcs-frames" | wc -l)" = "$rows" ] || fail "racing: not one frame per step ($rows steps)"
probe=$(ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=codec_name,width,height,r_frame_rate,nb_read_frames -of csv=p=0 "$dir/torcs.mp4")
[ "$probe" = "h264,640,480,25/1,$rows" ] || fail "racing video: ffprobe says '$probe', not h264,640,480,25/1,$rows"

# A MuJoCo run: the CSV has the joint positions after each step, and --frames draws one picture per row.
"$train" --env hopper --algo ddpg --steps 2000 --evaluation.episodes 1 "${quiet[@]}" --out "$dir/hopper" \
  > "$dir/hopper.log" 2>&1 || { cat "$dir/hopper.log"; fail "train on hopper failed"; }
"$rollout" --run "$dir/hopper" --frames "$dir/hopper/frames" > "$dir/hopper-rollout.log" 2>&1 ||
  { cat "$dir/hopper-rollout.log"; fail "rollout --run --frames failed"; }
rows=$(column "$dir/hopper/rollout-uniform.csv" qpos_5 | wc -l)
[ "$rows" -gt 0 ] || fail "no qpos columns in the hopper rollout"
[ "$(ls "$dir/hopper/frames" | wc -l)" = "$rows" ] || fail "not one frame per step ($rows steps)"

# 4. Refusals.
refuse() {
  local name=$1 pattern=$2
  shift 2
  local status=0
  "$rollout" "$@" --out "$dir/$name.csv" > "$dir/$name.log" 2>&1 || status=$?
  [ "$status" != 0 ] || fail "$name was not refused"
  grep -q -- "$pattern" "$dir/$name.log" || { cat "$dir/$name.log"; fail "$name: no message matching '$pattern'"; }
  [ ! -e "$dir/$name.csv" ] || fail "$name: a refused rollout wrote its CSV"
}
"$train" --env pendulum --algo ddpg --steps 1500 --evaluation.episodes 1 "${quiet[@]}" --no-save-agent \
  --out "$dir/unsaved" > /dev/null 2>&1 || fail "train --no-save-agent failed"
[ ! -e "$dir/unsaved/agent.ckpt" ] || fail "--no-save-agent saved agent.ckpt"
refuse unsaved "agent.ckpt: no such file" --run "$dir/unsaved"
refuse no_run "^rollout: --run $dir/none: not a directory of a train run (it has no config.json)$" --run "$dir/none"
cp -r "$dir/mapg" "$dir/edited"
sed -i 's/"heads": 3/"heads": 4/' "$dir/edited/config.json"
refuse edited "does not fit the agent of .*config.json: .*heads = 3.*heads = 4" --run "$dir/edited"
refuse head "sampler fixed:7: the agent has 3 heads" --run "$dir/mapg" --sampler fixed:7
refuse frames "rollout: --frames and --video draw the MuJoCo tasks and the racing simulator; .* is a run on pendulum" --run "$dir/mapg" --frames "$dir/x"
# A config.json whose env name is not a text, read before the frames are drawn: named, as train names it.
cp -r "$dir/mapg" "$dir/badname"
sed -i 's/"name": "pendulum"/"name": 5/' "$dir/badname/config.json"
refuse badname "^rollout: mapg: $dir/badname/config.json: env.name: must be a name, a text (got 5)$" \
  --run "$dir/badname" --frames "$dir/y"
echo "rollout --run: OK"
