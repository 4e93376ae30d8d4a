// page_check.mjs — Node checks of the page's pure modules (web/rollout.js, web/trials.js) against
// hostile input: poses that are NaN, inf or 3e38, 0 frames, heightfield sizes of the wrong type or
// range, a body size that would wrap in 64-bit arithmetic, and index.json entries that are not
// trials. Each must give its exact message; good input must still parse.
// Usage: node page_check.mjs WEB_DIR (ctest: viewer_page_check).
import fs from 'node:fs';
import path from 'node:path';

const webDir = process.argv[2];
// The modules have no imports of their own, so they load from their text (no bundler, no package type).
const load = (name) => import('data:text/javascript,' + encodeURIComponent(fs.readFileSync(path.join(webDir, name), 'utf8')));
const { parseRollout } = await load('rollout.js');
const { indexRows } = await load('trials.js');

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
function errorOf(fn) {
  try {
    fn();
    return 'accepted';
  } catch (e) {
    return e.message;
  }
}
function expectError(fn, want, what) {
  const got = errorOf(fn);
  check(got === want, `${what} → ${JSON.stringify(got)}${got === want ? '' : ` (expected ${JSON.stringify(want)})`}`);
}

const JOINTS = ['left_knee_joint', 'right_knee_joint'];
const CHANNELS = ['t', 'base.px', 'base.py', 'base.pz', 'base.qw', 'base.qx', 'base.qy', 'base.qz', 'alpha',
                  'gate.frame', 'margin', 'energy', ...JOINTS.map((j) => 'q.' + j)];

/** A rollout file's bytes: `value(channel, k)` per frame, an nx × ny heightfield, `body` overrides. */
function rollout({ frames = 3, value = () => 0.5, nx = 0, ny = 0, heights = null, body = {}, extra = 0 } = {}) {
  const header = {
    format: 'unirelo-rollout', version: 1,
    model: { urdf: 'g1_29dof.urdf', joint_names: JOINTS, bodies: ['pelvis'] },
    body: { frames, channels: CHANNELS, contacts: 'uint32 per frame', heightfield: { nx, ny }, ...body },
  };
  let json = JSON.stringify(header);
  while (Buffer.byteLength(json) % 4 !== 0) json += ' ';
  const n = Number.isInteger(frames) && frames >= 0 ? frames : 0;
  const hf = Number.isInteger(nx * ny) && nx * ny > 0 ? nx * ny : 0;
  const out = Buffer.alloc(24 + Buffer.byteLength(json) + 4 * (CHANNELS.length * n + n + hf) + extra);
  out.write('unirelo-rollout\n', 0, 'latin1');
  out.writeUInt32LE(1, 16);
  out.writeUInt32LE(Buffer.byteLength(json), 20);
  out.write(json, 24, 'utf8');
  let at = 24 + Buffer.byteLength(json);
  CHANNELS.forEach((c) => { for (let k = 0; k < n; ++k, at += 4) out.writeFloatLE(value(c, k), at); });
  at += 4 * n;
  for (let i = 0; i < hf; ++i, at += 4) out.writeFloatLE(heights ? heights(i) : 0.01 * i, at);
  return out.buffer.slice(out.byteOffset, out.byteOffset + out.length);
}
const parse = (buf) => () => parseRollout(buf, 'x.rollout');

// Good files.
const good = parseRollout(rollout(), 'x.rollout');
check(good.frames === 3 && good.data['base.pz'].length === 3 && good.heightfield === null, 'a good flat rollout parses');
const gravel = parseRollout(rollout({ nx: 3, ny: 2 }), 'x.rollout');
check(gravel.heightfield && gravel.heightfield.length === 6, 'a good rollout with a 3 × 2 heightfield parses');

// Poses that cannot be drawn.
const at = (channel, frame, v) => (c, k) => (c === channel && k === frame ? v : 0.5);
expectError(parse(rollout({ value: at('base.px', 1, NaN) })),
            'x.rollout: channel "base.px" at frame 1 is NaN, not a finite number: the trial cannot be shown (did it blow up?)',
            'a NaN base position');
expectError(parse(rollout({ value: at('base.qz', 2, Infinity) })),
            'x.rollout: channel "base.qz" at frame 2 is Infinity, not a finite number: the trial cannot be shown (did it blow up?)',
            'an infinite quaternion');
expectError(parse(rollout({ value: at('q.right_knee_joint', 0, -Infinity) })),
            'x.rollout: channel "q.right_knee_joint" at frame 0 is -Infinity, not a finite number: the trial cannot be ' +
            'shown (did it blow up?)',
            'a -inf joint angle');
