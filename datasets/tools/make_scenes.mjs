#!/usr/bin/env node
// Scenes for `sddt project`: silhouette outlines scaled to a physical size, placed on a plane in
// the world and projected through known cameras into pixels (pinhole + OpenCV's distortion
// model, forward formula), with the z-depth and range of every pixel.
//
// Conventions (as in include/sddt/camera.hpp): OpenCV camera axes (x right, y down, z forward);
// T_world_camera maps camera coordinates to world coordinates; pixel (0, 0) is the centre of the
// top-left pixel. The plane frame P has the surface as its x,z-plane: an outline point (a, b)
// (metres, b up in the picture) sits at p_W = X_WP * (a, 0, b), and y_P is the plane normal
// pointing away from the camera.
//
// usage: node make_scenes.mjs SILHOUETTE_DIR OUT_DIR
// Writes OUT_DIR/<scene>.json (the scene), OUT_DIR/<scene>.truth.json (the ground truth) and
// OUT_DIR/manifest.csv.
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { bbox, fail, fmt, readOutline, writeAtomic } from './common.mjs';

const tool = 'make_scenes.mjs';
const [silDir, outDir] = process.argv.slice(2);
if (!silDir || !outDir) fail(tool, 'usage: make_scenes.mjs SILHOUETTE_DIR OUT_DIR');

// --- small 3-vector / 3x3 helpers (row-major arrays) ---
const sub = (a, b) => a.map((v, i) => v - b[i]);
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, s) => a.map((v) => v * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.hypot(a[0], a[1], a[2]);
const unit = (a) => scale(a, 1 / norm(a));
const deg = (d) => (d * Math.PI) / 180;
// Rotation about a unit axis (Rodrigues), applied to a vector.
function rotate(v, axis, angle) {
  const k = unit(axis);
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  return add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1 - c)));
}

// OpenCV's projection of a camera-frame point: pinhole, then radial k1 k2 k3 and tangential
// p1 p2 distortion on the normalised coordinates.
function projectCamera(pC, K, dist) {
  const [k1, k2, p1, p2, k3] = dist;
  const x = pC[0] / pC[2];
  const y = pC[1] / pC[2];
  const r2 = x * x + y * y;
  const radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return { uv: [K[0][0] * xd + K[0][2], K[1][1] * yd + K[1][2]], r2 };
}

// The radial distortion must stay monotonic over the image, or the undistortion is ambiguous:
// d/dr [r (1 + k1 r^2 + k2 r^4 + k3 r^6)] > 0 for r up to r_max.
function radialMonotonic(dist, r2max) {
  const [k1, k2, , , k3] = dist;
  for (let i = 1; i <= 200; ++i) {
    const r2 = (r2max * i) / 200;
    if (1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2 <= 0.05) return false;
  }
  return true;
}

const scenes = [
  {
    name: 'star-wall-oblique', source: 'star', size: 0.4, width: 1280, height: 720,
    K: [[900, 0, 640], [0, 900, 360], [0, 0, 1]], dist: [0, 0, 0, 0, 0],
    // A vertical wall 2 m ahead; the camera 35 degrees to the left of the normal, 10 above.
    plane: { origin: [0.3, 2.0, 1.2], xAxis: [1, 0, 0], normal: [0, 1, 0] },
    camera: { distance: 0.85, yaw: 35, pitch: 10, roll: 0, aim: [0.04, -0.02] },
    description: 'vertical wall; camera yawed 35 deg and pitched 10 deg; no distortion',
  },
  {
    name: 'knight-wall-distorted', source: 'knight', size: 0.4, width: 1920, height: 1080,
    K: [[1150, 0, 955.5], [0, 1152, 541.25], [0, 0, 1]],
    dist: [-0.28, 0.09, 0.0008, -0.0006, -0.012],
    plane: { origin: [-0.5, 1.5, 1.0], xAxis: [Math.cos(deg(20)), Math.sin(deg(20)), 0], normal: null },
    camera: { distance: 0.6, yaw: -30, pitch: -15, roll: 6, aim: [0.09, 0.02] },
    description: 'wall turned 20 deg; camera yawed -30 deg; pitched -15 deg; rolled 6 deg; strong barrel distortion',
  },
  {
    name: 'whale-table-steep', source: 'whale', size: 0.4, width: 640, height: 480,
    K: [[520, 0, 319.5], [0, 525, 239.5], [0, 0, 1]], dist: [0, 0, 0, 0, 0],
    // A table top (horizontal plane, normal down, away from a camera above it).
    plane: { origin: [1.0, -0.5, 0.75], xAxis: [Math.cos(deg(-10)), Math.sin(deg(-10)), 0], normal: [0, 0, -1] },
    camera: { distance: 0.6, yaw: 15, pitch: 55, roll: -4, aim: [-0.03, 0.05] },
    description: 'horizontal table top seen steeply (55 deg from its normal); no distortion',
  },
];

