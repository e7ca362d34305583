#!/bin/bash
# Merges the parts of map_array.sh into map_fcc.csv (byte for byte the CSV the unsharded
# `sphstab map` writes) and its heatmap map_fcc.png/.svg. Submit it to start after the array:
#
#   jobid=$(sbatch --parsable analysis/slurm/map_array.sh)
#   sbatch --dependency=afterok:${jobid%%;*} analysis/slurm/merge.sh
#
# `sphstab merge` refuses (exit code 2, one line, nothing written) a missing or duplicate
# shard, parts of different maps, or a file that is not a shard.
#
#SBATCH --job-name=sphstab-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:10:00
#SBATCH --output=merge_%j.log
set -euo pipefail

sphstab=${SPHSTAB:-sphstab}
parts=${PARTS:-parts}
"$sphstab" merge "$parts"/map_*.csv --out map_fcc.csv --plot map_fcc.png
