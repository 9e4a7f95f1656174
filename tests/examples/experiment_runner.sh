#!/usr/bin/env bash
# The experiment runner on the tiny grid (tests/examples/tiny-experiment.json: 2 seeds x 2 head counts on the
# pendulum):
#   0. before anything runs: a bad command line exits 2 naming the flag; a setting train refuses stops the
#      experiment with the file, the agent's index and label, the env and train's message, and writes nothing;
#   1. a whole run: every run directory holds its records and the report holds the tables and figures;
#   2. killed (SIGKILL) while a run is part-way, then started again: it resumes and ends with exactly the records
#      of the whole run (the runs' children checkpoint when the runner dies); while the first runner lives, a
#      second one is refused the directory;
#   3. a second start of a complete experiment runs nothing, and one with other settings is refused the directory;
#   4. with --reuse, a grid with one more agent copies the complete runs of the first grid and trains only the new
#      agent's; a --reuse directory that is not an output directory is refused before anything runs;
#   5. the records that scripts/collect_results.py copies out of a complete experiment are a --reuse directory: a
#      new output directory takes every run from them and trains none;
#   6. an A3C run of 2 threads, second in the order, waits for both jobs while the run after it starts.
# Usage: experiment_runner.sh MAPG_EXPERIMENT_PROGRAM TRAIN_PROGRAM EXPERIMENT_FILE SCRATCH_DIR COLLECT_SCRIPT
set -euo pipefail
runner=$1
train=$2
file=$3
dir=$4
collect=$5
rm -rf "$dir" && mkdir -p "$dir"
runs=(pendulum-ddpg-s1 pendulum-ddpg-s2 pendulum-mapg-M3-s1 pendulum-mapg-M3-s2)
fail() { echo "FAIL: $*"; exit 1; }

# 0. Refused before anything runs.
status=0
"$runner" "$file" --jobs 0 --train "$train" --out "$dir/none" > "$dir/usage.log" 2>&1 || status=$?
[ "$status" = 2 ] || { cat "$dir/usage.log"; fail "--jobs 0 exited with $status, not 2"; }
grep -q -- "--jobs" "$dir/usage.log" || fail "the usage error does not name --jobs"
# edit FILE OUT PYTHON: OUT is the experiment file FILE after the Python statement on its JSON object `d`.
edit() {
  /usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); exec(sys.argv[3]); json.dump(d, open(sys.argv[2], "w"), indent=2)' "$@"
}
# The tiny file with a third agent, whose head count train refuses.
edit "$file" "$dir/refused.json" 'd["agents"].append({"label": "M = 5000", "settings": {"agent": {"name": "mapg", "heads": 5000}}})'
for mode in --dry-run --jobs=2; do
  status=0
  "$runner" "$dir/refused.json" $mode --train "$train" --out "$dir/refused" > "$dir/refused.log" 2>&1 || status=$?
  [ "$status" = 1 ] || { cat "$dir/refused.log"; fail "a refused setting ($mode) exited with $status, not 1"; }
  grep -q "refused.json: agents\[2\] ('M = 5000') on env 'pendulum': --agent.heads: .*5000" "$dir/refused.log" ||
    { cat "$dir/refused.log"; fail "the refusal does not name the file, agent, env and train's message"; }
  [ ! -e "$dir/refused" ] || fail "a refused experiment ($mode) wrote $dir/refused"
done

# 1. The whole grid.
"$runner" "$file" --size=resume --jobs=2 --train "$train" --out "$dir/whole" > "$dir/whole.log" 2>&1 ||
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
grep -q '"version": 2' "$dir/whole/experiment.json" || fail "experiment.json is not version 2"
grep -q -- '"--agent.heads=3"' "$dir/whole/runs/pendulum-mapg-M3-s1/run.json" || fail "run.json lacks the run's flags"
report="$dir/whole/report.md"
[ -s "$report" ] || fail "no report.md"
grep -q "^| pendulum | .* ± .* | .* ± .* |$" "$report" || fail "no score row in the report"
grep -q "Runs complete: 4 of 4" "$report" || fail "the report does not count 4 complete runs"
grep -q "%" "$report" || fail "no Eq. 5.1 column in the report"

# 2. Killed while a run is part-way, then resumed. A run of this size takes well under a second, so the run is
# frozen (SIGSTOP) as soon as its first checkpoint appears: the lock check and the kill then find it part-way,
# however fast or loaded the machine. One run at a time: the runner starts no other while that one lives.
"$runner" "$file" --size resume --jobs 1 --train "$train" --out "$dir/parts" > "$dir/first.log" 2>&1 &
pid=$!
part_way=""
# A check that fails below leaves neither the runner nor a frozen run behind.
trap 'kill -KILL "$pid" 2> /dev/null; [ -z "$part_way" ] || kill -CONT $part_way 2> /dev/null' EXIT
for _ in $(seq 1 6000); do
  compgen -G "$dir/parts/runs/*/checkpoint.bin" > /dev/null && break
  sleep 0.01
done
part_way=$(pgrep -P "$pid" || true)  # the run's train
[ -n "$part_way" ] && kill -STOP $part_way
compgen -G "$dir/parts/runs/*/checkpoint.bin" > /dev/null || fail "no run checkpointed within 60 s"
status=0
"$runner" "$file" --size resume --jobs 2 --train "$train" --out "$dir/parts" > "$dir/locked.log" 2>&1 || status=$?
[ "$status" = 1 ] && grep -q "is in use by another mapg-experiment" "$dir/locked.log" ||
  { cat "$dir/locked.log"; fail "a second runner was not refused the directory (status $status)"; }
