#!/usr/bin/env bash
# User + system CPU seconds of two ways of running sddt on some paper shapes, in turn (A B A B
# ...) after one warm-up pair, as /usr/bin/time reports them; prints every run and the medians.
#   bench/results/threads/cpu_pairs.sh THREADS RUNS 'SDDT A' 'SDDT B' SHAPE...
set -euo pipefail
threads="${1:?threads}"; runs="${2:?runs}"; a="${3:?how to run sddt A}"; b="${4:?how to run sddt B}"
shift 4
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
for s in "$@"; do
  : > "$out/a"; : > "$out/b"
  for ((r = -1; r < runs; ++r)); do  # r = -1: the warm-up pair, not counted
    for side in a b; do
      sddt="$a"; [[ $side == b ]] && sddt="$b"
      # shellcheck disable=SC2086  # the commands are word lists, as in bench/whole_process.sh
      /usr/bin/time -f '%U %S' -o "$out/time" env $sddt fit "datasets/silhouettes/$s.csv" \
        --threads "$threads" -q -o "$out/$side.json" >/dev/null 2>&1
      if ((r >= 0)); then awk '{printf "%.2f\n", $1 + $2}' "$out/time" >> "$out/$side"; fi
    done
  done
  echo "== $s, --threads $threads: CPU s (user + sys) A: $(tr '\n' ' ' < "$out/a")B: $(tr '\n' ' ' < "$out/b")"
  echo "median CPU: A $(median < "$out/a") s, B $(median < "$out/b") s"
done
