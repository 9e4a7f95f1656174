#!/usr/bin/env bash
# train refuses, before it trains and with status 2 and a message naming the flag and the path, the checkpoint paths
# it could not use: an empty --resume or --checkpoint (an unset variable), a directory, a directory that does not
# exist, one it cannot write; a refused start leaves no --out directory behind and the records of an earlier run as
# they were; --dry-run refuses what a run refuses. Usage: train_refusals.sh TRAIN_PROGRAM SCRATCH_DIR
set -uo pipefail
train=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
common=(--env pendulum --algo ddpg --steps 400 --warmup 100 --eval-episodes 1 --quiet --no-plot)
failures=0

# refused NAME PATTERN ARGS...: train ARGS exits 2 and prints PATTERN (an extended regular expression).
refused() {
  local name=$1 pattern=$2
  shift 2
  "$train" "$@" > "$dir/$name.log" 2>&1
  local status=$?
  if [ "$status" -ne 2 ] || ! grep -Eq -- "$pattern" "$dir/$name.log"; then
    echo "FAILED $name: status $status, expected 2 and '$pattern'; it printed:"
    cat "$dir/$name.log"
    failures=$((failures + 1))
  fi
}

"$train" "${common[@]}" --out "$dir/earlier" > "$dir/earlier.log"
cp "$dir/earlier/episodes.csv" "$dir/earlier.csv"
refused empty_resume "train: --resume: needs a non-empty file path" "${common[@]}" --seed 9 --out "$dir/earlier" --resume ""
cmp -s "$dir/earlier/episodes.csv" "$dir/earlier.csv" || { echo "FAILED: --resume \"\" rewrote the records"; failures=$((failures + 1)); }
refused empty_checkpoint "train: --checkpoint: needs a non-empty file path" "${common[@]}" --out "$dir/a" --checkpoint ""
refused directory_checkpoint "train: --checkpoint $dir: is a directory" "${common[@]}" --out "$dir/b" --checkpoint "$dir"
refused directory_resume "train: --resume $dir: is a directory" "${common[@]}" --out "$dir/c" --resume "$dir"
refused missing_resume "train: --resume $dir/none.ckpt: no such file" "${common[@]}" --out "$dir/d" --resume "$dir/none.ckpt"
refused missing_directory "train: --checkpoint $dir/no/run.ckpt: the directory $dir/no does not exist" \
  "${common[@]}" --out "$dir/e" --checkpoint "$dir/no/run.ckpt"
if [ "$(id -u)" -ne 0 ]; then  # root writes anywhere
  mkdir -p "$dir/locked" && chmod a-w "$dir/locked"
  refused unwritable "train: --checkpoint $dir/locked/run.ckpt: cannot write there" \
    "${common[@]}" --out "$dir/f" --checkpoint "$dir/locked/run.ckpt"
  chmod u+w "$dir/locked"
fi
# Refused once the agent is known: still no directory.
refused a3c_every "--checkpoint-every is for the off-policy agents" --env pendulum --algo a3c --steps 2000 --quiet \
  --out "$dir/g" --checkpoint "$dir/g.ckpt" --checkpoint-every 100
refused a3c_evaluation_every "evaluation.every is for the off-policy agents; a3c is evaluated when it ends" \
  --env pendulum --algo a3c --steps 2000 --quiet --out "$dir/i" --evaluation.every 500
# --dry-run refuses what the run would refuse (a grid's check of its runs relies on it).
refused a3c_every_dry_run "--checkpoint-every is for the off-policy agents" --env pendulum --algo a3c --dry-run \
  --checkpoint "$dir/j.ckpt" --checkpoint-every 100
refused a3c_evaluation_every_dry_run "evaluation.every is for the off-policy agents; a3c is evaluated when it ends" \
  --env pendulum --algo a3c --dry-run --evaluation.every 500
refused video_every "--video-every: films the MuJoCo tasks and the racing simulator; pendulum is neither" \
  "${common[@]}" --out "$dir/h" --video-every 100
for out in a b c d e f g h i; do
  if [ -e "$dir/$out" ]; then echo "FAILED: a refused start left $dir/$out behind"; failures=$((failures + 1)); fi
done
[ ! -e "$dir/g.ckpt.tmp" ] || { echo "FAILED: the writability check left $dir/g.ckpt.tmp"; failures=$((failures + 1)); }
[ "$failures" -eq 0 ] || exit 1
echo "unusable checkpoint paths refused before training, nothing left behind"