kill -KILL "$pid"
wait "$pid" 2> /dev/null || true
# Thawed, the run gets the SIGTERM its runner's death sent it: it saves a checkpoint at its episode's end and stops.
[ -n "$part_way" ] && kill -CONT $part_way
trap - EXIT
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
edit "$file" "$dir/other.json" 'd["settings"]["agent"]["batch_size"] = 16'
status=0
"$runner" "$dir/other.json" --size resume --jobs 2 --train "$train" --out "$dir/parts" > "$dir/other.log" 2>&1 ||
  status=$?
[ "$status" = 1 ] && grep -q "holds a run with other settings" "$dir/other.log" &&
  grep -q -- "--agent.batch_size=16" "$dir/other.log" ||
  { cat "$dir/other.log"; fail "a directory of other settings was not refused (status $status)"; }

# 4. Complete runs of another output directory reused.
edit "$file" "$dir/more.json" \
  'd["agents"].append({"label": "M = 2", "settings": {"agent": {"name": "mapg", "heads": 2}}})'
status=0
"$runner" "$dir/more.json" --size resume --train "$train" --out "$dir/more" --reuse "$dir/none" \
  > "$dir/no-reuse.log" 2>&1 || status=$?
[ "$status" = 2 ] && grep -q -- "--reuse $dir/none: not an output directory" "$dir/no-reuse.log" ||
  { cat "$dir/no-reuse.log"; fail "a --reuse directory without runs/ was not refused (status $status)"; }
[ ! -e "$dir/more" ] || fail "a refused --reuse wrote $dir/more"
"$runner" "$dir/more.json" --size resume --train "$train" --out "$dir/more" --reuse "$dir/whole" --dry-run \
  > "$dir/more-dry.log" 2>&1 || { cat "$dir/more-dry.log"; fail "the dry run with --reuse failed"; }
[ "$(grep -c "^reuse " "$dir/more-dry.log")" = 4 ] ||
  { cat "$dir/more-dry.log"; fail "the dry run does not list 4 reused runs"; }
[ ! -e "$dir/more/runs/pendulum-ddpg-s1" ] || fail "the dry run copied a run"
"$runner" "$dir/more.json" --size resume --jobs 2 --train "$train" --out "$dir/more" --reuse "$dir/whole" \
  > "$dir/more.log" 2>&1 || { cat "$dir/more.log"; fail "the runner with --reuse failed"; }
[ "$(grep -c "^reused " "$dir/more.log")" = 4 ] || { cat "$dir/more.log"; fail "not 4 runs reused"; }
[ "$(grep -c "started " "$dir/more.log")" = 2 ] && grep -q "started  pendulum-mapg-M2-s1" "$dir/more.log" ||
  { cat "$dir/more.log"; fail "not only the new agent's 2 runs were trained"; }
grep -q "all 6 runs complete" "$dir/more.log" || { cat "$dir/more.log"; fail "the grid with --reuse did not complete"; }
for run in "${runs[@]}"; do
  for f in eval.csv episodes.csv summary.json run.json; do
    cmp -s "$dir/whole/runs/$run/$f" "$dir/more/runs/$run/$f" || fail "the reused $run/$f differs from its source"
  done
done
[ -z "$(find "$dir/more/runs" -maxdepth 1 -name '.*')" ] || fail "a temporary copy was left in $dir/more/runs"

# 5. An experiment continued from its collected records, as a fresh clone does from results/.
/usr/bin/python3 "$collect" "$dir/whole" "$dir/records" > "$dir/collect.log" 2>&1 ||
  { cat "$dir/collect.log"; fail "collect_results.py failed"; }
"$runner" "$file" --size resume --train "$train" --out "$dir/again" --reuse "$dir/records" > "$dir/again.log" 2>&1 ||
  { cat "$dir/again.log"; fail "the runner with the records as --reuse failed"; }
[ "$(grep -c "^reused " "$dir/again.log")" = 4 ] && ! grep -q "started " "$dir/again.log" ||
  { cat "$dir/again.log"; fail "not every run was taken from the records"; }
for run in "${runs[@]}"; do
  for f in eval.csv summary.json run.json; do
    cmp -s "$dir/whole/runs/$run/$f" "$dir/again/runs/$run/$f" || fail "the $run/$f taken from the records differs"
  done
done
# 6. A run wider than the free jobs waits, and the narrower run after it starts meanwhile.
edit "$file" "$dir/wide.json" 'del d["settings"]["agent"]
for agent in d["agents"]: agent["settings"]["agent"]["batch_size"] = 32
d["agents"].insert(1, {"label": "A3C", "settings": {"agent": {"name": "a3c", "threads": 2}}})
d["seeds"] = [1]'
"$runner" "$dir/wide.json" --jobs 2 --train "$train" --out "$dir/wide" --no-report > "$dir/wide.log" 2>&1 ||
  { cat "$dir/wide.log"; fail "the grid with an A3C run failed"; }
started=$(grep -o "started  pendulum-[A-Za-z0-9-]*" "$dir/wide.log" | cut -c10- | tr '\n' ' ')
[ "$started" = "pendulum-ddpg-s1 pendulum-mapg-M3-s1 pendulum-a3c-s1 " ] ||
  { cat "$dir/wide.log"; fail "started in the order '$started', not DDPG, M = 3 beside it, then A3C"; }

echo "the runner refused bad settings up front, ran, resumed after SIGKILL to the same records, kept its lock," \
  "skipped complete runs, refused a directory of other settings, reused the complete runs of another and" \
  "continued from the collected records, and started a narrower run while a wide one waited for jobs"
