#!/usr/bin/env bash
# Instruction counts of skyfront's hot paths under valgrind's callgrind: stable numbers to judge
# a change by, where times on a shared machine are not (docs/benchmarks.md, "How to measure").
#
#   scripts/callgrind.sh [workload ...]
#
# Workloads (crates/trajectory/benches/instructions.rs): evaluate (one evaluation of the paper
# scenario), floor (the same arithmetic as plain scalar Rust), batch (one serial swarm batch of
# M = 500), build1000 (the problem build with 1,000 threats), terrain (the paper's default
# terrain), init500 (the feasible initialiser, 500 positions), and the airspace cases of issue 23,
# airspace:<octagons|real>:<free|aware|planned>:<zones|none>:<evaluate|batch|lengths|entries|paths>
# (instructions.rs, `airspace`). Default: evaluate floor batch.
#
# Each workload runs at r and 2r repetitions; the difference divided by r is the count of one
# repetition without the setup. Needs valgrind; builds the driver with the bench profile.
set -euo pipefail
cd "$(dirname "$0")/.."

workloads=("$@")
if [ ${#workloads[@]} -eq 0 ]; then
    workloads=(evaluate floor batch)
fi

binary=$(cargo bench --no-run -p skyfront-trajectory --bench instructions --message-format=json 2>/dev/null \
    | grep '"executable":"[^"]*instructions' | sed 's/.*"executable":"\([^"]*\)".*/\1/' | tail -1)
if [ -z "$binary" ]; then
    echo "could not build the instruction driver" >&2
    exit 1
fi

repetitions() {
    case "$1" in
        evaluate | floor) echo 2000 ;;
        batch) echo 4 ;;
        build1000 | terrain | init500) echo 1 ;;
        airspace:*:batch) echo 1 ;;
        airspace:*) echo 400 ;;
        *) echo "unknown workload $1" >&2; exit 2 ;;
    esac
}

count() {
    # Instructions executed by the whole run (callgrind's "Collected" total).
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$binary" "$1" "$2" 2>&1 \
        | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}

printf '%-10s %14s  %s\n' workload instructions "per repetition"
for workload in "${workloads[@]}"; do
    r=$(repetitions "$workload")
    single=$(count "$workload" "$r")
    double=$(count "$workload" $((2 * r)))
    printf '%-10s %14d  (r = %d)\n' "$workload" $(((double - single) / r)) "$r"
done