expectError(parse(rollout({ value: at('base.pz', 0, 3e38) })),
            'x.rollout: channel "base.pz" at frame 0 is 3.0000000054977558e+38, outside ±10000 m: the trial cannot be ' +
            'shown (did it blow up?)',
            'a base height of 3e38');
expectError(parse(rollout({ value: at('q.left_knee_joint', 2, 3e38) })),
            'x.rollout: channel "q.left_knee_joint" at frame 2 is 3.0000000054977558e+38, outside ±100 rad: the trial ' +
            'cannot be shown (did it blow up?)',
            'a joint angle of 3e38');
expectError(parse(rollout({ value: at('t', 0, NaN) })),
            'x.rollout: channel "t" at frame 0 is NaN, not a finite number: the trial cannot be shown (did it blow up?)',
            'a NaN time');
expectError(parse(rollout({ nx: 2, ny: 2, heights: (i) => (i === 3 ? NaN : 0) })),
            'x.rollout: channel "heightfield" at frame 3 is NaN, not a finite number: the trial cannot be shown (did it ' +
            'blow up?)',
            'a NaN terrain height');
expectError(parse(rollout({ frames: 0 })), 'x.rollout: the rollout has 0 frames: there is nothing to show', '0 frames');

// Sizes of the wrong type or range.
expectError(parse(rollout({ nx: 'abc', ny: 2 })),
            'x.rollout: header field body.heightfield.nx is "abc", expected an integer in [0, 2147483647]',
            'heightfield nx "abc"');
expectError(parse(rollout({ nx: -1, ny: 2 })),
            'x.rollout: header field body.heightfield.nx is -1, expected an integer in [0, 2147483647]',
            'heightfield nx -1');
expectError(parse(rollout({ nx: 2, ny: 1.5 })),
            'x.rollout: header field body.heightfield.ny is 1.5, expected an integer in [0, 2147483647]',
            'heightfield ny 1.5');
expectError(parse(rollout({ body: { frames: '3' } })),
            'x.rollout: header field body.frames is "3", expected an integer in [0, 2147483647]', 'frames "3"');
expectError(parse(rollout({ body: { frames: null } })),
            'x.rollout: header field body.frames is null, expected an integer in [0, 2147483647]', 'frames null');
expectError(parse(rollout({ body: { channels: [] } })),
            'x.rollout: header field body.channels is empty, expected at least one channel name', 'no channels');
expectError(parse(rollout({ body: { channels: ['t', 7] } })),
            'x.rollout: header field body.channels[1] is 7, expected a name', 'a channel name that is a number');
// The size that wrapped the C++ reader's 64-bit check: in doubles it is simply far too large.
expectError(parse(rollout({ frames: 0, body: { frames: 1073741824, channels: ['a', 'b', 'c'],
                                               heightfield: { nx: 2147483647, ny: 2147483647 } }, extra: 4 })),
            'x.rollout: truncated: the header announces 1073741824 frames × 3 channels (18446744073709552000 body ' +
            'bytes), the file holds 4',
            'a body size that wraps in 64 bits');

// The trial list.
let got = indexRows('rec/index.json', { format: 'unirelo-eval-index', trials: [null] });
check(got.rows.length === 0 && got.problems.join('|') === 'rec/index.json: trials[0] is null, not a trial; skipped',
      `trials: [null] → no row, ${JSON.stringify(got.problems)}`);
got = indexRows('rec/index.json', { format: 'unirelo-eval-index',
                                    trials: [{ file: 'a.rollout', stood: true }, null, 5, { file: 7 }, [],
                                             { file: 'b.rollout' }] });
check(JSON.stringify(got.rows.map((r) => r.path)) === '["rec/a.rollout","rec/b.rollout"]',
      `the good entries around bad ones stay listed: ${JSON.stringify(got.rows.map((r) => r.path))}`);
check(JSON.stringify(got.problems) === JSON.stringify([
  'rec/index.json: trials[1] is null, not a trial; skipped',
  'rec/index.json: trials[2] is 5, not a trial; skipped',
  'rec/index.json: trials[3].file is 7, expected a .rollout file name; skipped',
  'rec/index.json: trials[4] is [], not a trial; skipped']), `one message per bad entry: ${JSON.stringify(got.problems)}`);
got = indexRows('index.json', { trials: 'nope' });
check(got.rows.length === 0 && got.problems[0] === 'index.json: not an evaluation index (expected "format": ' +
      '"unirelo-eval-index" and a "trials" list); its trials are not listed', `a foreign index.json: ${got.problems[0]}`);
got = indexRows('index.json', null);
check(got.rows.length === 0 && got.problems.length === 1, 'an index.json that is null');

console.log(`page checks: ${failures} failure(s)`);
process.exit(failures ? 1 : 0);
