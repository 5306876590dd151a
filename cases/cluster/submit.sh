#!/usr/bin/env bash
# Submit a map as an N-task job array plus the dependent merge job; prints both job ids.
#
#   cases/cluster/submit.sh N DIR [map arguments...]
#   e.g. cases/cluster/submit.sh 20 /scratch/$USER/pitch-map argonne-two-scm \
#          --speeds 5:60:0.5 --vary magnets.pole_pitch_m=1.5:2.4:0.05 --method floquet
#
# Extra sbatch options (partition, time limit, CPUs per task) go in SBATCH_ARGS, e.g.
#   SBATCH_ARGS="--partition=short --time=02:00:00 --cpus-per-task=4"
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: $0 N DIR [map arguments...]" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
shards=$1
dir=$2
shift 2
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array=1-"$shards" "$here/map.sbatch" "$shards" "$dir" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency=afterok:"$array" "$here/merge.sbatch" "$shards" "$dir")
echo "array job $array ($shards shards into $dir/shard-*), merge job $merge (into $dir/merged)"
