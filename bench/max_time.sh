#!/usr/bin/env bash
# Is `sddt fit --max-time` a bound a user can trust? Whole-process wall time (as /usr/bin/time
# reports it) of fits whose budget is far too small for their size:
#   a 2 000 000-point sketch (42 MB of CSV), with the default sizes and with --samples 100000,
#   a 100 000-point sketch with --samples 100000 (one evaluation takes about a second).
#
#   bench/max_time.sh [BUILD_DIR] [OUT_DIR]      RUNS [5] runs per case, MAX_TIME [5] seconds
#
# Writes OUT_DIR/results.md (medians and ranges of wall, user and system time per case) and
# OUT_DIR/machine.md. OUT_DIR defaults to bench/results/max_time.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
OUT="${2:-$ROOT/bench/results/max_time}"
SDDT="$BUILD/sddt"
RUNS="${RUNS:-5}"
MAX_TIME="${MAX_TIME:-5}"
[[ -x "$SDDT" ]] || { echo "max_time.sh: no sddt program at $SDDT (build the sddt_cli target)" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "max_time.sh: needs /usr/bin/time (Debian package 'time')" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# A five-lobed curve, n points, scaled by s.
lobes() {
  awk -v n="$1" -v s="$2" 'BEGIN { pi = atan2(0, -1);
    for (i = 0; i < n; i++) { t = 2 * pi * i / n; r = 1 + 0.3 * cos(5 * t);
      printf "%.6f,%.6f\n", s * r * cos(t), s * r * sin(t) } }'
}
echo "max_time.sh: writing the sketches" >&2
lobes 2000000 100 >"$work/2M.csv"
lobes 100000 1 >"$work/100k.csv"

cases=("2M.csv" "2M.csv --samples 100000" "100k.csv --samples 100000")
median() { sort -g | awk '{ v[NR] = $1 } END { printf "%.2f", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
range() { sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { printf "%.2f-%.2f", lo, hi }'; }

mkdir -p "$OUT"
table="$work/results.md"
{
  echo "# \`sddt fit --max-time $MAX_TIME\` as a whole process"
  echo
  echo "\`bench/max_time.sh\`: $RUNS runs per case, the cases interleaved; wall, user and system"
  echo "seconds from \`/usr/bin/time\` (median, and range). The budget counts from the command's"
  echo "start; reading and validating are not interrupted."
  echo
  echo "| case | wall s | user s | sys s | peak RSS MB | termination |"
  echo "|---|---|---|---|---|---|"
} >"$table"
for c in "${cases[@]}"; do : >"$work/$(echo "$c" | tr ' ' '_').times"; done
for run in $(seq 1 "$RUNS"); do
  for c in "${cases[@]}"; do
    key="$(echo "$c" | tr ' ' '_')"
    echo "max_time.sh: run $run/$RUNS: sddt fit $c --max-time $MAX_TIME" >&2
    rm -f "$work/summary.json"
    # shellcheck disable=SC2086
    (cd "$work" && /usr/bin/time -f "%e %U %S %M" -o "$work/one.time" \
       "$SDDT" fit $c --max-time "$MAX_TIME" --quiet -o "$work/model.json" \
       --summary "$work/summary.json" >/dev/null 2>"$work/stderr") || true
    cat "$work/one.time" >>"$work/$key.times"
    sed -n 's/.*"termination": *"\([A-Z_]*\)".*/\1/p' "$work/summary.json" 2>/dev/null | head -1 >"$work/$key.termination" || true
  done
done
for c in "${cases[@]}"; do
  key="$(echo "$c" | tr ' ' '_')"
  t="$work/$key.times"
  printf '| `%s` | %s (%s) | %s | %s | %.0f | %s |\n' "$c" \
    "$(cut -d' ' -f1 "$t" | median)" "$(cut -d' ' -f1 "$t" | range)" \
    "$(cut -d' ' -f2 "$t" | median)" "$(cut -d' ' -f3 "$t" | median)" \
    "$(cut -d' ' -f4 "$t" | median | awk '{ print $1 / 1024 }')" \
    "$(cat "$work/$key.termination")" >>"$table"
done
cp "$table" "$OUT/results.md"
"$ROOT/bench/machine.sh" "$BUILD" "bench/max_time.sh (RUNS=$RUNS MAX_TIME=$MAX_TIME)" >"$OUT/machine.md"
cat "$OUT/results.md"
