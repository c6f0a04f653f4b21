#!/usr/bin/env bash
# Runs the solver comparison on the silhouette dataset and records the machine it ran on.
#
#   bench/run_benchmarks.sh [BUILD_DIR] [OUT_DIR]
#
# Environment (defaults in brackets):
#   SOLVERS   [default,lbfgs-smooth,ipopt,nlopt-mma,adam]  comma-separated Fit solvers
#   SHAPES    [all shapes of the manifest]                 e.g. whale,dog,flower,eagle,star,knight,arrow,pentagon
#   BASELINES [1]       1: also the base-system and neural-ode baselines (Table 1)
#   JOBS      [nproc]   worker threads
#   REPEAT    [1]       seeds per (shape, method)
#   MAX_TIME  [120]     seconds per fit
#   DATASET   [datasets/silhouettes]
#   CONTACT   [1]       0: skip the rollout (contact H) evaluation (much faster on large runs)
#   MODELS    []        a directory: also keep every fitted model there
# Writes OUT_DIR/results.csv, OUT_DIR/results.md and OUT_DIR/machine.md (OUT_DIR defaults to
# bench/results). For a cluster, run `sddt bench ... --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`
# per array task and `sddt bench-merge` afterwards (see bench/README.md).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
OUT="${2:-$ROOT/bench/results}"
SDDT="$BUILD/sddt"
[[ -x "$SDDT" ]] || { echo "run_benchmarks.sh: no sddt program at $SDDT (build the sddt_cli target)" >&2; exit 1; }
SOLVERS="${SOLVERS:-default,lbfgs-smooth,ipopt,nlopt-mma,adam}"
JOBS="${JOBS:-$(nproc)}"
REPEAT="${REPEAT:-1}"
MAX_TIME="${MAX_TIME:-120}"
DATASET="${DATASET:-$ROOT/datasets/silhouettes}"
mkdir -p "$OUT"

args=("$DATASET" --solvers "$SOLVERS" --jobs "$JOBS" --repeat "$REPEAT" --max-time "$MAX_TIME"
      -o "$OUT/results.csv")
[[ -n "${SHAPES:-}" ]] && args+=(--shapes "$SHAPES")
[[ "${BASELINES:-1}" == 1 ]] && args+=(--baselines)
[[ "${CONTACT:-1}" == 0 ]] && args+=(--no-contact)
[[ -n "${MODELS:-}" ]] && args+=(--models "$MODELS")

machine() { "$ROOT/bench/machine.sh" "$BUILD" "sddt bench ${args[*]}"; }
machine > "$OUT/machine.md.tmp"
start=$(date +%s)
"$SDDT" bench "${args[@]}"
{
  cat "$OUT/machine.md.tmp"
  echo
  echo "- wall time of the run: $(( $(date +%s) - start )) s; load after the run: $(uptime)"
} > "$OUT/machine.md"
rm -f "$OUT/machine.md.tmp"
echo "run_benchmarks.sh: wrote $OUT/results.csv, $OUT/results.md, $OUT/machine.md"
