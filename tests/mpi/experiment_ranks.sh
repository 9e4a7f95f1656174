#!/usr/bin/env bash
# mapg-experiment under mpiexec (docs/distributed.md), on the tiny grid (tests/examples/tiny-experiment.json):
#   1. over three ranks (rank 0 hands out the runs, ranks 1 and 2 run them) every run's records are byte for byte
#      those of the local runner, but for the wall-clock times (episode_times.csv, summary.json's seconds), and
#      each run is reported with the rank that ran it;
#   2. started again, the complete grid runs nothing;
#   3. a serving rank killed while it runs a run: the launch ends non-zero, rank 0's output names the rank (host,
#      pid) and the run it had, and the same command started again resumes that run and completes the grid.
# Usage: experiment_ranks.sh MAPG_EXPERIMENT_PROGRAM TRAIN_PROGRAM EXPERIMENT_FILE SCRATCH_DIR MPIEXEC [FLAGS...]
set -euo pipefail
runner=$1
train=$2
file=$3
dir=$4
shift 4
mpiexec=("$@")
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
runs=(pendulum-ddpg-s1 pendulum-ddpg-s2 pendulum-mapg-M3-s1 pendulum-mapg-M3-s2)

# 1. The same grid, locally and over three ranks.
"$runner" "$file" --jobs 2 --train "$train" --out "$dir/local" --no-report > "$dir/local.log" 2>&1 ||
  { cat "$dir/local.log"; fail "the local runner failed"; }
"${mpiexec[@]}" -n 3 "$runner" "$file" --train "$train" --out "$dir/ranks" --no-report > "$dir/ranks.log" 2>&1 ||
  { cat "$dir/ranks.log"; fail "the runner over three ranks failed"; }
grep -q "all 4 runs complete" "$dir/ranks.log" || { cat "$dir/ranks.log"; fail "no completion line"; }
grep -q "one at a time on each of 2 MPI ranks" "$dir/ranks.log" || fail "the runner does not say it uses 2 ranks"
grep -Eq "started  pendulum-[a-zM0-9-]+ on rank [12] \(.*, pid [0-9]+\)" "$dir/ranks.log" ||
  { cat "$dir/ranks.log"; fail "a started run does not name its rank"; }
for run in "${runs[@]}"; do
  for f in config.json run.json episodes.csv eval.csv eval-greedy.csv eval-fixed-0.csv trace.csv; do
    cmp -s "$dir/local/runs/$run/$f" "$dir/ranks/runs/$run/$f" || fail "$run/$f differs from the local runner's"
  done
  /usr/bin/python3 - "$dir/local/runs/$run/summary.json" "$dir/ranks/runs/$run/summary.json" <<'EOF' ||
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for s in (a, b):
    del s["train"]["seconds"]
sys.exit(0 if a == b else 1)
EOF
    fail "$run/summary.json differs from the local runner's beyond its seconds"
done
cmp -s "$dir/local/experiment.json" "$dir/ranks/experiment.json" || fail "experiment.json differs"

# 2. Started again: nothing to run.
"${mpiexec[@]}" -n 3 "$runner" "$file" --train "$train" --out "$dir/ranks" --no-report > "$dir/again.log" 2>&1 ||
  { cat "$dir/again.log"; fail "the second start failed"; }
grep -q "4 complete, 0 to resume, 0 to start" "$dir/again.log" || { cat "$dir/again.log"; fail "it did not skip"; }
grep -q "started " "$dir/again.log" && fail "the second start started a run"

# 3. A serving rank killed while it runs a run: the tiny grid with one seed and runs of 100 000 steps (several
# seconds each), killed a second after its first run started.
/usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); d["seeds"] = [1]
d["settings"]["train"]["steps"] = 100000; d["checkpoint_every"] = 5000; json.dump(d, open(sys.argv[2], "w"))' \
  "$file" "$dir/long.json"
long_runs=(pendulum-ddpg-s1 pendulum-mapg-M3-s1)
status=0
"${mpiexec[@]}" -n 2 "$runner" "$dir/long.json" --train "$train" --out "$dir/killed" --no-report \
  > "$dir/killed.log" 2>&1 &
launch=$!
for _ in $(seq 1 600); do
  grep -q "on rank 1 (" "$dir/killed.log" 2>/dev/null && break
  sleep 0.05
done
pid=$(sed -n 's/.* on rank 1 (.*, pid \([0-9]*\))$/\1/p' "$dir/killed.log" | head -1)
[ -n "$pid" ] || { cat "$dir/killed.log"; fail "no run started on rank 1"; }
sleep 1
grep -q "done " "$dir/killed.log" && { cat "$dir/killed.log"; fail "the first run ended before the kill"; }
kill -KILL "$pid"
wait "$launch" || status=$?
[ "$status" != 0 ] || { cat "$dir/killed.log"; fail "the launch with a killed rank exited 0"; }
grep -q "rank 1 (.*, pid $pid) is running run 1 of the grid" "$dir/killed.log" ||
  { cat "$dir/killed.log"; fail "rank 0 did not name the rank and its run"; }
# The killed rank's run saves its checkpoint (it gets SIGTERM when its rank dies): wait for it to end.
for _ in $(seq 1 600); do
  pgrep -f -- "--out $dir/killed/" > /dev/null || break
  sleep 0.05
done
"${mpiexec[@]}" -n 2 "$runner" "$dir/long.json" --train "$train" --out "$dir/killed" --no-report \
  > "$dir/restart.log" 2>&1 || { cat "$dir/restart.log"; fail "the restart failed"; }
grep -q "all ${#long_runs[@]} runs complete" "$dir/restart.log" ||
  { cat "$dir/restart.log"; fail "the restart did not complete"; }
grep -q "1 to resume" "$dir/restart.log" || { cat "$dir/restart.log"; fail "the restart resumed nothing"; }
echo "mapg-experiment over MPI ranks: OK"
