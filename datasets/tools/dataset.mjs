#!/usr/bin/env node
// Table and report helpers for build.sh:
//   selection SHAPES_CSV                  -> "name set icon role close open" per line
//   reason VALIDATE_JSON                  -> one line: why validate rejected a sketch
//   manifest SHAPES_CSV ACCEPTED SIL_DIR LICENCES_JSON OUT
//   attribution MANIFEST AUTHORS_CSV INFO_GAME_ICONS INFO_MDI OUT
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { bbox, fail, fmt, readOutline, readTable, writeAtomic } from './common.mjs';

const tool = 'dataset.mjs';
const [command, ...args] = process.argv.slice(2);

function morphology(row) {
  const parts = [];
  if (Number(row.close) > 0) parts.push(`close=${row.close}`);
  if (Number(row.open) > 0) parts.push(`open=${row.open}`);
  return parts.length ? parts.join(';') : 'none';
}

try {
  if (command === 'selection') {
    const rows = readTable(args[0]);
    const seen = new Set();
    for (const r of rows) {
      if (!/^[a-z0-9-]+$/.test(r.name)) throw new Error(`${args[0]}: bad name '${r.name}'`);
      if (seen.has(r.name)) throw new Error(`${args[0]}: duplicate name '${r.name}'`);
      seen.add(r.name);
      if (!['paper', 'extra'].includes(r.role)) throw new Error(`${r.name}: bad role '${r.role}'`);
      for (const k of ['close', 'open']) {
        if (!/^\d+$/.test(r[k])) throw new Error(`${r.name}: ${k} must be a whole number of pixels`);
      }
      process.stdout.write(`${r.name} ${r.set} ${r.icon} ${r.role} ${r.close} ${r.open}\n`);
    }
  } else if (command === 'reason') {
    let j;
    try {
      j = JSON.parse(readFileSync(args[0], 'utf8'));
    } catch (e) {
      process.stdout.write(`validate wrote no JSON (${e.message.split('\n')[0]})\n`);
      process.exit(0);
    }
    const bits = [];
    if (j.closed === false) bits.push(`not closed (gap ${j.gap})`);
    if (j.simple === false) bits.push(`self-intersecting (${(j.crossings || []).length} crossings)`);
    for (const e of j.errors || []) bits.push(typeof e === 'string' ? e : JSON.stringify(e));
    process.stdout.write((bits.length ? bits.join('; ') : 'inadmissible') + '\n');
  } else if (command === 'manifest') {
    const [shapesCsv, acceptedPath, silDir, licencesJson, out] = args;
    const rows = readTable(shapesCsv);
    const accepted = new Set(readFileSync(acceptedPath, 'utf8').split('\n').filter(Boolean));
    const licences = JSON.parse(readFileSync(licencesJson, 'utf8'));
    let text = 'name,set,icon,licence,role,points,bbox_diagonal,morphology\n';
    for (const r of rows) {
      if (!accepted.has(r.name)) continue;
      const pts = readOutline(join(silDir, `${r.name}.csv`));
      const licence = licences[r.set];
      if (!licence) throw new Error(`no licence recorded for set '${r.set}'`);
      text += [r.name, r.set, r.icon, licence, r.role, pts.length, fmt(bbox(pts).diagonal),
        morphology(r)].join(',') + '\n';
    }
    writeAtomic(out, text);
  } else if (command === 'attribution') {
    const [manifestCsv, authorsCsv, infoGame, infoMdi, out] = args;
    const manifest = readTable(manifestCsv);
    const authors = Object.fromEntries(readTable(authorsCsv).map((r) => [r.icon, r]));
    const game = JSON.parse(readFileSync(infoGame, 'utf8'));
    const mdi = JSON.parse(readFileSync(infoMdi, 'utf8'));
    let md = '# Attribution\n\n';
    md += 'The outlines in `silhouettes/` (and the variants and scenes made from them) are traced ' +
      'from icons of two collections. They are derivative works: each icon was rasterised and its ' +
      'outer boundary extracted (with the morphology listed in `silhouettes/manifest.csv`).\n\n';
    md += `## ${game.name} (game-icons.net), ${game.license.title}\n\n`;
    md += `Licence: [${game.license.title}](https://creativecommons.org/licenses/by/3.0/) ` +
      `(upstream licence file: ${game.license.url}). Source: ${game.author.url}, via the npm ` +
      'package `@iconify-json/game-icons`. Per-icon authors as listed on game-icons.net.\n\n';
    md += '| outline | icon | author | link |\n|---|---|---|---|\n';
    for (const r of manifest.filter((m) => m.set === 'game-icons')) {
      const a = authors[r.icon];
      if (!a) throw new Error(`${authorsCsv}: no author for game-icons '${r.icon}'`);
      md += `| ${r.name} | ${r.icon} | ${a.author} | ` +
        `https://game-icons.net/1x1/${a.author_id}/${r.icon}.html |\n`;
    }
    md += `\n## ${mdi.name}, ${mdi.license.title}\n\n`;
    md += `Licence: [${mdi.license.title}](https://www.apache.org/licenses/LICENSE-2.0) ` +
      `(upstream licence file: ${mdi.license.url}). Author: ${mdi.author.name} ` +
      `(${mdi.author.url}), via the npm package \`@iconify-json/mdi\` (package.json licence field: ` +
      '`Apache-2.0`).\n\n';
    md += '| outline | icon |\n|---|---|\n';
    for (const r of manifest.filter((m) => m.set === 'mdi')) md += `| ${r.name} | mdi:${r.icon} |\n`;
    writeAtomic(out, md);
  } else {
    fail(tool, `unknown command '${command}' (selection|reason|manifest|attribution)`);
  }
} catch (e) {
  fail(tool, e.message);
}
