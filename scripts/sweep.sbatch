#!/bin/bash
# A `tram sweep` as a Slurm job array (docs/cluster.md): one array task per shard, each into its
# own folder, and the merge as a job that depends on the array.
#
#   jid=$(sbatch --parsable --array=0-$((N-1)) scripts/sweep.sbatch run OUT N SWEEP-ARGS...)
#   sbatch --dependency=afterok:$jid -o merge-%j.out scripts/sweep.sbatch merge OUT N
#
# (scripts/cluster-sweep.sh submits both.) Array task i runs shard i+1 of N into OUT/shard-<i+1>;
# the merge joins OUT/shard-1 ... OUT/shard-N into OUT/merged (and fails if a case is missing or
# doubled). SWEEP-ARGS are those of `tram sweep` (or one sweep file), without --out, --shard and
# --jobs: each task runs as many worker threads as it has CPUs (`sbatch -c`, default 1).
# A task requeued or submitted again resumes its folder (finished rows are kept).
# The program is $TRAM (default: `tram` on the PATH); sbatch passes the environment on.
#SBATCH --job-name=tram-sweep
# The log of array task i of job A (give the merge its own -o: it is not an array task).
#SBATCH --output=tram-sweep-%A_%a.out
#SBATCH --cpus-per-task=1
set -euo pipefail

TRAM=${TRAM:-tram}
usage() {
    echo "usage: sbatch --array=0-<N-1> $0 run OUT N SWEEP-ARGS... | sbatch $0 merge OUT N" >&2
    exit 2
}
(($# >= 3)) || usage
mode=$1 out=$2 shards=$3
shift 3
[[ $shards =~ ^[1-9][0-9]*$ ]] || usage

case $mode in
run)
    task=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-$((shards - 1))}
    k=$((task + 1))
    ((k <= shards)) || {
        echo "array task $task is beyond the $shards shards" >&2
        exit 2
    }
    echo "tram-sweep: job ${SLURM_ARRAY_JOB_ID:-?} task $task: shard $k/$shards on $(hostname) into $out/shard-$k"
    exec "$TRAM" sweep "$@" --shard "$k/$shards" --out "$out/shard-$k" \
        --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
    ;;
merge)
    (($# == 0)) || usage
    dirs=()
    for ((k = 1; k <= shards; k++)); do dirs+=("$out/shard-$k"); done
    exec "$TRAM" sweep merge "${dirs[@]}" --out "$out/merged"
    ;;
*) usage ;;
esac
