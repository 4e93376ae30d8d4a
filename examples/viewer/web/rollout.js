// rollout.js — reads a rollout file (format: docs/viewer.md, writer: examples/eval/src/rollout.cpp).
// parseRollout(buffer, name) returns {header, frames, channels, data: {name: Float32Array},
// contacts: Uint32Array, heightfield: Float32Array|null} or throws an Error whose message says
// what is wrong with the file (foreign, truncated, other version, bad header, a header field of the
// wrong type or range, no frames, a pose or height that is not finite or out of range).

const MAGIC = 'unirelo-rollout\n';
export const ROLLOUT_VERSION = 1;
const PREFIX = MAGIC.length + 8;
const MAX_COUNT = 2147483647;  // frames, nx, ny: what the C++ reader accepts (an int)
/** Largest magnitude accepted per kind of pose channel (a G1 trial stays far inside these). */
export const POSE_LIMITS = { time: 1e6, position: 1e4, quaternion: 1.5, joint: 100 };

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
  if (!body || typeof body !== 'object' || !Array.isArray(body.channels) || !body.heightfield ||
      typeof body.heightfield !== 'object') {
    fail('bad JSON header: no "body" description (frames, channels, heightfield)');
  }
  // Types and ranges first: a string or negative count would otherwise turn into NaN sizes or a
  // bare "Invalid typed array length".
  const count = (v, field) => {
    if (!Number.isInteger(v) || v < 0 || v > MAX_COUNT) {
      fail(`header field body.${field} is ${JSON.stringify(v)}, expected an integer in [0, ${MAX_COUNT}]`);
    }
    return v;
  };
  const frames = count(body.frames, 'frames');
  const nx = count(body.heightfield.nx, 'heightfield.nx');
  const ny = count(body.heightfield.ny, 'heightfield.ny');
  const nch = body.channels.length;
  if (nch === 0) fail('header field body.channels is empty, expected at least one channel name');
  body.channels.forEach((c, i) => {
    if (typeof c !== 'string') fail(`header field body.channels[${i}] is ${JSON.stringify(c)}, expected a name`);
  });
  // Doubles do not wrap: a huge count gives a huge size, which the file length then refuses.
  const hf = nx * ny;
  const expected = 4 * (nch * frames + frames + hf);
  const have = bytes.length - PREFIX - headerBytes;
  if (have < expected) {
    fail(`truncated: the header announces ${frames} frames × ${nch} channels (${expected} body bytes), ` +
         `the file holds ${have}`);
  }
  if (have > expected) fail(`${have - expected} unexpected bytes after the body (${expected} expected)`);
  if (frames === 0) fail('the rollout has 0 frames: there is nothing to show');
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
  // The pose drives three.js: NaN, inf or an absurd value would draw nothing (or garbage) without a
  // word. Every pose value must be finite and within its channel's range.
  const check = (channel, values, limit, unit) => {
    for (let k = 0; k < values.length; ++k) {
      const v = values[k];
      if (!Number.isFinite(v) || Math.abs(v) > limit) {
        fail(`channel "${channel}" at frame ${k} is ${v}` +
             (Number.isFinite(v) ? `, outside ±${limit} ${unit}` : ', not a finite number') +
             ': the trial cannot be shown (did it blow up?)');
      }
    }
  };
  check('t', data.t, POSE_LIMITS.time, 's');
  for (const c of ['base.px', 'base.py', 'base.pz']) if (data[c]) check(c, data[c], POSE_LIMITS.position, 'm');
  for (const c of ['base.qw', 'base.qx', 'base.qy', 'base.qz']) if (data[c]) check(c, data[c], POSE_LIMITS.quaternion, '');
  for (const j of header.model.joint_names) if (data['q.' + j]) check('q.' + j, data['q.' + j], POSE_LIMITS.joint, 'rad');
  if (heightfield) check('heightfield', heightfield, POSE_LIMITS.position, 'm');
  return { header, frames, channels: body.channels, data, contacts, heightfield };
}
