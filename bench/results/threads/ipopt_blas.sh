#!/usr/bin/env bash
# `--solver ipopt` (MUMPS inside calls BLAS) on the star with --threads 2: each sddt's whole-process
# wall and CPU seconds (/usr/bin/time), with OpenBLAS left at its default thread count and with
# OPENBLAS_NUM_THREADS=1 set before the start, and whether the two give the same model.
#   bench/results/threads/ipopt_blas.sh 'SDDT A' 'SDDT B' > ipopt_blas.txt
set -euo pipefail
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
for side in A B; do
  sddt="$1"; [[ $side == B ]] && sddt="$2"
  for blas in default 1; do
    env_blas=(); [[ $blas == 1 ]] && env_blas=(OPENBLAS_NUM_THREADS=1)
    # shellcheck disable=SC2086  # the command is a word list, as in bench/whole_process.sh
    /usr/bin/time -f '%e %U %S' -o "$out/time" env "${env_blas[@]}" $sddt fit \
      datasets/silhouettes/star.csv --solver ipopt --threads 2 -q -o "$out/$side$blas.json" \
      >/dev/null 2>&1
    read -r wall user sys < "$out/time"
    echo "$side, OpenBLAS threads $blas: wall $wall s, CPU $(echo "$user + $sys" | bc) s"
  done
  echo "$side: the same model for both OpenBLAS thread counts:" \
    "$(bench/same_model.py "$out/${side}default.json" "$out/${side}1.json")"
done