try {
  mkdirSync(outDir, { recursive: true });
  let manifest = 'scene,source,points,size_m,width,height,distortion,truth,description\n';
  for (const sc of scenes) {
    // Plane frame P: x_P in-plane, y_P the normal (away from the camera), z_P = x_P x y_P.
    const xP = unit(sc.plane.xAxis);
    const yP = sc.plane.normal ? unit(sc.plane.normal) : unit(cross([0, 0, 1], xP));
    const zP = cross(xP, yP);
    if (Math.abs(dot(xP, yP)) > 1e-12) throw new Error(`${sc.name}: plane axes not orthogonal`);
    const toWorld = ([a, y, b]) => add(sc.plane.origin, add(add(scale(xP, a), scale(yP, y)), scale(zP, b)));

    // Outline in metres, centred on its bounding box, at most ~400 points.
    const px = readOutline(join(silDir, `${sc.source}.csv`));
    const step = Math.ceil(px.length / 400);
    const sub_ = px.filter((_, i) => i % step === 0);
    const b = bbox(px);
    const s = sc.size / Math.max(b.w, b.h);
    const ab = sub_.map(([x, y]) => [(x - (b.x0 + b.x1) / 2) * s, (y - (b.y0 + b.y1) / 2) * s]);
    const world = ab.map(([a, bb]) => toWorld([a, 0, bb]));

    // Camera: on the -y_P side, looking at the aim point; up hint z_P; then rolled.
    const { distance, yaw, pitch, roll, aim } = sc.camera;
    const target = toWorld([aim[0], 0, aim[1]]);
    const offsetP = [Math.sin(deg(yaw)) * Math.cos(deg(pitch)), -Math.cos(deg(yaw)) * Math.cos(deg(pitch)),
      Math.sin(deg(pitch))];
    const centre = add(target, scale(add(add(scale(xP, offsetP[0]), scale(yP, offsetP[1])), scale(zP, offsetP[2])), distance));
    const zC = unit(sub(target, centre));
    let xC = unit(cross(zC, zP));
    xC = rotate(xC, zC, deg(roll));
    const yC = cross(zC, xC);
    const T = [
      [xC[0], yC[0], zC[0], centre[0]],
      [xC[1], yC[1], zC[1], centre[1]],
      [xC[2], yC[2], zC[2], centre[2]],
      [0, 0, 0, 1],
    ];
    if (dot(yP, zC) <= 0) throw new Error(`${sc.name}: the camera does not face the plane's front`);

    const pixels = [];
    const depthZ = [];
    const range = [];
    let r2max = 0;
    for (const p of world) {
      const d = sub(p, centre);
      const pC = [dot(xC, d), dot(yC, d), dot(zC, d)];
      if (!(pC[2] > 0)) throw new Error(`${sc.name}: a point is behind the camera`);
      const { uv, r2 } = projectCamera(pC, sc.K, sc.dist);
      r2max = Math.max(r2max, r2);
      if (uv[0] < 0 || uv[1] < 0 || uv[0] > sc.width - 1 || uv[1] > sc.height - 1) {
        throw new Error(`${sc.name}: pixel (${uv}) outside the ${sc.width}x${sc.height} image`);
      }
      pixels.push(uv);
      depthZ.push(pC[2]);
      range.push(norm(pC));
    }
    // Monotonic over the whole image (its corners), not just over the outline.
    const corner = Math.max(...[[0, 0], [sc.width, sc.height], [0, sc.height], [sc.width, 0]].map(
      ([u, v]) => ((u - sc.K[0][2]) / sc.K[0][0]) ** 2 + ((v - sc.K[1][2]) / sc.K[1][1]) ** 2));
    if (!radialMonotonic(sc.dist, Math.max(r2max, corner))) {
      throw new Error(`${sc.name}: distortion not monotonic over the image`);
    }

    const scene = {
      camera: { width: sc.width, height: sc.height, K: sc.K, dist: sc.dist, T_world_camera: T },
      plane: { point: sc.plane.origin, normal: yP },
      pixels,
      depth_z: depthZ,
      range,
    };
    const X_WP = [
      [xP[0], yP[0], zP[0], sc.plane.origin[0]],
      [xP[1], yP[1], zP[1], sc.plane.origin[1]],
      [xP[2], yP[2], zP[2], sc.plane.origin[2]],
      [0, 0, 0, 1],
    ];
    const truth = {
      description: 'Ground truth of the scene of the same name. surface_points (a, b) in metres in the ' +
        'plane frame P (p_W = T_world_plane * (a, 0, b)); world_points the same points in the world; ' +
        'pixels[i] is the projection of world_points[i].',
      source: `silhouettes/${sc.source}.csv`,
      source_every_nth_point: step,
      metres_per_pixel: s,
      T_world_plane: X_WP,
      surface_points: ab,
      world_points: world,
    };
    writeAtomic(join(outDir, `${sc.name}.json`), JSON.stringify(scene) + '\n');
    writeAtomic(join(outDir, `${sc.name}.truth.json`), JSON.stringify(truth) + '\n');
    const distorted = sc.dist.some((v) => v !== 0) ? 'yes' : 'no';
    manifest += [sc.name, sc.source, pixels.length, fmt(sc.size, 3), sc.width, sc.height, distorted,
      `${sc.name}.truth.json`, sc.description].join(',') + '\n';
    if (sc.description.includes(',')) throw new Error(`${sc.name}: comma in description`);
  }
  writeAtomic(join(outDir, 'manifest.csv'), manifest);
} catch (e) {
  fail(tool, e.message);
}
