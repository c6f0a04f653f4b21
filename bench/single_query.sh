#!/usr/bin/env bash
# The single-point query (the control loop's f(x)) with the reference subnets against the fast
# kernels', side by side: the INN's share in one process (BM_InnInverseSingle, second argument 0
# reference, 1 fast), then the whole policy query and one robot control step with
# SDDT_INN_KERNELS=reference and without, in turn, ROUNDS times. Prints the raw lines, then the
# median of each and the ratio of medians.
#   bench/single_query.sh BUILD_DIR [ROUNDS]
set -euo pipefail
BUILD="${1:?build directory}"
ROUNDS="${2:-3}"
POLICY="$BUILD/bench/policy_bench"
ROBOT="$BUILD/bench/robot_bench"
for b in "$POLICY" "$ROBOT"; do
  [ -x "$b" ] || { echo "single_query.sh: $b is missing (build with SDDT_BUILD_BENCHMARKS=ON)" >&2; exit 1; }
done
run() {  # LABEL KERNELS BINARY FILTER: one line per benchmark, "LABEL NAME MICROSECONDS"
  local label=$1 kernels=$2 binary=$3 filter=$4
  env ${kernels:+SDDT_INN_KERNELS=$kernels} "$binary" --benchmark_filter="$filter" \
      --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>/dev/null |
    awk -v label="$label" '$1 ~ /_median$/ { if ($3 != "us") { print "unit " $3 > "/dev/stderr"; exit 1 }
                                 sub(/_median$/, "", $1); print label, $1, $2 }'
}
raw=$(mktemp)
trap 'rm -f "$raw"' EXIT
echo "# BM_InnInverseSingle/ARCH/KERNELS/SECOND (KERNELS 0 reference, 1 fast; one process)"
run inn "" "$POLICY" 'BM_InnInverseSingle' | tee -a "$raw"
for round in $(seq "$ROUNDS"); do
  echo "# round $round: policy query and control step, reference then fast"
  for kernels in reference ""; do
    label=${kernels:-fast}
    run "$label" "$kernels" "$POLICY" 'BM_PolicyVelocitySingle/[034]$' | tee -a "$raw"
    run "$label" "$kernels" "$ROBOT" 'BM_ControlStep|BM_PolicyVelocityWorld' | tee -a "$raw"
  done
done
echo
echo "| benchmark | reference (median, us) | fast (median, us) | ratio |"
echo "|---|---:|---:|---:|"
/usr/bin/python3 - "$raw" <<'EOF'
import statistics, sys
rows = {}
for line in open(sys.argv[1]):
    label, name, us = line.split()
    if label == "inn":  # BM_InnInverseSingle/A/K/S: K is the column
        parts = name.split("/")
        label = "fast" if parts[2] == "1" else "reference"
        name = "/".join(parts[:2] + parts[3:])
    rows.setdefault(name, {}).setdefault(label, []).append(float(us))
for name, by in rows.items():
    ref, fast = statistics.median(by["reference"]), statistics.median(by["fast"])
    print(f"| `{name}` | {ref:.2f} | {fast:.2f} | {ref / fast:.2f}x |")
EOF
