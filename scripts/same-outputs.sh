#!/usr/bin/env bash
# Whether two skyfront binaries write the same files, byte for byte: the check that a speed-up
# changed no result for a seed (docs/benchmarks.md, "How to measure").
#
#   scripts/same-outputs.sh REFERENCE_BINARY NEW_BINARY
#
# Runs both on BNH, OSY and DTLZ2 (BB-CMOPSO at reserves of 100 and 500, 25,000 evaluations;
# NSGA-II, 250 generations), the default plan (2 threads), `plan --iterations 60 --threads 1`
# and an NSGA-II plan of 100 iterations, then compares every written file with `cmp`. Exits 1
# on the first run that fails and lists every file that differs. A few seconds per binary.
set -uo pipefail
if [ $# -ne 2 ]; then
    echo "usage: $0 REFERENCE_BINARY NEW_BINARY" >&2
    exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run_all() {
    local binary=$1 out=$2
    mkdir -p "$out"
    for problem in bnh osy dtlz2; do
        for reserve in 100 500; do
            "$binary" optimize --problem "$problem" --algorithm bb-cmopso --reserve "$reserve" \
                --evaluations 25000 --output "$out/$problem-bb-$reserve.csv" >/dev/null || return 1
        done
        "$binary" optimize --problem "$problem" --algorithm nsga2 \
            --output "$out/$problem-nsga2.csv" >/dev/null || return 1
    done
    "$binary" plan --out "$out/plan-default" >/dev/null 2>&1 || return 1
    "$binary" plan --iterations 60 --threads 1 --out "$out/plan-60" >/dev/null 2>&1 || return 1
    "$binary" plan --algorithm nsga2 --iterations 100 --out "$out/plan-nsga2" >/dev/null 2>&1 || return 1
}
run_all "$1" "$work/reference" || { echo "the reference binary failed" >&2; exit 1; }
run_all "$2" "$work/new" || { echo "the new binary failed" >&2; exit 1; }
status=0
for file in $(cd "$work/reference" && find . -type f | sort); do
    if ! cmp -s "$work/reference/$file" "$work/new/$file"; then
        echo "differs: ${file#./}"
        status=1
    fi
done
[ $status -eq 0 ] && echo "every written file is byte-identical"
exit $status
