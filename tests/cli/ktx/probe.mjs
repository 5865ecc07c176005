// probe.mjs — three.js reads a LightProbe JSON (ObjectLoader, as a scene
// file is loaded) and prints, for each direction given as x,y,z, the
// diffuse value it lights a white Lambertian surface with: the probe's
// getIrradianceAt(n) / π, the red, green and blue on one line.
//   node probe.mjs PROBE.json x,y,z ...
import { ObjectLoader, Vector3 } from 'three';
import { readFileSync } from 'node:fs';

const [file, ...dirs] = process.argv.slice(2);
const probe = new ObjectLoader().parse(JSON.parse(readFileSync(file, 'utf8')));
if (!probe.isLightProbe) throw new Error(`${file}: not a LightProbe`);
for (const d of dirs) {
  const n = new Vector3(...d.split(',').map(Number)).normalize();
  const e = probe.sh.getIrradianceAt(n, new Vector3()).multiplyScalar(probe.intensity / Math.PI);
  console.log(e.x, e.y, e.z);
}
