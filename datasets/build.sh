#!/usr/bin/env bash
# Builds the silhouette dataset end to end; re-runnable, idempotent and deterministic.
#
#   1. installs the pinned icon packages (package-lock.json) into datasets/.cache with `npm ci`;
#   2. writes each selected icon (shapes.csv) as an SVG and rasterises it with rsvg-convert;
#   3. outlines each raster with `sddt extract` and keeps it when `sddt validate` admits it;
#   4. writes silhouettes/manifest.csv and ATTRIBUTION.md;
#   5. makes the sketch-like variants (variants/) and checks their expected verdicts;
#   6. makes the projected scenes (scenes/).
#
# usage: datasets/build.sh [--sddt PATH] [--rasters-only]
#   --sddt PATH      the sddt program (default: $SDDT, else the newest <repo>/build*/sddt)
#   --rasters-only   stop after step 2 (needs no sddt)
# Network: only step 1, and only when .cache does not already hold the locked packages.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$HERE")"
CACHE="$HERE/.cache"
RASTER_PX=512  # raster size; the extract morphology in shapes.csv is in pixels of this size

die() { echo "build.sh: error: $*" >&2; exit 1; }
log() { echo "build.sh: $*" >&2; }

SDDT="${SDDT:-}"
RASTERS_ONLY=0
while [ $# -gt 0 ]; do
  case "$1" in
    --sddt) [ $# -ge 2 ] || die "--sddt needs a path"; SDDT="$2"; shift 2 ;;
    --rasters-only) RASTERS_ONLY=1; shift ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done

for tool in node npm rsvg-convert; do
  command -v "$tool" >/dev/null 2>&1 || die "'$tool' not found (rsvg-convert: apt-get install librsvg2-bin)"
done

# ---------------------------------------------------------------------------------------------
# 1. Icon packages, exactly as locked.
mkdir -p "$CACHE"
MODULES="$CACHE/node_modules/@iconify-json"
if ! cmp -s "$HERE/package-lock.json" "$CACHE/package-lock.json" ||
   [ ! -f "$MODULES/game-icons/icons.json" ] || [ ! -f "$MODULES/mdi/icons.json" ]; then
  log "installing the icon packages into $CACHE (npm ci)"
  cp "$HERE/package.json" "$HERE/package-lock.json" "$CACHE/"
  (cd "$CACHE" && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error) ||
    die "npm ci failed (needs the npm registry once; afterwards .cache is enough)"
fi
# The licence each package declares, checked against what ATTRIBUTION.md says.
node -e '
  const [dir, out] = process.argv.slice(1);
  const fs = require("fs");
  const expected = { "game-icons": "CC-BY-3.0", mdi: "Apache-2.0" };
  const got = {};
  for (const set of Object.keys(expected)) {
    const pkg = JSON.parse(fs.readFileSync(`${dir}/${set}/package.json`, "utf8"));
    const info = JSON.parse(fs.readFileSync(`${dir}/${set}/info.json`, "utf8"));
    if (pkg.license !== expected[set] || info.license.spdx !== expected[set]) {
      console.error(`${set}: licence is ${pkg.license} / ${info.license.spdx}, expected ${expected[set]}`);
      process.exit(1);
    }
    got[set] = pkg.license;
  }
  fs.writeFileSync(out, JSON.stringify(got) + "\n");
' "$MODULES" "$CACHE/licences.json" || die "unexpected licence in the icon packages"

# ---------------------------------------------------------------------------------------------
# 2. SVG and raster of each selected icon.
SELECTION="$CACHE/selection.txt"
node "$HERE/tools/dataset.mjs" selection "$HERE/shapes.csv" > "$SELECTION"
mkdir -p "$CACHE/svg" "$CACHE/png"
while read -r name set icon _role _close _open; do
  node "$HERE/tools/icon_to_svg.mjs" "$MODULES/$set/icons.json" "$icon" "$CACHE/svg/$name.svg" < /dev/null ||
    die "$name: cannot write the SVG of $set:$icon"
  # Black shape on white, with the margin icon_to_svg adds so nothing touches the border.
  rsvg-convert -w "$RASTER_PX" -h "$RASTER_PX" -b white "$CACHE/svg/$name.svg" \
    -o "$CACHE/png/$name.png.tmp" < /dev/null || die "$name: rsvg-convert failed"
  mv "$CACHE/png/$name.png.tmp" "$CACHE/png/$name.png"
done < "$SELECTION"
log "rasterised $(wc -l < "$SELECTION") icons into $CACHE/png (${RASTER_PX} px)"
[ "$RASTERS_ONLY" = 1 ] && exit 0

# ---------------------------------------------------------------------------------------------
# 3. Outlines: extract, then validate; only admissible outlines are kept.
if [ -z "$SDDT" ]; then
  SDDT="$(ls -t "$ROOT"/build*/sddt 2>/dev/null | head -n 1 || true)"
fi
[ -n "$SDDT" ] && [ -x "$SDDT" ] || die "no sddt program (build target sddt_cli, or pass --sddt PATH)"
"$SDDT" extract --help >/dev/null 2>&1 || die "$SDDT has no 'extract' subcommand"
"$SDDT" validate --help >/dev/null 2>&1 || die "$SDDT has no 'validate' subcommand"
log "using $SDDT"

