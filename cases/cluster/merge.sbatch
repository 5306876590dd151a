#!/usr/bin/env bash
# Join the N shards of a map written by map.sbatch into DIR/merged: the same table and
# figures as one single-process run. Submit it to start once every array task succeeded:
#
#   jobid=$(sbatch --parsable --array=1-N cases/cluster/map.sbatch N DIR [map arguments...])
#   sbatch --dependency=afterok:$jobid cases/cluster/merge.sbatch N DIR [merge arguments...]
#
# merge refuses shards of different grids, a shard given twice and missing points, naming the
# shard to run again.
#
# Environment: MAGLEV = the maglev-damping binary (default: maglev-damping on PATH).
#SBATCH --job-name=maglev-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=maglev-merge-%j.out
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch $0 N DIR [merge arguments, e.g. --cut VALUE]" >&2
    exit 2
fi
shards=$1
dir=$2
shift 2
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
shard_dirs=()
for i in $(seq 1 "$shards"); do shard_dirs+=("$dir/shard-$i"); done
exec "${MAGLEV:-maglev-damping}" merge "${shard_dirs[@]}" --out "$dir/merged" "$@"
