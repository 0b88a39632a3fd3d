#!/bin/bash
# Merge a campaign's shard results (see campaign.sbatch): submit it with
# --dependency=afterok:ARRAYJOB so that it runs once every shard has succeeded.
#
#   sbatch --dependency=afterok:$JOB deploy/slurm/merge.sbatch OUT/ OUT/results.parquet
#
# quadviz refuses to merge an incomplete shard set (exit 1); exec passes that on: the job fails.
#SBATCH --job-name=quadviz-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%j.out
set -euo pipefail
shards=${1:?usage: merge.sbatch OUT/ MERGED.parquet}
merged=${2:?usage: merge.sbatch OUT/ MERGED.parquet}
exec "${QUADVIZ:-quadviz}" campaign merge "$shards" --out "$merged" --summary "${merged%.parquet}.json"
