// Validates glTF/GLB files with the Khronos glTF-Validator; exits 1 on any error or warning.
const validator = require('gltf-validator');
const fs = require('fs');
(async () => {
  let bad = 0;
  for (const file of process.argv.slice(2)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)));
    const i = report.issues;
    console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ` +
                `${report.info ? report.info.animationCount : 0} animations`);
    for (const m of i.messages.filter(m => m.severity <= 1)) console.log(`  ${m.code}: ${m.message} (${m.pointer})`);
    if (i.numErrors > 0 || i.numWarnings > 0) bad = 1;
  }
  process.exit(bad);
})().catch(e => { console.error(e); process.exit(2); });
