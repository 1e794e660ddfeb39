#!/bin/bash
# Runs a small sharded sweep on Slurm through the repository's sbatch script and checks that the
# merged summary equals the same sweep run in one process (docs/cluster.md).
#
#   scripts/slurm-local.sh            # a one-node cluster on this machine (root), or any cluster
#   scripts/cluster-check.sh
#
# Builds tram (release), submits 3 shards of `--model bw,bi --grid speed=6,7 --duration 0.5` as a
# job array and the merge as a dependent job (scripts/cluster-sweep.sh), waits for the merge, runs
# the same sweep in one process, and compares the two summary.csv: the same header, the same
# rows, the same cells except wall_s and realtime_factor (the only machine-dependent columns).
# Exits non-zero on any difference. Not part of CI. The folders stay in $CHECK_DIR (default: a
# new folder under /tmp); SWEEP_ARGS and SHARDS override the sweep.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
shards=${SHARDS:-3}
read -r -a sweep_args <<<"${SWEEP_ARGS:---model bw,bi --grid speed=6,7 --duration 0.5}"
timeout_s=${CHECK_TIMEOUT:-900}
say() { echo "cluster-check: $*"; }
fail() {
    echo "cluster-check: FAIL: $*" >&2
    exit 1
}

command -v sbatch >/dev/null || fail "no sbatch: start a cluster first (scripts/slurm-local.sh)"
scontrol ping | grep -q UP || fail "slurmctld does not answer (scripts/slurm-local.sh)"

say "building tram (release)"
(cd "$repo" && cargo build --release -q -p tram)
export TRAM=${CARGO_TARGET_DIR:-$repo/target}/release/tram
[[ -x $TRAM ]] || fail "no $TRAM after the build"

work=${CHECK_DIR:-$(mktemp -d /tmp/tram-cluster-check.XXXXXX)}
mkdir -p "$work"
work=$(cd "$work" && pwd)
rm -rf "$work/cluster" "$work/single"
say "sweep: ${sweep_args[*]} in $shards shards; folders in $work"

submitted=$("$repo/scripts/cluster-sweep.sh" "$work/cluster" "$shards" "${sweep_args[@]}")
array=$(awk '$1 == "array" { print $2 }' <<<"$submitted")
merge=$(awk '$1 == "merge" { print $2 }' <<<"$submitted")
[[ -n $array && -n $merge ]] || fail "submission printed: $submitted"
say "submitted array job $array ($shards tasks) and merge job $merge (afterok:$array)"

# The state of a job while the controller remembers it (no accounting: `scontrol`, not `sacct`).
job_state() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort -u | paste -sd, -; }

start=$SECONDS
while squeue -h -j "$array,$merge" 2>/dev/null | grep -q .; do
    ((SECONDS - start < timeout_s)) || fail "jobs not finished after $timeout_s s: $(squeue -j "$array,$merge")"
    sleep 1
done
array_state=$(job_state "$array")
merge_state=$(job_state "$merge")
say "array job $array: $array_state; merge job $merge: $merge_state ($((SECONDS - start)) s)"
for f in "$work"/cluster/slurm-*.out; do
    sed "s|^|  $(basename "$f"): |" "$f"
done
[[ $array_state == COMPLETED ]] || fail "array job $array ended $array_state"
[[ $merge_state == COMPLETED ]] || fail "merge job $merge ended $merge_state"
merged=$work/cluster/merged/summary.csv
[[ -s $merged ]] || fail "no $merged"

say "the same sweep in one process"
"$TRAM" sweep "${sweep_args[@]}" --out "$work/single" --quiet
single=$work/single/summary.csv

# Each row of a summary.csv (after the header) as its cells without the timing columns, one
# `column=cell` a line, rows separated by a line `--- row N`: quoted cells (a status with a
# comma) are taken whole. Plain POSIX awk (Debian's mawk has no FPAT).
normalize() {
    awk '
    function cells(line, out,    n, i, c, cell, quoted) {
        n = 0; cell = ""; quoted = 0
        for (i = 1; i <= length(line); i++) {
            c = substr(line, i, 1)
            if (quoted) {
                if (c == "\"" && substr(line, i + 1, 1) == "\"") { cell = cell c; i++ }
                else if (c == "\"") quoted = 0
                else cell = cell c
            } else if (c == "\"") quoted = 1
            else if (c == ",") { out[++n] = cell; cell = "" }
            else cell = cell c
        }
        out[++n] = cell
        return n
    }
    NR == 1 {
        width = cells($0, head)
        for (i = 1; i <= width; i++) skip[i] = (head[i] == "wall_s" || head[i] == "realtime_factor")
        next
    }
    {
        n = cells($0, row)
        if (n != width) { printf "row %d has %d cells, the header %d\n", NR - 1, n, width; bad = 1 }
        print "--- row " NR - 1
        for (i = 1; i <= n; i++) if (!skip[i]) print head[i] "=" row[i]
    }
    END { exit bad }' "$1"
}

normalize "$merged" >"$work/merged.cells" || fail "malformed $merged"
normalize "$single" >"$work/single.cells" || fail "malformed $single"
rows=$(($(wc -l <"$single") - 1))
merged_rows=$(($(wc -l <"$merged") - 1))
columns=$(head -n 1 "$single" | tr ',' '\n' | wc -l)
compared=$(grep -vc '^--- row' "$work/single.cells" || true)
ok_rows=$(grep -c '^status=ok$' "$work/single.cells" || true)
say "merged: $merged_rows rows; one process: $rows rows ($ok_rows ok), $columns columns"
if ! diff -u "$work/single.cells" "$work/merged.cells" >"$work/cells.diff"; then
    head -n 40 "$work/cells.diff" >&2
    fail "the merged summary differs from the one-process sweep (all of it: $work/cells.diff)"
fi
[[ $(head -n 1 "$merged") == $(head -n 1 "$single") ]] || fail "the headers differ"
say "compared $rows rows x $((columns - 2)) columns (all but wall_s, realtime_factor): $compared cells identical"
if cmp -s "$work/cluster/merged/sweep.json" "$work/single/sweep.json"; then
    say "merged sweep.json equals the one-process sweep.json"
else
    diff -u "$work/single/sweep.json" "$work/cluster/merged/sweep.json" >&2 || true
    fail "sweep.json differs"
fi
say "PASS"
