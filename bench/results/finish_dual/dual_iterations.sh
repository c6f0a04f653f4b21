#!/usr/bin/env bash
# Each paper shape's default fit (seed 0, one thread), this tree (A) and the same binary with an
# older libsddt_fit.so (B): the backend's status (the finish's dual, its status and its total
# dual iterations or evaluations) and the finish's own CPU time split, from the model's summary.
#   bench/results/finish_dual/dual_iterations.sh OLD_FIT_LIB_DIR > dual_iterations.txt
set -euo pipefail
old_fit="${1:?directory of the old libsddt_fit}"
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
show() {
  /usr/bin/python3 -c "import json, re, sys; s = json.load(open(sys.argv[1]))['provenance']['summary']
m = re.search(r'minimax finish.*?CPU [0-9.e-]+ s \(.*?duals [0-9.e-]+\)', s['message'])
print('  status:', s['backend_status']); print('  finish:', m.group(0) if m else '(no finish message)')
print('  H/diagonal %.7f, verdict %s, iterations %d' % (s['hausdorff_normalised'], s['verdict'], s['iterations']))" "$1"
}
for s in star pentagon arrow knight flower whale dog eagle; do
  echo "== $s"
  build/sddt fit "datasets/silhouettes/$s.csv" --threads 1 -q -o "$out/a.json"
  echo "A:"; show "$out/a.json"
  LD_LIBRARY_PATH="$old_fit" build/sddt fit "datasets/silhouettes/$s.csv" --threads 1 -q -o "$out/b.json"
  echo "B:"; show "$out/b.json"
done
