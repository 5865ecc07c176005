// check.mjs — reads a KTX 2.0 file with ktx-parse (the parser three.js's
// KTX2Loader uses) and checks it as an engine would load it:
//   node check.mjs FILE FORMAT FACE LEVELS [DIRECTIONS] [DUMP]
// FORMAT is rgba16f, rgba32f or rgb9e5; FACE level 0's edge; LEVELS the
// level count. With DIRECTIONS = 1 the texels must hold their own
// direction (envgen directions) in the KTX/Vulkan cube convention: face
// +X −X +Y −Y +Z −Z, first row at t = 0, sc/tc as the Vulkan spec's face
// selection table gives them, in the left-handed world whose +X is
// worldproj's −X. With DUMP every level is written as DUMP_L.pfm (the six
// faces stacked, 1x6) for a comparison by value outside.
import { read, write } from 'ktx-parse';
import { readFileSync, writeFileSync } from 'node:fs';

const [file, format, faceArg, levelsArg, directions, dump] = process.argv.slice(2);
const N = Number(faceArg), L = Number(levelsArg);
const bytes = new Uint8Array(readFileSync(file));
const k = read(bytes);
const fail = (m) => { console.error(`FAIL ${file}: ${m}`); process.exitCode = 1; };
const eq = (what, got, want) => { if (got !== want) fail(`${what} = ${got}, expected ${want}`); };

const vk = { rgba16f: 97, rgba32f: 109, rgb9e5: 123 }[format];
const texel = { rgba16f: 8, rgba32f: 16, rgb9e5: 4 }[format];
eq('vkFormat', k.vkFormat, vk);
eq('typeSize', k.typeSize, format === 'rgba16f' ? 2 : 4);
eq('pixelWidth', k.pixelWidth, N);
eq('pixelHeight', k.pixelHeight, N);
eq('pixelDepth', k.pixelDepth, 0);
eq('layerCount', k.layerCount, 0);
eq('faceCount', k.faceCount, 6);
eq('levelCount', k.levelCount, L);
eq('supercompressionScheme', k.supercompressionScheme, 0);

// The data format descriptor, field by field (KDFS 1.3).
const d = k.dataFormatDescriptor[0];
eq('DFD vendorId', d.vendorId, 0);
eq('DFD descriptorType', d.descriptorType, 0);
eq('DFD versionNumber', d.versionNumber, 2);
eq('DFD colorModel (RGBSDA)', d.colorModel, 1);
eq('DFD colorPrimaries (BT709)', d.colorPrimaries, 1);
eq('DFD transferFunction (linear)', d.transferFunction, 1);
eq('DFD flags (straight alpha)', d.flags, 0);
eq('DFD texelBlockDimension', d.texelBlockDimension.join(','), '0,0,0,0');
eq('DFD bytesPlane0', d.bytesPlane[0], texel);
const f32 = (u) => new Float32Array(new Uint32Array([u]).buffer)[0];
if (format === 'rgb9e5') {
  eq('DFD samples', d.samples.length, 6);
  d.samples.forEach((s, i) => {
    const ch = i >> 1, e = i & 1;
    eq(`sample ${i} bitOffset`, s.bitOffset, e ? 27 : 9 * ch);
    eq(`sample ${i} bitLength`, s.bitLength, e ? 4 : 8);
    eq(`sample ${i} channelType`, s.channelType, ch | (e ? 0x20 : 0));
    eq(`sample ${i} lower`, s.sampleLower, e ? 15 : 0);
    eq(`sample ${i} upper`, s.sampleUpper, e ? 31 : 8448);
  });
} else {
  const bits = format === 'rgba16f' ? 16 : 32;
  eq('DFD samples', d.samples.length, 4);
  d.samples.forEach((s, i) => {
    eq(`sample ${i} bitOffset`, s.bitOffset, bits * i);
    eq(`sample ${i} bitLength`, s.bitLength, bits - 1);
    eq(`sample ${i} channelType`, s.channelType, (i === 3 ? 15 : i) | 0xc0);
    eq(`sample ${i} lower`, f32(s.sampleLower), -1);
    eq(`sample ${i} upper`, f32(s.sampleUpper), 1);
  });
}

