// loader.mjs — three.js's KTX2Loader (the engine path of three.js) parses
// a KTX 2.0 file as it would for a scene and prints what it made:
//   node loader.mjs FILE  ->  class format type colorSpace levels w,h,n ...
// (n: the level's sample count, all six faces for a cube). parse() wants
// a renderer first (detectSupport, for the Basis transcoder's targets);
// with no GPU here the script calls _createTexture, the step parse()
// hands every file to, which builds uncompressed textures itself.
import { KTX2Loader } from 'three/examples/jsm/loaders/KTX2Loader.js';
import { readFileSync } from 'node:fs';

const b = readFileSync(process.argv[2]);
const loader = new KTX2Loader();
loader._createTexture(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength)).then((t) => {
  const levels = t.mipmaps.map((m) => `${m.width},${m.height},${m.data.length}`);
  console.log(t.constructor.name, t.format, t.type, t.colorSpace, t.mipmaps.length, ...levels);
}, (e) => { console.error(`${process.argv[2]}: ${e.message ?? e}`); process.exit(1); });
