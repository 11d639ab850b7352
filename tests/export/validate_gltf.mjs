// Validate glTF / GLB files with the Khronos glTF-Validator; print one JSON report per file, as an array.
// Usage: node tests/export/validate_gltf.mjs FILE [FILE ...]   (exit 1 if a file cannot be read or parsed)
import { readFile } from "node:fs/promises";
import { basename } from "node:path";
import validator from "gltf-validator";

const reports = [];
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(file));
  reports.push(await validator.validateBytes(bytes, { uri: basename(file), maxIssues: 0 }));
}
console.log(JSON.stringify(reports));
