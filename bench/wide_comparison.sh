#!/usr/bin/env bash
# The side-by-side comparison at wide networks: one DDPG update (M = 1) in mapg (update_bench) and in PyTorch
# (torch_reference.py) for the wide cases and the 64-64 one, interleaved case by case on one pinned core for
# several rounds, so that both sides see the same load. Prints each measurement as it comes, then per case
# the min and median over the rounds of each side's updates/s, for the best timed window ("window") and for
# its fastest single update ("fastest": undisturbed by other processes), and the ratios of the medians.
#
#   bench/wide_comparison.sh [BUILD_DIR] [ROUNDS] [CORE]          # defaults: build 3 1
#   OPENBLAS_DIR=/path/to/openblas-pthread bench/wide_comparison.sh  # torch on OpenBLAS (bench/README.md)
#
# Without torch (Debian: python3-torch, `scripts/install-deps.sh --bench`) the mapg side runs alone.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-build}"
rounds="${2:-3}"
core="${3:-1}"
bench="$build/bench/update_bench"
[[ -x "$bench" ]] || { echo "wide_comparison.sh: $bench not built (cmake --build $build --target update_bench)" >&2; exit 2; }

torch_env=()
if [[ -n "${OPENBLAS_DIR:-}" ]]; then
  torch_env=(env OPENBLAS_NUM_THREADS=1 "LD_LIBRARY_PATH=$OPENBLAS_DIR")
fi
have_torch=1
/usr/bin/python3 -c "import torch" 2>/dev/null || { have_torch=0; echo "# torch not installed: mapg only"; }

# widths obs act batch
cases=("256 17 6 256" "256 376 17 256" "400-300 17 6 100" "64 11 3 64")
results="$(mktemp)"
trap 'rm -f "$results"' EXIT

echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= rounds; ++r)); do
  for c in "${cases[@]}"; do
    read -r widths obs act batch <<<"$c"
    rate="$(taskset -c "$core" "$bench" --widths "$widths" --filter "$obs,$act" --heads 1 --batch "$batch" \
      --repeats 3 --seconds 1 | awk '$1 ~ /^[0-9]+-[0-9]+$/ {printf "%s %.1f %s\n", $6, 1e6 / $11, $10}')"
    echo "round $r mapg  $widths ($obs, $act) batch $batch: $rate (updates/s: window, fastest; cpu%)"
    echo "$widths-$obs-$act-$batch mapg $rate" >>"$results"
    if ((have_torch)); then
      rate="$("${torch_env[@]}" taskset -c "$core" "$here/torch_reference.py" --widths "$widths" --obs "$obs" \
        --act "$act" --heads 1 --batch "$batch" --repeats 3 --seconds 1 |
        awk '$1 ~ /^[0-9]+-[0-9]+$/ {printf "%s %.1f %s\n", $6, 1e3 / $9, $8}')"
      echo "round $r torch $widths ($obs, $act) batch $batch: $rate (updates/s: window, fastest; cpu%)"
      echo "$widths-$obs-$act-$batch torch $rate" >>"$results"
    fi
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"

# min and median of column $3 (window) or $4 (fastest) of one side's rows of one case
stats() { awk -v k="$1" -v s="$2" -v c="$3" '$1 == k && $2 == s {print $c}' "$results" | sort -g |
  awk '{v[NR] = $1} END {if (NR == 0) {print "- -"; exit}
       m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.1f %.1f\n", v[1], m}'; }
ratio() { [[ "$2" == "-" ]] && { echo "-"; return; }; awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
for metric in window fastest; do
  column=3
  [[ $metric == fastest ]] && column=4
  echo
  echo "updates/s, $metric, over $rounds rounds"
  printf '%-20s %10s %12s %10s %12s %7s\n' case mapg_min mapg_median torch_min torch_median ratio
  for c in "${cases[@]}"; do
    read -r widths obs act batch <<<"$c"
    key="$widths-$obs-$act-$batch"
    read -r mmin mmed <<<"$(stats "$key" mapg $column)"
    read -r tmin tmed <<<"$(stats "$key" torch $column)"
    printf '%-20s %10s %12s %10s %12s %7s\n' "$key" "$mmin" "$mmed" "$tmin" "$tmed" "$(ratio "$mmed" "$tmed")"
  done
done
