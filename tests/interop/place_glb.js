// Gives the first node of a GLB a transform, as a scene from another tool
// would have it: node place_glb.js IN.glb OUT.glb '{"translation": [...]}'.
// The validator test uses it to make targets whose mesh sits under a node
// transform, so that what FaceTransfer writes back for them gets validated.
const fs = require('fs');

const [input, output, transform] = process.argv.slice(2);
const glb = fs.readFileSync(input);
if (glb.toString('latin1', 0, 4) !== 'glTF') throw new Error(`${input}: not a GLB`);
const jsonLength = glb.readUInt32LE(12);
const doc = JSON.parse(glb.toString('utf8', 20, 20 + jsonLength));
const rest = glb.subarray(20 + jsonLength);  // the BIN chunk, header and all
Object.assign(doc.nodes[0], JSON.parse(transform));
let text = JSON.stringify(doc);
while (Buffer.byteLength(text) % 4) text += ' ';  // chunks stay 4-byte aligned
const json = Buffer.from(text);
const header = Buffer.alloc(20);
header.write('glTF', 0, 'latin1');
header.writeUInt32LE(2, 4);
header.writeUInt32LE(20 + json.length + rest.length, 8);
header.writeUInt32LE(json.length, 12);
header.write('JSON', 16, 'latin1');
fs.writeFileSync(output, Buffer.concat([header, json, rest]));
