#!/usr/bin/env bash
# One shard of a stability map, as one task of a Slurm job array.
#
#   sbatch --array=1-N cases/cluster/map.sbatch N DIR [map arguments...]
#
# Task I of the array runs
#   maglev-damping map [map arguments...] --shard I/N --out DIR/shard-I --resume
# so a task that was killed (time limit, pre-emption, scancel) and submitted again with
#   sbatch --array=I cases/cluster/map.sbatch N DIR [same map arguments...]
# keeps its finished points and computes only the missing ones. N is an argument (not taken
# from the array size) so that such a resubmission of one task still knows the shard count.
# Join the shards with cases/cluster/merge.sbatch (see cases/cluster/README.md).
#
# Environment: MAGLEV = the maglev-damping binary (default: maglev-damping on PATH).
# Threads per task = --cpus-per-task (RAYON_NUM_THREADS); the numbers do not depend on it.
#SBATCH --job-name=maglev-map
#SBATCH --cpus-per-task=1
#SBATCH --output=maglev-map-%A_%a.out
set -euo pipefail
if [ $# -lt 2 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "usage: sbatch --array=1-N $0 N DIR [map arguments...]" >&2
    exit 2
fi
shards=$1
dir=$2
shift 2
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
mkdir -p "$dir"
exec "${MAGLEV:-maglev-damping}" map "$@" --shard "$SLURM_ARRAY_TASK_ID/$shards" --out "$dir/shard-$SLURM_ARRAY_TASK_ID" --resume
