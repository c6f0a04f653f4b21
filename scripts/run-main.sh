#!/usr/bin/env bash
# The main job on the bundled data: installs the dependencies, builds sddt (Release), fits the
# bundled star silhouette with the default pipeline and writes the model, its summary, the
# learned cycle and the contact sheet of figures to out/ (or to the directory given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out}
shape=${SDDT_SHAPE:-datasets/silhouettes/star.csv}
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target sddt_cli
mkdir -p "$out"
sddt=build/sddt
name=$(basename "${shape%.*}")
"$sddt" validate "$shape"
"$sddt" fit "$shape" -o "$out/$name.model.json" --summary "$out/$name.summary.json"
"$sddt" eval "$out/$name.model.json" "$shape"
"$sddt" info "$out/$name.model.json"
"$sddt" cycle "$out/$name.model.json" --samples 1000 -o "$out/$name.cycle.csv"
"$sddt" plot "$out/$name.model.json" --sketch "$shape" --kind all -o "$out/${name}_all.png"
echo "wrote $out/$name.model.json, $out/$name.summary.json, $out/$name.cycle.csv, $out/${name}_all.png"
