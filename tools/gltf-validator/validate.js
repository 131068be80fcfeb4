// Validate one .glb/.gltf file with the Khronos glTF validator; print its report as JSON.
//   node tools/gltf-validator/validate.js FILE
// Exit status: 0 when the report has no errors, 1 when it has, 2 when the file cannot be read.
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

const file = process.argv[2];
let data;
try {
  data = fs.readFileSync(file);
} catch (err) {
  console.error(`${file}: ${err.message}`);
  process.exit(2);
}
validator
  .validateBytes(new Uint8Array(data), { uri: path.basename(file), maxIssues: 100 })
  .then((report) => {
    console.log(JSON.stringify(report, null, 2));
    process.exit(report.issues.numErrors === 0 ? 0 : 1);
  })
  .catch((err) => {
    console.error(`${file}: ${err}`);
    process.exit(2);
  });
