#!/usr/bin/env bash
# The paper shapes' whole-process fit times and exact H, this tree's `sddt` (A: the cycle's
# distance queries split over the INN's threads) against the same binary with the libsddt_fit of
# the commit before (B: the queries on the calling thread), pair by pair with
# bench/paper_shapes_pairs.sh (the committed output predates its dual-time column).
#   bench/results/parallel_queries/run.sh OLD_FIT_LIB_DIR THREADS RUNS > out.txt
set -euo pipefail
old_fit="${1:?directory of the old libsddt_fit}"; threads="${2:?threads}"; runs="${3:?runs}"
bench/paper_shapes_pairs.sh "$threads" "$runs" build/sddt "LD_LIBRARY_PATH=$old_fit build/sddt"
