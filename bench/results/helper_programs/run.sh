#!/usr/bin/env bash
# Start-up and whole-process fit times of this tree's `sddt` (A: the figure, window and arm
# subcommands in the helper programs sddt-viz and sddt-robot) against an `sddt` built from the
# commit before (B: one program linking every library), pair by pair with bench/whole_process.sh
# and, for the fits, bench/paper_shapes_pairs.sh (the committed output predates its dual-time
# column).
#   bench/results/helper_programs/run.sh OLD_SDDT THREADS RUNS > out.txt
set -euo pipefail
old="${1:?the old sddt program}"; threads="${2:?threads}"; runs="${3:?runs}"
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
echo "== sddt --help"
bench/whole_process.sh "$runs" "build/sddt --help" "$old --help"
echo "== sddt validate datasets/silhouettes/star.csv"
bench/whole_process.sh "$runs" "build/sddt validate datasets/silhouettes/star.csv" \
  "$old validate datasets/silhouettes/star.csv"
echo "== sddt plot of the base system's model (A runs sddt-viz)"
build/sddt init -o "$out/identity.json" >/dev/null
bench/whole_process.sh "$runs" "build/sddt plot $out/identity.json -o $out/a.png" \
  "$old plot $out/identity.json -o $out/b.png"
bench/paper_shapes_pairs.sh "$threads" "$runs" build/sddt "$old"
