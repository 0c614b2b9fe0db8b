#!/bin/sh
# Times two builds of `examples/instruction_counts` at the same moment, each pinned to its own
# core and the cores swapped every round, so that both see the same load on this machine (whose
# speed drifts by ±30 % within a day and 2× between days: only side-by-side times compare).
#
#   scripts/side-by-side.sh OLD_BINARY NEW_BINARY MODEL.toml N [ROUNDS [JOB]]
#
# Each round runs `BINARY JOB MODEL N` under both (JOB `modal`, the default: N full analyses by
# the Newton route; `fixed`: N full analyses of a 3-DOF model on the fixed-size path, as
# `modal/full_analysis/fixed` of `cargo bench --bench modal`) and prints the time per analysis
# and NEW/OLD; the last line is the geometric mean of the ratios. Six rounds by default.
# Build each binary with `cargo build --release --example instruction_counts` and copy
# `target/release/examples/instruction_counts` away before building the other. Needs `taskset`
# (util-linux) and two cores.
set -eu
if [ $# -lt 4 ]; then
    echo "usage: $0 OLD_BINARY NEW_BINARY MODEL.toml N [ROUNDS [JOB]]" >&2
    exit 2
fi
old=$1 new=$2 model=$3 n=$4 rounds=${5:-6} job=${6:-modal}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
round=1
while [ "$round" -le "$rounds" ]; do
    if [ $((round % 2)) -eq 1 ]; then a=0 b=1; else a=1 b=0; fi
    (
        start=$(date +%s.%N)
        taskset -c "$a" "$old" "$job" "$model" "$n" >/dev/null
        echo "$start $(date +%s.%N)" >"$work/old"
    ) &
    (
        start=$(date +%s.%N)
        taskset -c "$b" "$new" "$job" "$model" "$n" >/dev/null
        echo "$start $(date +%s.%N)" >"$work/new"
    ) &
    wait
    echo "$(cat "$work/old") $(cat "$work/new")"
    round=$((round + 1))
done | awk -v n="$n" '{
    a = ($2 - $1) / n * 1e6; b = ($4 - $3) / n * 1e6; r = b / a; s += log(r)
    printf "old %.2f us  new %.2f us  new/old %.3f\n", a, b, r
} END { printf "geometric mean new/old %.3f\n", exp(s / NR) }'
