// Runs the Khronos glTF-Validator (npm gltf-validator) on each file given and fails unless
// every one has 0 errors and 0 warnings. Usage: node validate_gltf.js NODE_MODULES FILE...
// Prints one line per file (errors, warnings, infos, triangles, draw calls: one per
// primitive, materials, textures...) and the
// messages of any error or warning.
'use strict';
const fs = require('fs');
const path = require('path');
const [modules, ...files] = process.argv.slice(2);
if (!modules || files.length === 0) {
  console.error('usage: node validate_gltf.js NODE_MODULES FILE...');
  process.exit(2);
}
const validator = require(path.join(modules, 'gltf-validator'));
(async () => {
  let bad = 0;
  for (const file of files) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(bytes, { maxIssues: 0 });
    const i = report.issues;
    const info = report.info || {};
    console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ` +
      `${info.totalTriangleCount} triangles, ${info.totalVertexCount} vertices, ` +
      `${info.animationCount} animations, skins: ${info.hasSkins}, ` +
      `${info.drawCallCount} draw calls, ${info.materialCount} materials, ` +
      `textures: ${info.hasTextures}`);
    for (const m of i.messages) {
      if (m.severity <= 1) {
        console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code}: ${m.message} (${m.pointer || ''})`);
      }
    }
    if (i.numErrors > 0 || i.numWarnings > 0) {
      bad += 1;
    }
  }
  if (bad > 0) {
    console.log(`VALIDATION FAILED: ${bad} of ${files.length} files`);
    process.exit(1);
  }
  console.log(`VALIDATION PASSED: ${files.length} files`);
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
