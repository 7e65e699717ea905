#!/bin/bash
# One shard of a planned study per array task: terrasim takes K and N from
# SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT (counted from
# SLURM_ARRAY_TASK_MIN). Submitted by submit.sh with
#   --array=0-(N-1)%CAP  --export=ALL,TERRASIM=...,MANIFEST=...
# Each run's result is written atomically and skipped when present, so a
# requeued or retried task redoes nothing.
#SBATCH --job-name=terrasim-study
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${TERRASIM:?path of the terrasim binary}" "${MANIFEST:?path of manifest.json}"
exec "$TERRASIM" run "$MANIFEST" --threads "${SLURM_CPUS_PER_TASK:-1}"
