#!/usr/bin/env node
// Sketch-like variants of a few silhouette outlines, deterministic for their seeds:
// hand-like noise, an unclosed end, uneven spacing, clockwise drawing, and inadmissible negative
// examples (a self-crossing twist, a figure eight, a gap too large to close).
//
// usage: node make_variants.mjs SILHOUETTE_DIR OUT_DIR
// Writes OUT_DIR/<name>.csv and OUT_DIR/manifest.csv
//   (name,source,kind,seed,points,orientation,expected,expected_exit,description).
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import {
  arcLengths, bbox, fail, outlineCsv, readOutline, resampleUniform, rng, sampleAt, signedArea,
  writeAtomic,
} from './common.mjs';

const tool = 'make_variants.mjs';
const [silDir, outDir] = process.argv.slice(2);
if (!silDir || !outDir) fail(tool, 'usage: make_variants.mjs SILHOUETTE_DIR OUT_DIR');

// Unit outward-ish normals of a closed polyline from central differences (the sign does not
// matter for symmetric noise).
function normals(points) {
  const n = points.length;
  return points.map((_, i) => {
    const [xa, ya] = points[(i - 1 + n) % n];
    const [xb, yb] = points[(i + 1) % n];
    const len = Math.hypot(xb - xa, yb - ya) || 1;
    return [(yb - ya) / len, -(xb - xa) / len];
  });
}

// A hand's drawing: low-frequency wobble (a few sinusoids in arc length) plus small jitter,
// both relative to the bounding-box diagonal, on a uniform resampling.
function handNoise(points, seed, { count = 400, wobble = 0.008, jitter = 0.0015 } = {}) {
  const r = rng(seed);
  const pts = resampleUniform(points, count);
  const diag = bbox(pts).diagonal;
  const waves = [2, 3, 5].map((f) => ({ f, phase: 2 * Math.PI * r.next(), amp: 0.5 + r.next() }));
  const total = waves.reduce((a, w) => a + w.amp, 0);
  const nrm = normals(pts);
  return pts.map(([x, y], i) => {
    const t = i / count;
    let d = 0;
    for (const w of waves) d += (w.amp / total) * Math.sin(2 * Math.PI * w.f * t + w.phase);
    d = d * wobble * diag + r.gauss() * jitter * diag;
    const tangential = r.gauss() * jitter * diag * 0.5;
    const [nx, ny] = nrm[i];
    return [x + d * nx - tangential * ny, y + d * ny + tangential * nx];
  });
}

// Drop the last `fraction` of the perimeter (the pen lifted early).
function unclosed(points, fraction) {
  const s = arcLengths(points);
  const keep = s[points.length] * (1 - fraction);
  return points.filter((_, i) => s[i] <= keep);
}

// Resample at random arc-length positions: spacing varies by about a factor of ten.
function unevenSpacing(points, seed, count = 300) {
  const r = rng(seed);
  const gaps = Array.from({ length: count }, () => Math.exp(1.2 * r.gauss()));
  const total = gaps.reduce((a, g) => a + g, 0);
  const perimeter = arcLengths(points)[points.length];
  const targets = [];
  let acc = 0;
  for (const g of gaps) {
    targets.push((acc / total) * perimeter);
    acc += g;
  }
  return sampleAt(points, targets);
}

// Reverse a stretch of the point order (a 2-opt move): the curve then crosses itself.
function twisted(points, count = 300) {
  const pts = resampleUniform(points, count);
  const i = Math.round(count * 0.2);
  const j = Math.round(count * 0.55);
  return [...pts.slice(0, i), ...pts.slice(i, j).reverse(), ...pts.slice(j)];
}

// A figure eight (lemniscate of Gerono) at the scale and place of the source outline; an odd
// count keeps the crossing off the vertices.
function figureEight(points, count = 301) {
  const b = bbox(points);
  const cx = (b.x0 + b.x1) / 2;
  const cy = (b.y0 + b.y1) / 2;
  const half = Math.max(b.w, b.h) / 2;
  return Array.from({ length: count }, (_, k) => {
    const t = (2 * Math.PI * k) / count;
    return [cx + half * Math.sin(2 * t) / 2, cy + half * Math.cos(t)];
  });
}

