// Validates one .gltf or .glb with the Khronos glTF-Validator; prints the report as JSON.
// Usage: node tests/js/validate_gltf.js FILE
// Exit code: 0 when the report has no errors, 1 when it has errors, 2 when the validator cannot run.
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed: run `bash tests/run.sh` (it installs tests/node_modules)');
  process.exit(2);
}

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate_gltf.js FILE');
  process.exit(2);
}

const dir = path.dirname(file);
validator
  .validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 100,
    // External buffers (.bin) are resolved next to the file, as a viewer would.
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
      }),
  })
  .then((report) => {
    console.log(JSON.stringify(report, null, 2));
    process.exit(report.issues.numErrors > 0 ? 1 : 0);
  })
  .catch((err) => {
    console.error('validator failed: ' + err);
    process.exit(2);
  });