STAGE="$CACHE/stage"
rm -rf "$STAGE"
mkdir -p "$STAGE/silhouettes" "$STAGE/log"
ACCEPTED="$STAGE/accepted.txt"
REJECTS="$STAGE/rejects.txt"
: > "$ACCEPTED"
: > "$REJECTS"
while read -r name set icon role close open; do
  args=(--largest)
  [ "$close" -gt 0 ] && args+=(--close "$close")
  [ "$open" -gt 0 ] && args+=(--open "$open")
  out="$STAGE/silhouettes/$name.csv"
  if ! "$SDDT" extract "$CACHE/png/$name.png" -o "$out" "${args[@]}" \
       < /dev/null > "$STAGE/log/$name.extract.txt" 2>&1; then
    echo "$name ($set:$icon): extract failed: $(tail -n 1 "$STAGE/log/$name.extract.txt")" >> "$REJECTS"
    rm -f "$out"
    continue
  fi
  rc=0
  "$SDDT" validate "$out" --json < /dev/null > "$STAGE/log/$name.validate.json" \
    2> "$STAGE/log/$name.validate.err" || rc=$?
  if [ "$rc" = 0 ]; then
    echo "$name" >> "$ACCEPTED"
  else
    if [ "$rc" = 3 ]; then
      why="inadmissible: $(node "$HERE/tools/dataset.mjs" reason "$STAGE/log/$name.validate.json" < /dev/null)"
    else
      why="validate exited $rc: $(tail -n 1 "$STAGE/log/$name.validate.err")"
    fi
    echo "$name ($set:$icon): $why" >> "$REJECTS"
    rm -f "$out"
  fi
done < "$SELECTION"

node "$HERE/tools/dataset.mjs" manifest "$HERE/shapes.csv" "$ACCEPTED" "$STAGE/silhouettes" \
  "$CACHE/licences.json" "$STAGE/silhouettes/manifest.csv"

# ---------------------------------------------------------------------------------------------
# 5. Variants, each checked against its expected verdict.
node "$HERE/tools/make_variants.mjs" "$STAGE/silhouettes" "$STAGE/variants"
MISMATCH=0
tail -n +2 "$STAGE/variants/manifest.csv" | while IFS=, read -r vname _src _kind _seed _pts _ori expected expected_exit _desc; do
  rc=0
  "$SDDT" validate "$STAGE/variants/$vname.csv" --json < /dev/null \
    > "$STAGE/log/variant-$vname.json" 2>&1 || rc=$?
  if [ "$rc" != "$expected_exit" ]; then
    echo "build.sh: error: variant $vname: validate exited $rc, expected $expected_exit ($expected)" >&2
    exit 1
  fi
done || MISMATCH=1
[ "$MISMATCH" = 0 ] || die "a variant's verdict differs from its manifest"

# ---------------------------------------------------------------------------------------------
# 6. Scenes.
node "$HERE/tools/make_scenes.mjs" "$STAGE/silhouettes" "$STAGE/scenes"
# End to end: every scene projects back (each depth mode) onto an admissible sketch.
if "$SDDT" project --help >/dev/null 2>&1; then
  for scene in "$STAGE"/scenes/*.truth.json; do
    scene="${scene%.truth.json}"
    for depth in plane z range; do
      sketch="$STAGE/log/$(basename "$scene")-$depth.csv"
      "$SDDT" project --scene "$scene.json" --depth "$depth" -o "$sketch" < /dev/null \
        > "$STAGE/log/$(basename "$scene")-$depth.txt" 2>&1 ||
        die "$(basename "$scene"): sddt project --depth $depth failed (see $STAGE/log)"
      "$SDDT" validate "$sketch" < /dev/null > /dev/null 2>&1 ||
        die "$(basename "$scene"): the sketch projected with --depth $depth is not admissible"
    done
  done
else
  log "no 'project' subcommand: scenes not checked end to end"
fi

# ---------------------------------------------------------------------------------------------
# 4. Publish: replace the committed outputs only now that everything was made.
node "$HERE/tools/dataset.mjs" attribution "$STAGE/silhouettes/manifest.csv" "$HERE/authors.csv" \
  "$MODULES/game-icons/info.json" "$MODULES/mdi/info.json" "$STAGE/ATTRIBUTION.md"
for dir in silhouettes variants scenes; do
  rm -rf "$HERE/$dir"
  mv "$STAGE/$dir" "$HERE/$dir"
done
mv "$STAGE/ATTRIBUTION.md" "$HERE/ATTRIBUTION.md"

kept=$(wc -l < "$ACCEPTED")
total=$(wc -l < "$SELECTION")
log "kept $kept of $total outlines in $HERE/silhouettes"
if [ -s "$REJECTS" ]; then
  log "rejected:"
  sed 's/^/  /' "$REJECTS" >&2
fi
cp "$REJECTS" "$CACHE/rejects.txt"
missing=""
while read -r name _set _icon role _rest; do
  [ "$role" = paper ] && ! grep -qx "$name" "$ACCEPTED" && missing="$missing $name"
done < "$SELECTION"
[ -z "$missing" ] || die "paper shapes rejected:$missing"
log "done"
