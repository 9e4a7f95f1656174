#!/usr/bin/env bash
# scripts/reproduce.sh refuses what it cannot run, before anything is written, passes on a runner's failure with
# its status, and offers the runner the records under --results for reuse. The runner here is a
# stand-in that fails before it makes a run, so nothing is collected. Usage: reproduce_script.sh
# REPRODUCE_SCRIPT SCRATCH_DIR
set -euo pipefail
reproduce=$1
dir=$(realpath -m -- "$2")
rm -rf "$dir" && mkdir -p "$dir/empty" "$dir/bin"
fail() { echo "FAIL: $*"; exit 1; }
# expect STATUS FILE TEXT: the last command exited with STATUS and FILE holds TEXT.
expect() {
  [ "$status" -eq "$1" ] || { cat "$2"; fail "exited with $status, not $1"; }
  grep -q -- "$3" "$2" || { cat "$2"; fail "$2 does not say '$3'"; }
}

# No runner in --bin: the hint says how to build one.
status=0; "$reproduce" --bin "$dir/empty" --runs "$dir/runs" torcs:quick 2> "$dir/missing.err" || status=$?
expect 1 "$dir/missing.err" "mapg-experiment not found; build the programs first"

# An unknown option and an unknown experiment.
status=0; "$reproduce" --bogus 2> "$dir/option.err" || status=$?
expect 2 "$dir/option.err" "unknown option '--bogus'"
printf '#!/bin/sh\nexit 0\n' > "$dir/bin/mapg-experiment" && chmod +x "$dir/bin/mapg-experiment"
status=0; "$reproduce" --bin "$dir/bin" --runs "$dir/runs" no-such-experiment 2> "$dir/name.err" || status=$?
expect 2 "$dir/name.err" "no experiment file"

# A runner that refuses the file (status 3, no DIR/runs): its status comes back, named, and the next experiment
# does not start.
printf '#!/bin/sh\necho "$@" >> "%s/calls"\nexit 3\n' "$dir" > "$dir/bin/mapg-experiment"
status=0; "$reproduce" --bin "$dir/bin" --runs "$dir/runs" --results "$dir/results" torcs:quick torcs-study:quick \
  > "$dir/refused.out" 2> "$dir/refused.err" || status=$?
expect 3 "$dir/refused.err" "reproduce.sh: torcs stopped with status 3"
[ "$(wc -l < "$dir/calls")" -eq 1 ] || fail "the runner was called $(wc -l < "$dir/calls") times, not once"
[ ! -e "$dir/runs/torcs-quick/runs" ] && [ ! -e "$dir/results" ] || fail "a refused experiment left records"

# The runner is given the experiment file by its path in the project, which the records keep, and folders given
# relative to the caller's directory are resolved there.
head -n 1 "$dir/calls" > "$dir/file.call"
expect 3 "$dir/file.call" "^examples/experiments/torcs.json --size quick --out $dir/runs/torcs-quick "
status=0; (cd "$dir" && "$reproduce" --bin bin --runs relative-runs --results relative-results torcs:quick) \
  > /dev/null 2> "$dir/relative.err" || status=$?
tail -n 1 "$dir/calls" > "$dir/relative.call"
expect 3 "$dir/relative.call" "--out $dir/relative-runs/torcs-quick --jobs 1"

# The records under --results are offered to the runner for reuse (a fresh clone continues from them): the
# experiment's own first, then the other experiments', then the other output directories under --runs; a records
# directory without runs/ is not offered.
mkdir -p "$dir/results/torcs-quick/runs" "$dir/results/torcs-study-quick" "$dir/runs/other"
touch "$dir/runs/other/experiment.json"
status=0; "$reproduce" --bin "$dir/bin" --runs "$dir/runs" --results "$dir/results" torcs:quick > /dev/null \
  2> "$dir/records.err" || status=$?
tail -n 1 "$dir/calls" > "$dir/records.call"
expect 3 "$dir/records.call" "--out $dir/runs/torcs-quick --jobs 1 --reuse $dir/results/torcs-quick --reuse $dir/runs/other\$"
status=0; "$reproduce" --bin "$dir/bin" --runs "$dir/runs" --results "$dir/results" torcs-study:quick > /dev/null \
  2> "$dir/no-records.err" || status=$?
tail -n 1 "$dir/calls" > "$dir/no-records.call"
expect 3 "$dir/no-records.call" "--jobs 1 --reuse $dir/results/torcs-quick --reuse $dir/runs/other\$"
echo "reproduce.sh refused a missing runner, an unknown option and experiment, passed on the runner's status," \
  "named the experiment file by its path in the project and offered the runner the records for reuse"
