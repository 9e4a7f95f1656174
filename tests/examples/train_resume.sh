#!/usr/bin/env bash
# A run of `train` checkpointed at step 4000 and resumed to 8000 ends exactly like one uninterrupted run to 8000:
# the same episode records and the same evaluation. Usage: train_resume.sh TRAIN_PROGRAM SCRATCH_DIR
set -euo pipefail
train=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
common=(--env pendulum --algo mapg --heads 3 --seed 5 --eval-episodes 5 --quiet --no-plot)

"$train" "${common[@]}" --steps 8000 --out "$dir/whole" > "$dir/whole.log"
"$train" "${common[@]}" --steps 4000 --out "$dir/parts" --checkpoint "$dir/run.ckpt" > "$dir/first.log"
"$train" "${common[@]}" --steps 8000 --out "$dir/parts" --resume "$dir/run.ckpt" > "$dir/second.log"

grep -q "resuming from .* at step 4000" "$dir/second.log"
whole=$(grep '^evaluation:' "$dir/whole.log")
resumed=$(grep '^evaluation:' "$dir/second.log")
[ "$whole" = "$resumed" ] || { echo "evaluation differs: '$whole' vs '$resumed'"; exit 1; }
# Episode index, end step, length and return (columns 1-4) agree row for row; timings differ.
diff <(cut -d, -f1-4 "$dir/whole/episodes.csv") <(cut -d, -f1-4 "$dir/parts/episodes.csv")
echo "resumed run equals the uninterrupted run: $resumed"
