#!/bin/bash
# The merge, as a job that depends on the whole array (afterok): writes
# merged.csv and report.md beside the manifest; fails (exit 1) when runs are
# missing or made from other inputs.
#SBATCH --job-name=terrasim-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-merge-%j.out
set -euo pipefail
: "${TERRASIM:?path of the terrasim binary}" "${MANIFEST:?path of manifest.json}"
exec "$TERRASIM" merge "$(dirname "$MANIFEST")"
