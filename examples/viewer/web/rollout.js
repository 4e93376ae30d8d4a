// rollout.js — reads a rollout file (format: docs/viewer.md, writer: examples/eval/src/rollout.cpp).
// parseRollout(buffer, name) returns {header, frames, channels, data: {name: Float32Array},
// contacts: Uint32Array, heightfield: Float32Array|null} or throws an Error whose message says
// what is wrong with the file (foreign, truncated, other version, bad header).

const MAGIC = 'unirelo-rollout\n';
export const ROLLOUT_VERSION = 1;
const PREFIX = MAGIC.length + 8;

export function parseRollout(buffer, name) {
  const bytes = new Uint8Array(buffer);
  const fail = (why) => { throw new Error(`${name}: ${why}`); };
  const magic = new TextDecoder().decode(bytes.subarray(0, MAGIC.length));
  if (bytes.length < PREFIX || magic !== MAGIC) {
    fail('not a unirelo rollout file (it does not start with "unirelo-rollout")');
  }
  const view = new DataView(buffer);
  const version = view.getUint32(MAGIC.length, true);
  if (version !== ROLLOUT_VERSION) {
    fail(`rollout format version ${version}, this viewer reads version ${ROLLOUT_VERSION}`);
  }
  const headerBytes = view.getUint32(MAGIC.length + 4, true);
  if (headerBytes % 4 !== 0 || PREFIX + headerBytes > bytes.length) {
    fail(`truncated or corrupt header (header length ${headerBytes}, file ${bytes.length} bytes)`);
  }
  let header;
  try {
    header = JSON.parse(new TextDecoder().decode(bytes.subarray(PREFIX, PREFIX + headerBytes)));
  } catch (e) {
    fail(`bad JSON header: ${e.message}`);
  }
  const body = header && header.body;
  if (!body || !Array.isArray(body.channels) || !Number.isInteger(body.frames) || !body.heightfield) {
    fail('bad JSON header: no "body" description (frames, channels, heightfield)');
  }
  const frames = body.frames;
  const nch = body.channels.length;
  const hf = body.heightfield.nx * body.heightfield.ny;
  const expected = 4 * (nch * frames + frames + hf);
  const have = bytes.length - PREFIX - headerBytes;
  if (have < expected) {
    fail(`truncated: the header announces ${frames} frames × ${nch} channels (${expected} body bytes), ` +
         `the file holds ${have}`);
  }
  if (have > expected) fail(`${have - expected} unexpected bytes after the body (${expected} expected)`);
  const start = PREFIX + headerBytes;
  const all = new Float32Array(buffer, start, nch * frames);
  const data = {};
  body.channels.forEach((c, i) => { data[c] = all.subarray(i * frames, (i + 1) * frames); });
  const contacts = new Uint32Array(buffer, start + 4 * nch * frames, frames);
  const heightfield = hf > 0 ? new Float32Array(buffer, start + 4 * (nch * frames + frames), hf) : null;
  for (const need of ['t', 'base.px', 'base.qw', 'alpha', 'gate.frame', 'margin', 'energy']) {
    if (!data[need]) fail(`no channel "${need}" (written by another program?)`);
  }
  if (!header.model || !Array.isArray(header.model.joint_names) || !Array.isArray(header.model.bodies)) {
    fail('bad JSON header: no model.joint_names / model.bodies');
  }
  return { header, frames, channels: body.channels, data, contacts, heightfield };
}
