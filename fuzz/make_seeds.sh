#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora into fuzz/corpus/<target>/: the shipped experiment files and tracks, and
# what make_seeds.cpp writes (checkpoints of tiny networks, train's config.json for the pendulum with each agent,
# SCR datagrams). Run it from anywhere after a change of a file format; commit what it writes. It replaces the
# generated and copied seeds and keeps the regression inputs (files named crash-*, see README.md).
#
#   fuzz/make_seeds.sh [C++ compiler, default c++]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
compiler="${1:-c++}"
corpus="$here/corpus"

mkdir -p "$corpus"/{experiment_file,config_json,scr_datagram,track_file,checkpoint_file}
find "$corpus" -type f ! -name 'crash-*' -delete

cp "$root"/examples/experiments/*.json "$corpus/experiment_file/"
cp "$root"/examples/torcs/tracks/*.trk "$corpus/track_file/"

build="$(mktemp -d)"
trap 'rm -rf "$build"' EXIT
"$compiler" -std=c++20 -O1 -I"$root/include" -I"$root/examples" -I/usr/include/eigen3 -DMAPG_VERSION='"seed"' \
  "$here/make_seeds.cpp" -o "$build/make_seeds" -pthread
"$build/make_seeds" "$corpus"
du -sh "$corpus"
