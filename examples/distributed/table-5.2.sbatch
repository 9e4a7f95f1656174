#!/usr/bin/env bash
# Table 5.2's grid (75 runs of 2M steps) over a Slurm allocation (docs/distributed.md): rank 0 hands the runs out,
# every other rank runs one at a time, so 4 nodes of 32 cores run 127 at once (all 75 here). The experiment's
# directory must be on a file system every node sees. Submit from the build's checkout:
#   sbatch examples/distributed/table-5.2.sbatch
# Resubmitted after a time limit or a failure, the same command skips the complete runs and resumes the others.
#SBATCH --job-name=mapg-table-5.2
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=mapg-table-5.2-%j.log
set -euo pipefail
# One thread per run: the runs, not Eigen, use the cores.
export OMP_NUM_THREADS=1
srun --mpi=pmix build/examples/mapg-experiment examples/experiments/table-5.2.json --out runs/table-5.2
