#!/usr/bin/env bash
# The README's first command: installs the Debian packages that are missing, builds the `train` program,
# and trains MAPG with M = 10 action heads on the pendulum swing-up for 30k steps, then evaluates it the
# thesis's way (mean return ± 3σ over 100 noise-free episodes). About a minute on 2 cores, most of it the
# build; the training learns (mean evaluation return around −150, where an untrained policy scores ~ −1200).
#
#   scripts/demo.sh                 # as root on Debian 12 (no sudo needed)
#   scripts/demo.sh --seed 2        # extra arguments go to the train program (see build/examples/train --help)
#
# It ends with the evaluation line and the paths of the run records (config.json, episodes.csv, eval.csv)
# and of the learning curve (learning_curve.png) under runs/pendulum-mapg-M10-s<seed>/.
set -euo pipefail

cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build
cmake --build build -j2 --target train
build/examples/train --env pendulum --algo mapg --heads 10 --steps 30000 "$@"
