#!/usr/bin/env bash
# The single-point query of this tree's build/bench/policy_bench (A) against the same binary on
# another libsddt_core (B: LD_LIBRARY_PATH=OLD_CORE_LIB_DIR), in turn, ROUNDS rounds, three
# repetitions each; prints each round's medians in microseconds. The rows: the policy query on
# random models (architectures 0, 3 and 4) and on the paper shapes' fits (BM_PolicyVelocityFitted:
# each process fits the eight shapes first, about 20 s, with its own library's batched passes),
# and the INN's share of it without and with second derivatives (BM_InnInverseSingle ARCH/1/SECOND).
#   bench/results/single_query/side_by_side.sh OLD_CORE_LIB_DIR [ROUNDS]
set -euo pipefail
old_core="${1:?directory of the other libsddt_core}"; rounds="${2:-3}"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "side_by_side.sh: ROUNDS must be a positive integer, not '$rounds'" >&2; exit 1; }
[ -e "$old_core/libsddt_core.so.0" ] || { echo "side_by_side.sh: $old_core has no libsddt_core.so.0" >&2; exit 1; }
old_core="$(cd "$old_core" && pwd)"
cd "$(dirname "$0")/../../.."
bench=build/bench/policy_bench
[ -x "$bench" ] || { echo "side_by_side.sh: $bench is missing (build with SDDT_BUILD_BENCHMARKS=ON)" >&2; exit 1; }
# B must really load the other library (the loader falls back to the build's own silently).
env LD_LIBRARY_PATH="$old_core" ldd "$bench" | grep -q "$old_core/libsddt_core.so.0" ||
  { echo "side_by_side.sh: $bench does not load $old_core/libsddt_core.so.0 with LD_LIBRARY_PATH" >&2; exit 1; }
filter='BM_PolicyVelocitySingle/[034]$|BM_InnInverseSingle/[34]/1/[01]$|BM_PolicyVelocityFitted/'
log="$(mktemp)"; trap 'rm -f "$log"' EXIT
run() {  # LABEL [ENV]: "NAME MEDIAN_US" per benchmark
  echo "# $1"
  if ! env ${2:+"$2"} "$bench" --benchmark_filter="$filter" --benchmark_repetitions=3 \
      --benchmark_report_aggregates_only=true 2>"$log" > "$log.out"; then
    echo "side_by_side.sh: $bench failed ($1):" >&2; cat "$log" >&2; rm -f "$log.out"; exit 1
  fi
  awk '$1 ~ /_median$/ { if ($3 != "us") { print "unit " $3 > "/dev/stderr"; exit 1 } print $1, $2 }' "$log.out"
  grep -i "error" "$log.out" >&2 || true  # a row skipped with an error
  rm -f "$log.out"
}
for round in $(seq "$rounds"); do
  run "round $round, B"  "LD_LIBRARY_PATH=$old_core"
  run "round $round, A"
done
