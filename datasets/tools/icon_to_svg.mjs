#!/usr/bin/env node
// Writes one Iconify icon as a standalone SVG, black shape, with a transparent margin so the
// shape never touches the raster border (a contour along the border would not be the object's).
//
// usage: node icon_to_svg.mjs ICONS_JSON ICON_NAME OUT.svg [--margin FRACTION]
import { readFileSync, writeFileSync, renameSync } from 'node:fs';

function fail(msg) {
  process.stderr.write(`icon_to_svg: ${msg}\n`);
  process.exit(1);
}

const args = process.argv.slice(2);
if (args.length < 3) fail('usage: icon_to_svg.mjs ICONS_JSON ICON_NAME OUT.svg [--margin FRACTION]');
const [iconsPath, name, outPath] = args;
let margin = 0.06;
const m = args.indexOf('--margin');
if (m >= 0) margin = Number(args[m + 1]);
if (!Number.isFinite(margin) || margin < 0 || margin > 1) fail(`bad --margin '${args[m + 1]}'`);

const set = JSON.parse(readFileSync(iconsPath, 'utf8'));

// Resolve aliases (an alias may carry its own transformations; we only accept plain ones).
let icon = set.icons[name];
let resolved = name;
for (let depth = 0; !icon && set.aliases && set.aliases[resolved] && depth < 8; ++depth) {
  const alias = set.aliases[resolved];
  if (alias.rotate || alias.hFlip || alias.vFlip) fail(`${name}: transformed alias not supported`);
  resolved = alias.parent;
  icon = set.icons[resolved];
}
if (!icon) fail(`${iconsPath}: no icon named '${name}'`);
if (icon.rotate || icon.hFlip || icon.vFlip) fail(`${name}: transformed icon not supported`);

// Iconify defaults: left/top 0, width/height from the set, else 16.
const left = icon.left ?? set.left ?? 0;
const top = icon.top ?? set.top ?? 0;
const width = icon.width ?? set.width ?? 16;
const height = icon.height ?? set.height ?? 16;
const pad = margin * Math.max(width, height);
const vb = [left - pad, top - pad, width + 2 * pad, height + 2 * pad];
const body = icon.body.replaceAll('currentColor', '#000000');
const svg =
  `<svg xmlns="http://www.w3.org/2000/svg" viewBox="${vb.join(' ')}" ` +
  `width="${vb[2]}" height="${vb[3]}">` +
  `<!-- ${set.prefix}:${name} -->${body}</svg>\n`;
const tmp = `${outPath}.tmp`;
writeFileSync(tmp, svg);
renameSync(tmp, outPath);
