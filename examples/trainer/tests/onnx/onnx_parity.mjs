// onnx_parity.mjs — runs an exported policy.onnx in ONNX Runtime (onnxruntime-node, CPU) on the
// observations of a JSON case file and compares with the actions the TorchScript policy gave.
//   node onnx_parity.mjs MODEL.onnx CASE.json
// CASE.json: {"obs_dim": O, "action_dim": A, "batch": N, "obs": [N*O], "expected": [N*A], "tolerance": t}
// Exit 0 and one summary line when every |onnx - expected| <= tolerance; exit 1 otherwise; 2 on bad input.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const [model, casePath] = process.argv.slice(2);
if (!model || !casePath) {
  console.error('usage: node onnx_parity.mjs MODEL.onnx CASE.json');
  process.exit(2);
}
let ort, c;
try {
  ort = require('onnxruntime-node');
  c = JSON.parse(readFileSync(casePath, 'utf8'));
} catch (e) {
  console.error(`onnx_parity: ${e.message}`);
  process.exit(2);
}
for (const k of ['obs_dim', 'action_dim', 'batch', 'obs', 'expected', 'tolerance'])
  if (!(k in c)) { console.error(`onnx_parity: ${casePath}: missing key '${k}'`); process.exit(2); }
if (c.obs.length !== c.batch * c.obs_dim || c.expected.length !== c.batch * c.action_dim) {
  console.error(`onnx_parity: ${casePath}: sizes do not match obs_dim/action_dim/batch`);
  process.exit(2);
}
const session = await ort.InferenceSession.create(model, { executionProviders: ['cpu'] });
const names = `${session.inputNames.join(',')} -> ${session.outputNames.join(',')}`;
if (names !== 'obs -> actions') { console.error(`onnx_parity: unexpected tensor names ${names}`); process.exit(1); }
const feeds = { obs: new ort.Tensor('float32', Float32Array.from(c.obs), [c.batch, c.obs_dim]) };
const out = (await session.run(feeds)).actions;
if (out.dims.join('x') !== `${c.batch}x${c.action_dim}`) {
  console.error(`onnx_parity: output shape ${out.dims.join('x')}, expected ${c.batch}x${c.action_dim}`);
  process.exit(1);
}
let worst = 0;
for (let i = 0; i < out.data.length; ++i) worst = Math.max(worst, Math.abs(out.data[i] - c.expected[i]));
console.log(`onnx_parity: ${c.batch} observations x ${c.action_dim} actions, max |onnx - expected| = ${worst.toExponential(3)} (tolerance ${c.tolerance})`);
process.exit(worst <= c.tolerance ? 0 : 1);