const reversed = (p) => [...p].reverse();
const orientation = (p) => (signedArea(p) > 0 ? 'ccw' : 'cw');

const specs = [
  { name: 'star-hand', source: 'star', kind: 'hand_noise', seed: 101,
    make: (p) => handNoise(p, 101),
    description: 'uniform 400 points; wobble 0.8% and jitter 0.15% of the bbox diagonal' },
  { name: 'egg-hand', source: 'big-egg', kind: 'hand_noise', seed: 102,
    make: (p) => handNoise(p, 102),
    description: 'uniform 400 points; wobble 0.8% and jitter 0.15% of the bbox diagonal' },
  { name: 'knight-hand', source: 'knight', kind: 'hand_noise', seed: 103,
    make: (p) => handNoise(p, 103, { wobble: 0.004, jitter: 0.001 }),
    description: 'uniform 400 points; wobble 0.4% and jitter 0.1% of the bbox diagonal' },
  { name: 'whale-unclosed', source: 'whale', kind: 'unclosed', seed: 0,
    make: (p) => unclosed(p, 0.02),
    description: 'last 2% of the perimeter dropped: validate closes the gap' },
  { name: 'arrow-unclosed', source: 'arrow', kind: 'unclosed', seed: 0,
    make: (p) => unclosed(p, 0.03),
    description: 'last 3% of the perimeter dropped: validate closes the gap' },
  { name: 'knight-uneven', source: 'knight', kind: 'uneven_spacing', seed: 201,
    make: (p) => unevenSpacing(p, 201),
    description: '300 points at random arc lengths (log-normal gaps; sigma 1.2)' },
  { name: 'flower-uneven', source: 'flower', kind: 'uneven_spacing', seed: 202,
    make: (p) => unevenSpacing(p, 202, 400),
    description: '400 points at random arc lengths (log-normal gaps; sigma 1.2)' },
  { name: 'dog-reversed', source: 'dog', kind: 'clockwise', seed: 0, make: reversed,
    description: 'point order reversed (drawn the other way round)' },
  { name: 'star-reversed', source: 'star', kind: 'clockwise', seed: 0, make: reversed,
    description: 'point order reversed (drawn the other way round)' },
  { name: 'pentagon-sketch', source: 'pentagon', kind: 'hand_noise+unclosed+clockwise', seed: 301,
    make: (p) => reversed(unclosed(handNoise(p, 301), 0.015)),
    description: 'hand noise; last 1.5% dropped; reversed: all sketch effects at once' },
  { name: 'star-twisted', source: 'star', kind: 'self_crossing', seed: 0, make: (p) => twisted(p),
    expected: 'inadmissible',
    description: 'a stretch of the order reversed (2-opt move): the curve crosses itself' },
  { name: 'figure-eight', source: 'star', kind: 'figure_eight', seed: 0, make: (p) => figureEight(p),
    expected: 'inadmissible', description: 'lemniscate of Gerono at the size of the star: one crossing' },
  { name: 'whale-open', source: 'whale', kind: 'large_gap', seed: 0, make: (p) => unclosed(p, 0.2),
    expected: 'inadmissible', description: 'last 20% of the perimeter dropped: too open to close' },
];

try {
  mkdirSync(outDir, { recursive: true });
  // Descriptions never contain commas, so the manifest is plain CSV.
  let manifest = 'name,source,kind,seed,points,orientation,expected,expected_exit,description\n';
  for (const spec of specs) {
    const src = readOutline(join(silDir, `${spec.source}.csv`));
    const pts = spec.make(src);
    if (spec.description.includes(',')) throw new Error(`${spec.name}: comma in description`);
    const expected = spec.expected ?? 'admissible';
    writeAtomic(join(outDir, `${spec.name}.csv`), outlineCsv(pts));
    manifest += [spec.name, spec.source, spec.kind, spec.seed, pts.length, orientation(pts), expected,
      expected === 'admissible' ? 0 : 3, spec.description].join(',') + '\n';
  }
  writeAtomic(join(outDir, 'manifest.csv'), manifest);
} catch (e) {
  fail(tool, e.message);
}
