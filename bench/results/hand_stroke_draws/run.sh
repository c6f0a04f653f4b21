#!/usr/bin/env bash
# Builds the two study programs here against the release build in build/ and runs them from the
# source root (after scripts/run-main.sh):
#   bench/results/hand_stroke_draws/run.sh [SUFFIX]
# 1. hand_stroke_draws: every dataset shape's hand strokes at three noise draws and three jitter
#    levels, fitted, in two processes (one per core: the manifest's first 36 shapes and its last
#    20) -> raw_outputSUFFIX.txt and raw_outputSUFFIX_2.txt, then summarise.py ->
#    summarySUFFIX.txt. (raw_output*.txt here: e8ac7a6; raw_output_uncrossed*.txt: the tree with
#    the thin loops uncrossed; compare.py compares the two -> comparison.txt.)
# 2. smoother_floor: the jitter smoother alone on jitter-only strokes -> smoother_floorSUFFIX.txt.
set -euo pipefail
here=bench/results/hand_stroke_draws
suffix="${1:-}"
bin="${TMPDIR:-/tmp}"
for program in hand_stroke_draws smoother_floor; do
  g++ -O2 -std=c++17 -Wall -Wextra -Iinclude/core -Iinclude/geometry -Iinclude/fit -Itests \
    -I/usr/include/eigen3 "$here/$program.cpp" tests/testing/shapes.cpp -o "$bin/$program" \
    -Lbuild/solvers -Lbuild/geometry -Lbuild/src/core -lsddt_fit -lsddt_geometry -lsddt_core \
    "-Wl,-rpath,$PWD/build/solvers:$PWD/build/geometry:$PWD/build/src/core"
done
mapfile -t shapes < <(tail -n +2 datasets/silhouettes/manifest.csv | cut -d, -f1)
"$bin/hand_stroke_draws" 3 0.4,0.8,1.0 "${shapes[@]:0:36}" > "$here/raw_output$suffix.txt" &
"$bin/hand_stroke_draws" 3 0.4,0.8,1.0 "${shapes[@]:36}" > "$here/raw_output${suffix}_2.txt" &
wait
/usr/bin/python3 "$here/summarise.py" "$here/raw_output$suffix.txt" "$here/raw_output${suffix}_2.txt" \
  > "$here/summary$suffix.txt"
{
  for jitter in 0.8 1.0; do "$bin/smoother_floor" "$jitter" 2; done
  "$bin/smoother_floor" 0.8 2 --fixed 16 | tail -1
  "$bin/smoother_floor" 0.8 6 circle200 circle100 circle50
} > "$here/smoother_floor$suffix.txt"
/usr/bin/python3 "$here/summarise.py" --floor "$here/smoother_floor$suffix.txt" \
  >> "$here/smoother_floor$suffix.txt"
