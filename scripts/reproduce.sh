#!/usr/bin/env bash
# Runs the shipped experiments (at full size unless a size is named), one after the other, and copies each
# finished run's small records into results/ (scripts/collect_results.py). Stopped and started again, it
# resumes where it stopped: the runner skips complete runs and continues unfinished ones from their checkpoints.
#
#   scripts/reproduce.sh [--jobs N] [--runs DIR] [--bin DIR] [--results DIR] [EXPERIMENT[:SIZE]...]
#
#   --jobs N       runs at a time (default 1: one core stays free for other work)
#   --runs DIR     where the runs, their checkpoints and replays go (default runs/)
#   --bin DIR      where mapg-experiment and train are (default build/examples); a copy of them keeps a long
#                  grid on one build while the tree is rebuilt
#   --results DIR  where the records go (default results/)
#   EXPERIMENT     names under examples/experiments/, each at full size or at one of its sizes (td3-modern:seed1),
#                  into DIR/NAME and results/NAME (DIR/NAME-SIZE and results/NAME-SIZE for a size). Default:
#                  hopper-ablation hopper-seeds torcs torcs-study td3-modern:seed1 pendulum-analysis exploration
#                  table-5.2 hopper-seeds:2m table-5.3 td3-modern:curves td3-modern, in that order
#
# A run that the records under results/ or another experiment's directory under --runs hold complete, with the
# same train arguments, is copied from there (mapg-experiment --reuse) instead of trained again: a fresh clone,
# with no runs/ yet, continues from the committed records.
#
# It expects the programs built in build/ (the README's second command builds them). Run it in the background with
#   nohup scripts/reproduce.sh > runs/reproduce.log 2>&1 &
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
jobs=1
runs="$root/runs"
bin="$root/build/examples"
results="$root/results"
experiments=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) jobs="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --results) results="$2"; shift 2 ;;
    -h | --help) sed -n '2,23s/^# \{0,1\}//p' "$0"; exit 0 ;;
    -*) echo "reproduce.sh: unknown option '$1'" >&2; exit 2 ;;
    *) experiments+=("$1"); shift ;;
  esac
done
# The runner works from the checkout, so that the records name the experiment file by its path in the project
# (examples/experiments/NAME.json); the folders given relative to the caller's directory are resolved first.
runs=$(realpath -m -- "$runs")
bin=$(realpath -m -- "$bin")
results=$(realpath -m -- "$results")
cd "$root"
if [[ ${#experiments[@]} -eq 0 ]]; then
  experiments=(hopper-ablation hopper-seeds torcs torcs-study td3-modern:seed1 pendulum-analysis exploration table-5.2
               hopper-seeds:2m table-5.3 td3-modern:curves td3-modern)
fi

runner="$bin/mapg-experiment"
if [[ ! -x "$runner" ]]; then
  echo "reproduce.sh: $runner not found; build the programs first (cmake -S . -B build && cmake --build build)" \
       "or name their folder with --bin" >&2
  exit 1
fi

for entry in "${experiments[@]}"; do
  name=${entry%%:*}
  size=full
  record=$name
  if [[ $entry == *:* ]]; then
    size=${entry#*:}
    record="$name-$size"
  fi
  file="examples/experiments/$name.json"
  [[ -f "$file" ]] || { echo "reproduce.sh: no experiment file $root/$file" >&2; exit 2; }
  out="$runs/$record"
  echo "reproduce.sh: $name (size $size) -> $out ($(date -u +%FT%TZ))"
  # A run that the records or another experiment under --runs have complete with the same train arguments is
  # copied, not trained again (mapg-experiment --reuse): the experiment's own records first, then the others'
  # (Table 5.3's DDPG and M = 10 are Table 5.2's runs), then the other output directories.
  reuse=()
  if [[ -d "$results/$record/runs" ]]; then reuse+=(--reuse "$results/$record"); fi
  for other in "$results"/*/runs; do
    if [[ -d "$other" && "$other" != "$results/$record/runs" ]]; then reuse+=(--reuse "$(dirname "$other")"); fi
  done
  for other in "$runs"/*/experiment.json; do
    if [[ -e "$other" && "$(dirname "$other")" != "$out" ]]; then reuse+=(--reuse "$(dirname "$other")"); fi
  done
  status=0
  "$runner" "$file" --size "$size" --out "$out" --jobs "$jobs" "${reuse[@]}" || status=$?
  # What finished is collected even when the runner stopped; a runner that refused the file made no runs.
  collected=0
  if [[ -d "$out/runs" ]]; then
    /usr/bin/python3 "$root/scripts/collect_results.py" "$out" "$results/$record" || collected=$?
  fi
  if [[ $status -ne 0 ]]; then
    echo "reproduce.sh: $name stopped with status $status" >&2
    exit "$status"
  fi
  if [[ $collected -ne 0 ]]; then
    echo "reproduce.sh: collecting $out into $results/$record failed with status $collected" >&2
    exit "$collected"
  fi
done
