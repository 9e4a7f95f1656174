#!/usr/bin/env bash
# The experiment runner on the tiny grid (tests/examples/tiny-experiment.json: 2 seeds x 2 head counts on the
# pendulum), three ways:
#   1. a whole run: every run directory holds its records and the report holds the tables and figures;
#   2. killed (SIGKILL) once some run has checkpointed, then started again: it resumes and ends with exactly the
#      records of the whole run (the runs' children checkpoint when the runner dies);
#   3. a second start of a complete experiment runs nothing.
# Usage: experiment_runner.sh MAPG_EXPERIMENT_PROGRAM TRAIN_PROGRAM EXPERIMENT_FILE SCRATCH_DIR
set -euo pipefail
runner=$1
train=$2
file=$3
dir=$4
rm -rf "$dir" && mkdir -p "$dir"
runs=(pendulum-ddpg-s1 pendulum-ddpg-s2 pendulum-mapg-M3-s1 pendulum-mapg-M3-s2)
fail() { echo "FAIL: $*"; exit 1; }

# 1. The whole grid.
"$runner" "$file" --size resume --jobs 2 --train "$train" --out "$dir/whole" > "$dir/whole.log" 2>&1 ||
  { cat "$dir/whole.log"; fail "the runner failed"; }
grep -q "all 4 runs complete" "$dir/whole.log" || fail "no completion line"
for run in "${runs[@]}"; do
  for f in config.json episodes.csv eval.csv eval-greedy.csv eval-fixed-0.csv trace.csv summary.json run.json log.txt; do
    [ -s "$dir/whole/runs/$run/$f" ] || fail "$run/$f is missing"
  done
  [ ! -e "$dir/whole/runs/$run/checkpoint.bin" ] || fail "$run kept its checkpoint"
  grep -q '"status": "complete"' "$dir/whole/runs/$run/summary.json" || fail "$run is not complete"
done
[ -s "$dir/whole/experiment.json" ] || fail "no experiment.json"
report="$dir/whole/report.md"
[ -s "$report" ] || fail "no report.md"
grep -q "^| pendulum | .* ± .* | .* ± .* |$" "$report" || fail "no score row in the report"
grep -q "Runs complete: 4 of 4" "$report" || fail "the report does not count 4 complete runs"
grep -q "%" "$report" || fail "no Eq. 5.1 column in the report"

# 2. Killed once a run has checkpointed, then resumed.
"$runner" "$file" --size resume --jobs 2 --train "$train" --out "$dir/parts" > "$dir/first.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  compgen -G "$dir/parts/runs/*/checkpoint.bin" > /dev/null && break
  sleep 0.1
done
compgen -G "$dir/parts/runs/*/checkpoint.bin" > /dev/null || fail "no run checkpointed within 60 s"
kill -KILL "$pid"
wait "$pid" 2> /dev/null || true
"$runner" "$file" --size resume --jobs 2 --train "$train" --out "$dir/parts" --wait > "$dir/second.log" 2>&1 ||
  { cat "$dir/second.log"; fail "the resumed runner failed"; }
grep -q "all 4 runs complete" "$dir/second.log" || fail "the resumed runner did not complete"
grep -q "resuming" "$dir/second.log" || { cat "$dir/second.log"; fail "nothing was resumed"; }
for run in "${runs[@]}"; do
  for f in eval.csv eval-greedy.csv eval-fixed-0.csv trace.csv; do
    cmp -s "$dir/whole/runs/$run/$f" "$dir/parts/runs/$run/$f" || fail "$run/$f differs from the whole run's"
  done
  # Episode index, end step, length and return agree row for row; timings differ.
  diff <(cut -d, -f1-4 "$dir/whole/runs/$run/episodes.csv") <(cut -d, -f1-4 "$dir/parts/runs/$run/episodes.csv") ||
    fail "$run/episodes.csv differs from the whole run's"
done

# 3. Nothing left to run.
"$runner" "$file" --size resume --jobs 2 --train "$train" --out "$dir/parts" --no-report > "$dir/third.log" 2>&1
grep -q "4 complete, 0 to resume, 0 to start" "$dir/third.log" || { cat "$dir/third.log"; fail "it ran again"; }
grep -q "started\|resuming" "$dir/third.log" && fail "a complete run was started again"
echo "the runner ran, resumed after SIGKILL to the same records, and skipped complete runs"
