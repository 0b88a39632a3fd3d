#!/bin/bash
# A quadviz campaign as a Slurm job array: one array task per shard, each writing its own results;
# then merge.sbatch, as a job that depends on the whole array (afterok), merges them.
#
#   N=8                                   # shards
#   JOB=$(sbatch --parsable --array=0-$((N - 1)) deploy/slurm/campaign.sbatch CAMPAIGN.toml OUT/)
#   sbatch --dependency=afterok:$JOB deploy/slurm/merge.sbatch OUT/ OUT/results.parquet
#
# Each task finds its shard in SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (quadviz reads
# them itself) and uses the CPUs Slurm gave it. OUT/ must be on a file system every node sees.
# QUADVIZ names the binary (default: quadviz on PATH).
#SBATCH --job-name=quadviz-campaign
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
campaign=${1:?usage: sbatch --array=0-N campaign.sbatch CAMPAIGN.toml OUT/}
out=${2:?usage: sbatch --array=0-N campaign.sbatch CAMPAIGN.toml OUT/}
mkdir -p "$out"
exec "${QUADVIZ:-quadviz}" campaign "$campaign" --quiet \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$out/shard-${SLURM_ARRAY_TASK_ID:?run as an array task}.parquet"
