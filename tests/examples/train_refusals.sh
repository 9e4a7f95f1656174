#!/usr/bin/env bash
# train refuses, before it trains and with status 2 and a message naming the flag and the path, the checkpoint paths
# it could not use: an empty --resume or --checkpoint (an unset variable), a directory, a directory that does not
# exist, one it cannot write; a refused start leaves no --out directory behind and the records of an earlier run as
# they were; --dry-run refuses what a run refuses; a choice (--preset, --env, ...) given twice is refused; so is a
# resume into an --out without the run's records or with other settings than they hold, from another run's
# checkpoint, to a total before the records end, or into records shorter than the checkpoint; a checkpoint that
# is one of the run's records; a flag given an empty value with '='.
# Usage: train_refusals.sh TRAIN_PROGRAM SCRATCH_DIR
set -uo pipefail
train=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
common=(--env pendulum --algo ddpg --steps 400 --warmup 100 --eval-episodes 1 --quiet --no-plot)
failures=0

# fails STATUS NAME PATTERN ARGS...: train ARGS exits with STATUS and prints PATTERN (an extended regular
# expression); refused NAME PATTERN ARGS...: the same for a bad command line, status 2.
fails() {
  local expected=$1 name=$2 pattern=$3
  shift 3
  "$train" "$@" > "$dir/$name.log" 2>&1
  local status=$?
  if [ "$status" -ne "$expected" ] || ! grep -Eq -- "$pattern" "$dir/$name.log"; then
    echo "FAILED $name: status $status, expected $expected and '$pattern'; it printed:"
    cat "$dir/$name.log"
    failures=$((failures + 1))
  fi
}
refused() { fails 2 "$@"; }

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
# A resumed run appends to its records: refused into an --out without them, or with other settings than they hold.
"$train" "${common[@]}" --out "$dir/saved" --checkpoint "$dir/saved.ckpt" > "$dir/saved.log"
cp "$dir/saved/config.json" "$dir/saved-config.json" && cp "$dir/saved/episodes.csv" "$dir/saved-episodes.csv"
refused resume_elsewhere "^train: --resume: --out $dir/p holds no records of a run \(config.json and episodes.csv\)" \
  "${common[@]}" --out "$dir/p" --resume "$dir/saved.ckpt"
refused resume_other "^train: --resume: the run in $dir/saved has agent.tau = 0.001, and these settings give 0.5; a \
resumed run keeps its settings but for train.steps, the total, and train.finish_last_episode$" \
  "${common[@]}" --out "$dir/saved" --resume "$dir/saved.ckpt" --agent.tau 0.5
# ... or from another run's checkpoint, one that is not a --checkpoint of a run, or to a total before its records end.
"$train" "${common[@]}" --agent.tau 0.5 --out "$dir/other" --checkpoint "$dir/other.ckpt" > "$dir/other.log"
refused resume_other_checkpoint "^train: --resume: the checkpoint $dir/other.ckpt has agent.tau = 0.5, and these \
settings give 0.001;" "${common[@]}" --out "$dir/saved" --resume "$dir/other.ckpt"
refused resume_final_agent "^train: --resume $dir/other/agent.ckpt: is not a checkpoint train saved with --checkpoint" \
  "${common[@]}" --out "$dir/saved" --resume "$dir/other/agent.ckpt"
refused resume_shorter "^train: --resume: train.steps 200 would end the run before its records do: the checkpoint is \
at step 400 of a run of train.steps 400; give train.steps 400 or more$" --env pendulum --algo ddpg --steps 200 \
  --warmup 100 --eval-episodes 1 --quiet --no-plot --out "$dir/saved" --resume "$dir/saved.ckpt"
# ... or into records that end before the checkpoint does (a run of 200 steps, a checkpoint of the same settings
# at 400): refused before config.json or summary.json is touched.
"$train" --env pendulum --algo ddpg --steps 200 --warmup 100 --eval-episodes 1 --quiet --no-plot --out "$dir/short" \
  > "$dir/short.log"
cp "$dir/short/config.json" "$dir/short-config.json" && cp "$dir/short/summary.json" "$dir/short-summary.json"
refused resume_fewer_rows "^train: --resume: $dir/short/episodes.csv holds 1 episodes, and the checkpoint \
$dir/saved.ckpt was saved after 2;" "${common[@]}" --out "$dir/short" --resume "$dir/saved.ckpt"
for f in config.json summary.json; do
  cmp -s "$dir/short/$f" "$dir/short-$f" || { echo "FAILED: a refused resume changed $f"; failures=$((failures + 1)); }
done
# A checkpoint that is one of the run's own records would be overwritten by it (the final agent.ckpt).
refused checkpoint_record "^train: --checkpoint $dir/saved/agent.ckpt: is agent.ckpt, a record train writes into \
--out $dir/saved;" "${common[@]}" --out "$dir/saved" --checkpoint "$dir/saved/agent.ckpt"
for f in config.json episodes.csv; do
  cmp -s "$dir/saved/$f" "$dir/saved-$f" || { echo "FAILED: a refused start changed $f"; failures=$((failures + 1)); }
done
# A flag given an empty value with '=' (what --out="$UNSET" becomes): CLI11 would take the next word for it.
pushd "$dir" > /dev/null
refused empty_assignment "^train: --out=: no value after '='" "${common[@]}" --out= --seed 4
refused empty_assignment_checkpoint "^train: --checkpoint=: no value after '='" "${common[@]}" --out "$dir/r" \
  --checkpoint= --quiet
if [ -e ./--seed ] || [ -e ./--quiet ]; then
  echo "FAILED: an empty --flag= took the next word"; failures=$((failures + 1))
fi
popd > /dev/null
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
# A choice given twice, under one name or both, is refused before a preset is applied or reported.
refused preset_twice \
  "^train: --preset: chosen twice \(--preset baselines2018, then --preset td3_modern\); give it once$" \
  "${common[@]}" --out "$dir/k" --preset baselines2018 --preset td3_modern
if grep -q "preset td3_modern:" "$dir/preset_twice.log"; then
  echo "FAILED preset_twice: the second preset was applied before the refusal"; failures=$((failures + 1))
fi
refused env_twice "^train: --env.name: chosen twice \(--env pendulum, then --env.name hopper\); give it once$" \
  --algo ddpg --env pendulum --env.name=hopper --out "$dir/l"
# An --out directory that cannot be made (here under a file) ends the run before training, naming the flag.
touch "$dir/file"
fails 1 out_under_file "^train: mapg: --out: $dir/file/m: cannot create the directory \(" \
  "${common[@]}" --out "$dir/file/m"
# Networks that no machine's address space holds (4 · 10^14 bytes a layer): the sizes named, no directory made.
fails 1 huge "^train: mapg: agent: not enough memory to build agent ddpg .*critic_hidden = \[10000000,10000000\]" \
  "${common[@]}" --out "$dir/n" --agent.critic_hidden 10000000,10000000
for out in a b c d e f g h i k l n p r; do
  if [ -e "$dir/$out" ]; then echo "FAILED: a refused start left $dir/$out behind"; failures=$((failures + 1)); fi
done
[ ! -e "$dir/g.ckpt.tmp" ] || { echo "FAILED: the writability check left $dir/g.ckpt.tmp"; failures=$((failures + 1)); }
[ "$failures" -eq 0 ] || exit 1
echo "unusable checkpoint paths refused before training, nothing left behind"
