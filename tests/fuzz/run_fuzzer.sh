#!/usr/bin/env bash
# Runs one libFuzzer target of fuzz/ for a bounded time from its committed corpus (ctest's fuzz.<target>):
#
#   run_fuzzer.sh FUZZER CORPUS WORK SECONDS
#
# The corpus is only read: libFuzzer writes the inputs it finds to the first directory it is given, WORK/new, made
# anew each run, and a failing input to WORK/artifacts/. Each input may take 10 s and the run 2 GB. Exits non-zero,
# naming the input, when the target finds one that breaks the contract (fuzz/README.md says how it becomes a
# regression input of the corpus).
set -euo pipefail
fuzzer="$1" corpus="$2" work="$3" seconds="$4"

rm -rf "$work"
mkdir -p "$work/new" "$work/artifacts"
status=0
"$fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "$work/new" "$corpus" > "$work/log" 2>&1 || status=$?
grep -E '^(INFO: Seed|Done [0-9]+ runs|stat::number_of_executed_units|stat::peak_rss_mb)' "$work/log" || true
if [[ $status -ne 0 ]]; then
  sed -n '/^==[0-9]*==ERROR\|runtime error\|uncaught exception\|terminate called\|ALARM\|out-of-memory\|deadly signal/,$p' \
    "$work/log" | head -60
  for input in "$work"/artifacts/*; do
    [[ -e "$input" ]] && echo "the input: $input (add it to $corpus as crash-<what>, see fuzz/README.md)"
  done
  echo "$(basename "$fuzzer"): failed with status $status; the whole log is $work/log"
  exit 1
fi
echo "$(basename "$fuzzer"): $(find "$work/new" -type f | wc -l) new inputs in $seconds s, none breaking the contract"
