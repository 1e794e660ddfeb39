#!/bin/bash
# Submits a `tram sweep` to Slurm: the shards as a job array of scripts/sweep.sbatch, then the
# merge as a job that runs when every shard succeeded (docs/cluster.md).
#
#   scripts/cluster-sweep.sh OUT N SWEEP-ARGS...
#
# Prints two lines, `array JOBID` and `merge JOBID`; the merged summary is OUT/merged/summary.csv.
# Extra sbatch options (partition, time limit, CPUs per task) go in $SBATCH_OPTIONS, e.g.
# SBATCH_OPTIONS="-p short -t 1:00:00 -c 4".
set -euo pipefail

(($# >= 3)) || {
    echo "usage: $0 OUT N SWEEP-ARGS..." >&2
    exit 2
}
out=$1 shards=$2
shift 2
script=$(cd "$(dirname "$0")" && pwd)/sweep.sbatch
mkdir -p "$out"
# shellcheck disable=SC2086 # SBATCH_OPTIONS is a list of options
array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --array=0-$((shards - 1)) \
    --output="$out/slurm-%A_%a.out" "$script" run "$out" "$shards" "$@")
array=${array%%;*} # `--parsable` may append ";cluster"
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_OPTIONS:-} --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
    --job-name=tram-sweep-merge --output="$out/slurm-%j-merge.out" "$script" merge "$out" "$shards")
merge=${merge%%;*}
echo "array $array"
echo "merge $merge"
