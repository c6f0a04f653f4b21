// Shared helpers of the dataset scripts: CSV I/O, atomic writes, a seeded PRNG and the few
// polyline operations the variants and scenes need. No dependencies beyond node itself.
import { readFileSync, writeFileSync, renameSync } from 'node:fs';

export function fail(tool, message) {
  process.stderr.write(`${tool}: ${message}\n`);
  process.exit(1);
}

// Write to a temporary file next to `path`, then rename, so a reader never sees half a file.
export function writeAtomic(path, text) {
  const tmp = `${path}.tmp${process.pid}`;
  writeFileSync(tmp, text);
  renameSync(tmp, path);
}

// Rows of a table with a header line; '#' lines and blank lines are comments.
export function readTable(path) {
  const lines = readFileSync(path, 'utf8')
    .split('\n')
    .map((l) => l.trim())
    .filter((l) => l !== '' && !l.startsWith('#'));
  if (lines.length === 0) throw new Error(`${path}: empty table`);
  const header = lines[0].split(',');
  return lines.slice(1).map((line, i) => {
    const cells = line.split(',');
    // The last column may hold commas (free text).
    if (cells.length < header.length) throw new Error(`${path}: row ${i + 2}: too few columns`);
    const row = {};
    header.forEach((h, k) => {
      row[h] = k === header.length - 1 ? cells.slice(k).join(',') : cells[k];
    });
    return row;
  });
}

// An outline CSV ("x,y" header then one point per line) as [[x, y], ...].
export function readOutline(path) {
  const lines = readFileSync(path, 'utf8').split('\n');
  const points = [];
  lines.forEach((raw, i) => {
    const line = raw.trim();
    if (line === '' || line.startsWith('#')) return;
    const cells = line.split(',');
    const x = Number(cells[0]);
    const y = Number(cells[1]);
    if (cells.length < 2 || !Number.isFinite(x) || !Number.isFinite(y)) {
      if (points.length === 0 && i === lines.findIndex((l) => l.trim() !== '')) return;  // header
      throw new Error(`${path}:${i + 1}: expected two numbers, got '${line}'`);
    }
    points.push([x, y]);
  });
  return points;
}

// Fixed formatting so reruns produce byte-identical files.
export function fmt(v, digits = 6) {
  const s = v.toFixed(digits);
  return s === `-${(0).toFixed(digits)}` ? (0).toFixed(digits) : s;
}

export function outlineCsv(points, digits = 6) {
  return 'x,y\n' + points.map(([x, y]) => `${fmt(x, digits)},${fmt(y, digits)}`).join('\n') + '\n';
}

export function bbox(points) {
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (const [x, y] of points) {
    x0 = Math.min(x0, x); y0 = Math.min(y0, y);
    x1 = Math.max(x1, x); y1 = Math.max(y1, y);
  }
  return { x0, y0, x1, y1, w: x1 - x0, h: y1 - y0, diagonal: Math.hypot(x1 - x0, y1 - y0) };
}

// Shoelace signed area: > 0 for counter-clockwise in a y-up frame.
export function signedArea(points) {
  let a = 0;
  for (let i = 0; i < points.length; ++i) {
    const [x0, y0] = points[i];
    const [x1, y1] = points[(i + 1) % points.length];
    a += x0 * y1 - x1 * y0;
  }
  return a / 2;
}

// Cumulative arc length of the closed polyline: s[i] at vertex i, s[n] = perimeter.
export function arcLengths(points) {
  const s = [0];
  for (let i = 0; i < points.length; ++i) {
    const [x0, y0] = points[i];
    const [x1, y1] = points[(i + 1) % points.length];
    s.push(s[i] + Math.hypot(x1 - x0, y1 - y0));
  }
  return s;
}

// Points of the closed polyline at the given arc lengths (each in [0, perimeter)).
export function sampleAt(points, targets) {
  const s = arcLengths(points);
  const n = points.length;
  const out = [];
  let k = 0;
  for (const t of targets) {
    while (k < n - 1 && s[k + 1] <= t) ++k;
    const seg = s[k + 1] - s[k];
    const u = seg > 0 ? (t - s[k]) / seg : 0;
    const [x0, y0] = points[k];
    const [x1, y1] = points[(k + 1) % n];
    out.push([x0 + u * (x1 - x0), y0 + u * (y1 - y0)]);
  }
  return out;
}

export function resampleUniform(points, count) {
  const perimeter = arcLengths(points)[points.length];
  return sampleAt(points, Array.from({ length: count }, (_, i) => (perimeter * i) / count));
}

// mulberry32: a tiny, well-known 32-bit PRNG; deterministic for a seed on every platform.
export function rng(seed) {
  let a = seed >>> 0;
  const next = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const gauss = () => {
    const u = Math.max(next(), 1e-300);
    return Math.sqrt(-2 * Math.log(u)) * Math.cos(2 * Math.PI * next());
  };
  return { next, gauss };
}
