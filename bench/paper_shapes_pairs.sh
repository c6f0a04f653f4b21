#!/usr/bin/env bash
# The eight paper shapes' whole-process fit times for two ways of running sddt, pair by pair with
# bench/whole_process.sh, then each one's exact H (normalised by the bounding box's diagonal) and
# its minimax finish's dual time. The experiments under bench/results/ call it.
#   bench/paper_shapes_pairs.sh THREADS RUNS 'SDDT A' 'SDDT B'
# e.g. 'build/sddt' against 'LD_LIBRARY_PATH=/old/build/solvers build/sddt' (another library) or
# '/old/build/sddt' (another program).
set -euo pipefail
threads="${1:?threads}"; runs="${2:?runs}"; a="${3:?how to run sddt A}"; b="${4:?how to run sddt B}"
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
h() {
  /usr/bin/python3 -c "import json, re, sys; s = json.load(open(sys.argv[1]))['provenance']['summary']
m = re.search(r'duals ([0-9.e-]+)', s['message'])
print('H/diagonal %.7f, duals %s s' % (s['hausdorff_normalised'], m.group(1) if m else '-'))" "$1"
}
for s in star pentagon arrow knight flower whale dog eagle; do
  echo "== $s, --threads $threads"
  rm -f "$out/a.json" "$out/b.json"  # no earlier shape's H stands in for a fit that failed
  bench/whole_process.sh "$runs" \
    "$a fit datasets/silhouettes/$s.csv --threads $threads -q -o $out/a.json" \
    "$b fit datasets/silhouettes/$s.csv --threads $threads -q -o $out/b.json"
  ha=$(h "$out/a.json"); hb=$(h "$out/b.json")
  echo "A: $ha"
  echo "B: $hb"
done
