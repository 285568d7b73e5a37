// Writes the npm `bunny` mesh (Stanford bunny, {positions, cells}) as a Wavefront OBJ.
// Usage: node tests/js/bunny_to_obj.js OUT.obj
'use strict';
const fs = require('fs');

let bunny;
try {
  bunny = require('bunny');
} catch (e) {
  console.error('the npm package `bunny` is not installed: run `bash tests/run.sh`');
  process.exit(2);
}
const out = process.argv[2];
if (!out) {
  console.error('usage: node bunny_to_obj.js OUT.obj');
  process.exit(2);
}
const lines = ['# Stanford bunny from the npm package `bunny`'];
for (const p of bunny.positions) lines.push(`v ${p[0]} ${p[1]} ${p[2]}`);
// OBJ indices are 1-based; the package's cells are 0-based.
for (const c of bunny.cells) lines.push(`f ${c[0] + 1} ${c[1] + 1} ${c[2] + 1}`);
fs.writeFileSync(out, lines.join('\n') + '\n');
