#!/usr/bin/env bash
# train under mpiexec (docs/distributed.md):
#   1. one rank is the plain run: the same episodes.csv, eval.csv and parameter hash as train without mpiexec;
#   2. two ranks train one agent data-parallel: rank 0 alone writes the records, and summary.json has "ranks": 2
#      and two equal parameter hashes (the replicas ended identical), which differ from the one-rank run's;
#   3. refused over two ranks, by every rank alike and before anything is written: a3c, --checkpoint, --resume.
# Usage: train_ranks.sh TRAIN_PROGRAM SCRATCH_DIR MPIEXEC [MPIEXEC_FLAGS...]
set -euo pipefail
train=$1
dir=$2
shift 2
mpiexec=("$@")
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
run=(--env pendulum --algo mapg --heads 3 --steps 1500 --train.warmup_steps 200 --agent.batch_size 32
     --evaluation.episodes 3 --quiet --no-plot)
# summary FILE EXPRESSION: a Python expression over the summary.json `s`, printed.
summary() { /usr/bin/python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$@"; }

# 1. One rank.
"$train" "${run[@]}" --out "$dir/alone" > "$dir/alone.log" 2>&1 || { cat "$dir/alone.log"; fail "train alone failed"; }
"${mpiexec[@]}" -n 1 "$train" "${run[@]}" --out "$dir/one" > "$dir/one.log" 2>&1 ||
  { cat "$dir/one.log"; fail "train on one rank failed"; }
for f in episodes.csv eval.csv; do
  cmp -s "$dir/alone/$f" "$dir/one/$f" || fail "one rank's $f differs from the plain run's"
done
[ "$(summary "$dir/one/summary.json" 's["ranks"]')" = 1 ] || fail "one rank's summary.json does not say ranks 1"
[ "$(summary "$dir/alone/summary.json" 's["parameter_hash_per_rank"]')" = \
  "$(summary "$dir/one/summary.json" 's["parameter_hash_per_rank"]')" ] || fail "one rank's parameters differ"

# 2. Two ranks.
"${mpiexec[@]}" -n 2 "$train" "${run[@]}" --out "$dir/two" > "$dir/two.log" 2>&1 ||
  { cat "$dir/two.log"; fail "train on two ranks failed"; }
[ "$(summary "$dir/two/summary.json" 's["ranks"]')" = 2 ] || fail "summary.json does not say ranks 2"
hashes=$(summary "$dir/two/summary.json" 's["parameter_hash_per_rank"]')
[ "$(summary "$dir/two/summary.json" 'len(set(s["parameter_hash_per_rank"])) == 1 and len(s["parameter_hash_per_rank"]) == 2')" = True ] ||
  fail "the two ranks' parameters differ: $hashes"
[ "$hashes" != "$(summary "$dir/one/summary.json" 's["parameter_hash_per_rank"] * 2')" ] ||
  fail "two ranks ended with the one-rank run's parameters: the second rank's data changed nothing"
[ "$(grep -c '^training ' "$dir/two.log")" = 1 ] || fail "more than rank 0 printed its run"

# 3. Refused over two ranks.
refuse() {
  local name=$1 pattern=$2
  shift 2
  local status=0
  "${mpiexec[@]}" -n 2 "$train" "$@" --out "$dir/$name" > "$dir/$name.log" 2>&1 || status=$?
  [ "$status" != 0 ] || { cat "$dir/$name.log"; fail "$name over two ranks was not refused"; }
  grep -q -- "$pattern" "$dir/$name.log" || { cat "$dir/$name.log"; fail "$name: no message matching '$pattern'"; }
  [ ! -e "$dir/$name" ] || fail "$name: a refused run wrote $dir/$name"
}
refuse a3c "train: --algo a3c: does not train data-parallel over MPI ranks (in a launch of 2 MPI ranks)" \
  --algo a3c --steps 1000
refuse checkpoint "train: --checkpoint: not over MPI ranks yet" "${run[@]}" --checkpoint "$dir/c.bin"
refuse resume "train: --resume: not over MPI ranks yet" "${run[@]}" --resume "$dir/c.bin"
echo "train over MPI ranks: OK"
