#!/bin/bash
# One shard of a 3D (fcc) growth-rate map per task of a Slurm job array: task I of N runs
# `sphstab map ... --shard I/N` and writes parts/map_I.csv. The array indices must be 1..N
# (`--array=1-N`; Slurm sets SLURM_ARRAY_TASK_COUNT to N). Merge the parts afterwards with
# merge.sh, as a job that starts once every task has succeeded:
#
#   jobid=$(sbatch --parsable analysis/slurm/map_array.sh)
#   sbatch --dependency=afterok:${jobid%%;*} analysis/slurm/merge.sh
#
# Outside Slurm, the same shard: SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=4 bash map_array.sh
#
#SBATCH --job-name=sphstab-map
#SBATCH --array=1-4
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=map_%A_%a.log
set -euo pipefail

sphstab=${SPHSTAB:-sphstab}
parts=${PARTS:-parts}
id=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N, or set SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT}
count=${SLURM_ARRAY_TASK_COUNT:?not an array task: SLURM_ARRAY_TASK_COUNT is unset}
# The map's rows are computed in parallel on the task's CPUs.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

mkdir -p "$parts"
"$sphstab" map --kernel cubic-spline,wendland-c2,wendland-c4 --lattice fcc \
    --spacing 0.5:2.0:40 --stress -0.5:0.5:41 --k-samples 16 \
    --shard "$id/$count" --out "$parts/map_$id.csv"