const text = (v) => (typeof v === 'string' ? v : new TextDecoder().decode(v)).replace(/\0$/, '');
eq('KTXorientation', text(k.keyValue.KTXorientation ?? ''), 'rd');
if (!text(k.keyValue.KTXwriter ?? '').startsWith('worldproj')) fail('KTXwriter missing');

// What ktx-parse writes back from what it read is the file, byte for
// byte: our offsets, alignment and padding are the ones it computes.
const again = write(k, { keepWriter: true });
if (again.length !== bytes.length || again.some((b, i) => b !== bytes[i]))
  fail(`ktx-parse writes the container back differently (${again.length} bytes, ours ${bytes.length})`);

function half(h) {
  const e = (h >> 10) & 31, m = h & 1023, s = h & 0x8000 ? -1 : 1;
  return s * (e === 0 ? m * 2 ** -24 : e === 31 ? (m ? NaN : Infinity) : (m + 1024) * 2 ** (e - 25));
}
function texels(level) { // Float32Array of RGBA (RGB for rgb9e5) per texel
  const b = k.levels[level].levelData, dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const n = b.byteLength / texel, C = format === 'rgb9e5' ? 3 : 4, out = new Float32Array(n * C);
  for (let i = 0; i < n; i++)
    for (let c = 0; c < C; c++) {
      if (format === 'rgba16f') out[i * C + c] = half(dv.getUint16(i * 8 + 2 * c, true));
      else if (format === 'rgba32f') out[i * C + c] = dv.getFloat32(i * 16 + 4 * c, true);
      else {
        const v = dv.getUint32(i * 4, true);
        out[i * C + c] = ((v >>> (9 * c)) & 511) * 2 ** ((v >>> 27) - 24);
      }
    }
  return out;
}
for (let l = 0; l < k.levels.length; l++) {
  const w = Math.max(1, N >> l);
  eq(`level ${l} bytes`, k.levels[l].levelData.byteLength, 6 * w * w * texel);
  eq(`level ${l} uncompressedByteLength`, k.levels[l].uncompressedByteLength, 6 * w * w * texel);
}

// Vulkan's face selection, inverted: texel centre (u, v) in [-1, 1] of
// face f to the KTX direction, then to worldproj's (x negated).
const ktxDir = [
  (u, v) => [1, -v, -u], (u, v) => [-1, -v, u], (u, v) => [u, 1, v],
  (u, v) => [u, -1, -v], (u, v) => [u, -v, 1], (u, v) => [-u, -v, -1],
];
if (directions === '1') {
  const t = texels(0), C = format === 'rgb9e5' ? 3 : 4;
  let worst = 1;
  for (let f = 0; f < 6; f++)
    for (let y = 0; y < N; y++)
      for (let x = 0; x < N; x++) {
        const [a, b, c] = ktxDir[f]((2 * x + 1) / N - 1, (2 * y + 1) / N - 1);
        const want = [-a, b, c], len = Math.hypot(...want);
        const i = ((f * N + y) * N + x) * C, got = [t[i], t[i + 1], t[i + 2]];
        const glen = Math.hypot(...got);
        const dot = (got[0] * want[0] + got[1] * want[1] + got[2] * want[2]) / (len * glen);
        worst = Math.min(worst, dot);
      }
  if (!(worst > 0.995)) fail(`texels do not hold their KTX cube direction (worst cosine ${worst})`);
  else console.log(`directions: worst cosine ${worst.toFixed(6)} over ${6 * N * N} texels`);
}
if (dump) {
  for (let l = 0; l < k.levels.length; l++) {
    const w = Math.max(1, N >> l), h = 6 * w, C = format === 'rgb9e5' ? 3 : 4, t = texels(l);
    const px = new Float32Array(w * h * 3);
    for (let y = 0; y < h; y++) // PFM rows run bottom to top
      for (let x = 0; x < w; x++)
        for (let c = 0; c < 3; c++) px[((h - 1 - y) * w + x) * 3 + c] = t[(y * w + x) * C + c];
    const head = Buffer.from(`PF\n${w} ${h}\n-1.0\n`);
    writeFileSync(`${dump}_${l}.pfm`, Buffer.concat([head, Buffer.from(px.buffer)]));
  }
}
if (!process.exitCode) console.log(`${file}: ktx-parse reads ${k.levelCount} levels of 6 faces, ${format}`);
