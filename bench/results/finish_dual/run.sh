#!/usr/bin/env bash
# The paper shapes' whole-process fit times and exact H, this tree's `sddt` (A: the finish's dual
# solved by the active-set method) against the same binary with the libsddt_fit of the commit
# before (B: NLopt's MMA on the dual), pair by pair with bench/paper_shapes_pairs.sh.
#   bench/results/finish_dual/run.sh OLD_FIT_LIB_DIR THREADS RUNS > out.txt
set -euo pipefail
old_fit="${1:?directory of the old libsddt_fit}"; threads="${2:?threads}"; runs="${3:?runs}"
bench/paper_shapes_pairs.sh "$threads" "$runs" build/sddt "LD_LIBRARY_PATH=$old_fit build/sddt"
