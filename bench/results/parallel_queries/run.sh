#!/usr/bin/env bash
# The paper shapes' whole-process fit times and exact H, this tree's `sddt` (A: the cycle's
# distance queries split over the INN's threads) against the same binary with the libsddt_fit of
# the commit before (B: the queries on the calling thread), pair by pair with
# bench/whole_process.sh.
#   bench/results/parallel_queries/run.sh OLD_FIT_LIB_DIR THREADS RUNS > out.txt
set -euo pipefail
old_fit="${1:?directory of the old libsddt_fit}"; threads="${2:?threads}"; runs="${3:?runs}"
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
h() {  # the fit's exact H, normalised by the bounding box's diagonal
  /usr/bin/python3 -c "import json, sys
print('H/diagonal %.7f' % json.load(open(sys.argv[1]))['provenance']['summary']['hausdorff_normalised'])" "$1"
}
for s in star pentagon arrow knight flower whale dog eagle; do
  echo "== $s, --threads $threads"
  bench/whole_process.sh "$runs" \
    "build/sddt fit datasets/silhouettes/$s.csv --threads $threads -q -o $out/a.json" \
    "LD_LIBRARY_PATH=$old_fit build/sddt fit datasets/silhouettes/$s.csv --threads $threads -q -o $out/b.json"
  echo "A: $(h "$out/a.json")"
  echo "B: $(h "$out/b.json")"
done
