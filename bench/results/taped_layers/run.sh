#!/usr/bin/env bash
# The paper shapes' whole-process fit times and exact H, this tree's `sddt` (A: the reverse pass
# reads the subnets' hidden activations from the tape) against the same binary with the
# libsddt_core of the commit before (B: the reverse pass recomputes every subnet), pair by pair
# with bench/paper_shapes_pairs.sh.
#   bench/results/taped_layers/run.sh OLD_CORE_LIB_DIR THREADS RUNS > out.txt
set -euo pipefail
old_core="${1:?directory of the old libsddt_core}"; threads="${2:?threads}"; runs="${3:?runs}"
bench/paper_shapes_pairs.sh "$threads" "$runs" build/sddt "LD_LIBRARY_PATH=$old_core build/sddt"
