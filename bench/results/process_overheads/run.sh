#!/usr/bin/env bash
# The paper shapes' whole-process fit times, this tree's `sddt` (A) against a build of the commit
# before the two changes (B: e04f7c7, its binary and libsddt_core), pair by pair with
# bench/paper_shapes_pairs.sh (the committed output predates its H lines).
#   bench/results/process_overheads/run.sh OLD_SDDT OLD_CORE_DIR THREADS RUNS > out.txt
set -euo pipefail
old="${1:?old sddt}"; old_core="${2:?directory of the old libsddt_core}"
threads="${3:?threads}"; runs="${4:?runs}"
bench/paper_shapes_pairs.sh "$threads" "$runs" build/sddt "LD_LIBRARY_PATH=$old_core $old"
