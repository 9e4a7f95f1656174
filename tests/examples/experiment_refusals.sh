#!/usr/bin/env bash
# The experiment runner refuses a file's mistakes before anything runs (status 1, the file and what is wrong, nothing
# written): two envs whose run ids come out alike, a setting train refuses (tau 2), a track that does not exist,
# a report kind the report script does not know and an output directory it cannot make. A run that fails later is
# summed up by train's error line, not by the usage text after it.
# Usage: experiment_refusals.sh MAPG_EXPERIMENT_PROGRAM TRAIN_PROGRAM SCRATCH_DIR
set -uo pipefail
runner=$1
train=$2
dir=$3
rm -rf "$dir" && mkdir -p "$dir"
failures=0

# write NAME ENVS AGENT_SETTINGS REPORTS: an experiment file of one agent and one seed.
write() {
  cat > "$dir/$1.json" <<JSON
{"format": "mapg.experiment", "version": 2, "name": "$1", "envs": $2,
 "agents": [{"label": "A", "settings": {"agent": $3}}], "seeds": [1],
 "settings": {"train": {"steps": 400, "warmup_steps": 100}, "evaluation": {"episodes": 1}},
 "reports": $4}
JSON
}
# refused NAME PATTERN [FLAGS...]: the runner exits 1 on NAME.json, prints PATTERN and writes nothing.
refused() {
  local name=$1 pattern=$2
  shift 2
  "$runner" "$dir/$name.json" --train "$train" --jobs 1 --out "$dir/out-$name" "$@" > "$dir/$name.log" 2>&1
  local status=$?
  if [ "$status" -ne 1 ] || ! grep -Fq -- "$pattern" "$dir/$name.log"; then
    echo "FAILED $name: status $status, expected 1 and '$pattern'; it printed:"
    cat "$dir/$name.log"
    failures=$((failures + 1))
  fi
  if [ -e "$dir/out-$name" ]; then echo "FAILED $name: the refused experiment wrote $dir/out-$name"; failures=$((failures + 1)); fi
}

mkdir -p "$dir/a"
cp "$(dirname "$0")/../../examples/torcs/tracks/oval.trk" "$dir/a/b.trk"
cp "$dir/a/b.trk" "$dir/a b.trk"
write ids "[\"torcs:$dir/a b.trk\", \"torcs:$dir/a/b.trk\"]" '{"name": "ddpg"}' '[]'
refused ids "would share the run directory runs/"
write tau '["pendulum"]' '{"name": "ddpg", "tau": 2}' '[]'
refused tau "tau.json: agents[0] ('A') on env 'pendulum': --agent.tau: must be in (0, 1] (got 2)"
write track '["torcs:nowhere"]' '{"name": "ddpg"}' '[]'
refused track "no shipped track named 'nowhere'"
write kind '["pendulum"]' '{"name": "ddpg"}' '[{"kind": "score_tabel"}]'
refused kind "kind.json: field \"reports[0].kind\" is 'score_tabel'; known kinds: score_table"
refused kind "kind.json: field \"reports[0].kind\" is 'score_tabel'" --dry-run

# An output directory that cannot be made (here under a file): refused before any run starts, naming --out.
write good '["pendulum"]' '{"name": "ddpg"}' '[]'
touch "$dir/file"
"$runner" "$dir/good.json" --train "$train" --jobs 1 --no-report --out "$dir/file/out" > "$dir/out.log" 2>&1
status=$?
if [ "$status" -ne 1 ] || ! grep -Fq "mapg-experiment: mapg: --out: $dir/file/out/runs: cannot create the directory (" \
    "$dir/out.log" || grep -q "started" "$dir/out.log"; then
  echo "FAILED out: status $status, expected 1 and the --out directory named before any run; it printed:"
  cat "$dir/out.log"
  failures=$((failures + 1))
fi

# A flag given an empty value with '=' (what --out="$UNSET" becomes) is refused: CLI11 would take the next word.
(cd "$dir" && "$runner" "$dir/good.json" --train "$train" --jobs 1 --out= --dry-run > "$dir/empty.log" 2>&1)
status=$?
if [ "$status" -ne 2 ] || ! grep -Fq "mapg-experiment: --out=: no value after '='" "$dir/empty.log" ||
    [ -e "$dir/--dry-run" ]; then
  echo "FAILED empty: status $status, expected 2, the flag named and nothing written; it printed:"
  cat "$dir/empty.log"
  failures=$((failures + 1))
fi

# A run that fails: train's error line in the summary, though a usage text follows it in the log.
cat > "$dir/failing-train" <<'SH'
#!/bin/sh
case " $* " in
  *" --dry-run "*) echo '{"train": {"steps": 400}, "evaluation": {"episodes": 1, "samplers": ["uniform"]}}'; exit 0;;
esac
echo "training ddpg"
echo "train: --agent.something: the reason it failed" >&2
echo "" >&2
for i in 1 2 3 4 5 6 7 8; do echo "  usage line $i" >&2; done
exit 2
SH
chmod +x "$dir/failing-train"
write failing '["pendulum"]' '{"name": "ddpg"}' '[]'
"$runner" "$dir/failing.json" --train "$dir/failing-train" --jobs 1 --no-report --out "$dir/out-failing" \
  > "$dir/failing.log" 2>&1
status=$?
if [ "$status" -ne 1 ] || ! grep -q "FAILED   pendulum-ddpg-s1: train exited with status 2: --agent.something: the reason it failed" \
    "$dir/failing.log"; then
  echo "FAILED failing: status $status; the summary does not show train's error line:"
  cat "$dir/failing.log"
  failures=$((failures + 1))
fi
[ "$failures" -eq 0 ] || exit 1
echo "the runner refused every mistake before anything ran, and summed up a failed run by train's error line"
