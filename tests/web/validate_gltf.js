// Usage: node tests/web/validate_gltf.js FILE.glb...
// Runs the Khronos glTF validator (npm gltf-validator) on each file; prints one JSON line per file
// with its issue counts and the first messages; exits 1 if any file has an error.
const fs = require("fs");
const validator = require("gltf-validator");

(async () => {
  let failed = false;
  for (const file of process.argv.slice(2)) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(bytes, { maxIssues: 50 });
    const issues = report.issues;
    console.log(JSON.stringify({
      file, errors: issues.numErrors, warnings: issues.numWarnings, infos: issues.numInfos,
      messages: issues.messages.slice(0, 10).map((m) => `${m.severity} ${m.code} ${m.pointer || ""}: ${m.message}`),
    }));
    if (issues.numErrors > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => { console.error(String(e)); process.exit(2); });
