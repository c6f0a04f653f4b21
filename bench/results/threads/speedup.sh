#!/usr/bin/env bash
# The eight paper shapes' whole-process fit time with --threads 2 (A) against --threads 1 (B), the
# same sddt, pair by pair with bench/whole_process.sh: A/B is the inverse of the speed-up.
#   bench/results/threads/speedup.sh RUNS [SDDT] > speedup.txt
set -euo pipefail
runs="${1:?runs}"; sddt="${2:-build/sddt}"
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
for s in star pentagon arrow knight flower whale dog eagle; do
  echo "== $s"
  bench/whole_process.sh "$runs" \
    "$sddt fit datasets/silhouettes/$s.csv --threads 2 -q -o $out/a.json" \
    "$sddt fit datasets/silhouettes/$s.csv --threads 1 -q -o $out/b.json"
  echo "same model for both thread counts: $(bench/same_model.py "$out/a.json" "$out/b.json")"
done
