#!/usr/bin/env bash
# Whole-process wall time of two commands, run in turn (A B A B ...) so that drift of a shared
# machine hits both alike; prints each run, the medians and the median of the per-pair ratios A/B,
# then the median CPU seconds (user + sys), and exits 1 when any run failed.
#   bench/whole_process.sh RUNS 'COMMAND A' 'COMMAND B'
set -euo pipefail
runs="${1:?runs}"; a="${2:?command A}"; b="${3:?command B}"
log="$(mktemp)"
failed="$log.failed"; trap 'rm -f "$log" "$failed"' EXIT
time_one() {  # "WALL CPU" seconds of one run, its output discarded; a failed run is marked
  /usr/bin/time -f '%e %U %S' -o "$log" bash -c "$1" >/dev/null 2>&1 || echo "$1" >> "$failed"
  tail -1 "$log" | awk '{ printf "%s %.2f\n", $1, $2 + $3 }'
}
time_one "$a" >/dev/null; time_one "$b" >/dev/null  # warm-up
ta=(); tb=(); ca=(); cb=(); ratios=()
for ((k = 0; k < runs; ++k)); do
  read -r x cx <<< "$(time_one "$a")"; read -r y cy <<< "$(time_one "$b")"
  ta+=("$x"); tb+=("$y"); ca+=("$cx"); cb+=("$cy")
  ratios+=("$(awk -v x="$x" -v y="$y" 'BEGIN { printf "%.4f", x / y }')")
  echo "run $((k + 1)): A ${x} s, B ${y} s"
done
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
echo "median wall: A $(median "${ta[@]}") s, B $(median "${tb[@]}") s, A/B $(median "${ratios[@]}")"
echo "median CPU (user + sys): A $(median "${ca[@]}") s, B $(median "${cb[@]}") s"
if [[ -s "$failed" ]]; then  # a failed run's time is not the command's: say so, and fail
  echo "whole_process.sh: these runs failed (exit status not 0):" >&2
  sort "$failed" | uniq -c >&2
  exit 1
fi
