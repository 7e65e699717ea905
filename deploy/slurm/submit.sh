#!/bin/bash
# Plan a study and submit it to Slurm: an array of SHARDS tasks (at most CAP
# running at once) and the merge as a job depending on the array.
#
#   deploy/slurm/submit.sh STUDY OUT [SHARDS] [CAP]
#
# OUT must be on a file system every node sees. TERRASIM (default: the
# release binary of this checkout) must be runnable on every node, as must
# the study's scenario and its files (the manifest holds absolute paths).
# Prints the array's and the merge's job ids.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
study=${1:?usage: submit.sh STUDY OUT [SHARDS] [CAP]}
out=${2:?usage: submit.sh STUDY OUT [SHARDS] [CAP]}
shards=${3:-4}
cap=${4:-$shards}
terrasim=${TERRASIM:-$here/../../target/release/terrasim}
terrasim=$(realpath "$terrasim")
mkdir -p "$out"
out=$(realpath "$out")
"$terrasim" plan "$study" --out "$out" >&2
export TERRASIM=$terrasim MANIFEST=$out/manifest.json
array=$(sbatch --parsable --chdir="$out" --array="0-$((shards - 1))%$cap" \
  --export=ALL,TERRASIM,MANIFEST "$here/study.sbatch")
merge=$(sbatch --parsable --chdir="$out" --dependency="afterok:$array" \
  --export=ALL,TERRASIM,MANIFEST "$here/merge.sbatch")
echo "$array $merge"
