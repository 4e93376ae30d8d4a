// browser_test.cjs — the viewer in headless Chromium against `unirelo view` on a recorded directory:
// the page's robot (joint angles, base pose) and contact bodies equal the file's at the frames we
// seek; every plot has one point per frame; a click on a plot seeks; play advances; the training tab
// draws the log; no console errors. Then bad input: a truncated file, a foreign file, a rollout
// naming a missing URDF, NaN / inf / 3e38 poses, 0 frames and a heightfield nx of "abc" or -1 each
// give their message in the page, and an index.json with a null trial keeps the rest of the list;
// a port in use a clear error.
// Usage (from the build's npm folder): node browser_test.cjs UNIRELO REC_DIR OUT_DIR
'use strict';
const fs = require('fs');
const path = require('path');
const net = require('net');
const { launchBrowser, startServer, run, readRolloutFile, rewriteHeader } = require('./browser.cjs');

const [unirelo, recDir, outDir] = process.argv.slice(2);
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
const close = (a, b, tol) => Math.abs(a - b) <= tol * Math.max(1, Math.abs(b));

function rawGet(port, target) {
  return new Promise((resolve) => {
    const s = net.connect(port, '127.0.0.1', () => s.write(`GET ${target} HTTP/1.0\r\n\r\n`));
    let data = '';
    s.on('data', (d) => { data += d; });
    s.on('end', () => resolve(data));
    s.on('error', (e) => resolve(String(e)));
  });
}

async function main() {
  const t0 = Date.now();
  const index = JSON.parse(fs.readFileSync(path.join(recDir, 'index.json'), 'utf8'));
  check(index.trials.length >= 2, `index.json lists ${index.trials.length} recorded trials`);
  const trial = index.trials.find((t) => t.terrain === 'gravel') || index.trials[0];
  const file = readRolloutFile(path.join(recDir, trial.file));
  const frames = file.frames;
  const server = await startServer(unirelo, recDir);
  const browser = await launchBrowser();
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1280, height: 900 });
    const consoleErrors = [];
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
    page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()}`));

    const tLoad = Date.now();
    await page.goto(`${server.url}?trial=${encodeURIComponent(trial.file)}`, { waitUntil: 'load' });
    const ready = await page.evaluate(() => window.viewer.ready);
    const loadMs = Date.now() - tLoad;
    check(ready === true, `page ready (load + rollout + URDF in ${loadMs} ms)`);
    let st = await page.evaluate(() => window.viewer.inspect());
    check(st.message === null, `no message on the page (${st.message})`);
    check(st.file === trial.file && st.frames === frames, `opened ${st.file} with ${st.frames} frames`);
    const listed = await page.$$eval('#trials tbody tr', (rows) => rows.length);
    check(listed === index.trials.length + 1, `trial list shows ${listed} rows (index + the loose rollout)`);

    const jointNames = file.header.model.joint_names;
    for (const k of [0, Math.floor(frames / 3), frames - 1]) {
      st = await page.evaluate((kk) => window.viewer.seek(kk), k);
      check(st.frame === k, `seek(${k}) → frame ${st.frame}`);
      let worst = 0;
      for (const j of jointNames) worst = Math.max(worst, Math.abs(st.joints[j] - file.value(`q.${j}`, k)));
      check(Object.keys(st.joints).length === 29 && worst <= 1e-6,
            `frame ${k}: 29 joint angles equal the file's (max |Δ| ${worst.toExponential(2)})`);
      const p = ['px', 'py', 'pz'].map((c) => file.value(`base.${c}`, k));
      const q = ['qw', 'qx', 'qy', 'qz'].map((c) => file.value(`base.${c}`, k));
      check(p.every((v, i) => close(st.base.p[i], v, 1e-6)) && q.every((v, i) => close(st.base.q[i], v, 1e-6)),
            `frame ${k}: base pose equals the file's (p ${st.base.p.map((v) => v.toFixed(3))})`);
      const bits = file.contacts(k);
      const expected = file.header.model.bodies.filter((_, b) => (bits >>> b) & 1);
      check(JSON.stringify([...st.contacts].sort()) === JSON.stringify(expected.sort()),
            `frame ${k}: highlighted contact bodies [${st.contacts.join(', ')}] match the file`);
    }
    check(st.plots.length === 4, `${st.plots.length} plots (α+gates, margin, energy, rewards)`);
    for (const p of st.plots) {
      check(p.x === frames && p.series.length > 0 && p.series.every((s) => s.points === frames),
            `plot ${p.id}: ${p.series.length} series × ${frames} points`);
    }
    const alphaPlot = st.plots.find((p) => p.id === 'alpha');
    check(alphaPlot && alphaPlot.series.length === 4, 'the α plot draws α and the three gates');

    await page.screenshot({ path: path.join(outDir, 'viewer_browser_test.png') });
    check(fs.statSync(path.join(outDir, 'viewer_browser_test.png')).size > 10000, 'screenshot written');

    // Click the middle of the α plot: the viewer seeks there.
    const over = await page.$('.plot[data-panel="alpha"] .u-over');
    const box = await over.boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    st = await page.evaluate(() => window.viewer.inspect());
    check(Math.abs(st.frame - (frames - 1) / 2) <= 2, `click on the α plot's middle seeks to frame ${st.frame}`);
    const marker = await page.$eval('.plot[data-panel="alpha"] .frame-marker', (m) => parseFloat(m.style.left));
    check(Math.abs(marker - box.width / 2) <= 3, `frame marker drawn at the cursor (${marker.toFixed(1)} px)`);

    // Play for a moment.
    await page.evaluate(() => window.viewer.seek(0));
    await page.click('#play');
    await new Promise((r) => setTimeout(r, 700));
    await page.click('#play');
    st = await page.evaluate(() => window.viewer.inspect());
    check(st.frame > 3, `play advances (frame ${st.frame} after 0.7 s)`);

    // Training tab.
    const log = await page.evaluate(() => window.viewer.openTrainLog('run/train_log.csv'));
    check(log.trainCharts.length >= 2 && log.trainCharts.every((c) => c.points === 4),
          `training tab: ${log.trainCharts.length} charts of the 4-row log`);

    check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? ': ' + consoleErrors.join(' | ') : ''}`);
    await page.close();

    // Bad input: each gives a message in the page (the page keeps working).
    const badDir = path.join(recDir, 'bad');
    fs.mkdirSync(badDir, { recursive: true });
    const whole = fs.readFileSync(path.join(recDir, trial.file));
    fs.writeFileSync(path.join(badDir, 'truncated.rollout'), whole.subarray(0, whole.length - 1000));
    fs.writeFileSync(path.join(badDir, 'foreign.rollout'), Buffer.from('PK\x03\x04 this is a zip, not a rollout'));
    rewriteHeader(path.join(recDir, trial.file), path.join(badDir, 'nomodel.rollout'),
                  (h) => { h.model.urdf = 'no_such_robot.urdf'; });
    // Poses the page cannot draw: NaN, inf, 3e38 (float32 writes of the recorded file's body).
    const poke = (name, channel, k, v) => {
      const copy = Buffer.from(whole);
      copy.writeFloatLE(v, 24 + file.headerBytes + 4 * (file.channels.indexOf(channel) * frames + k));
      fs.writeFileSync(path.join(badDir, name), copy);
    };
    poke('nan.rollout', 'base.pz', 5, NaN);
    poke('inf.rollout', 'q.left_knee_joint', 1, Infinity);
    poke('huge.rollout', 'base.px', 0, 3e38);
    rewriteHeader(path.join(recDir, trial.file), path.join(badDir, 'nx_abc.rollout'),
                  (h) => { h.body.heightfield.nx = 'abc'; });
    rewriteHeader(path.join(recDir, trial.file), path.join(badDir, 'nx_neg.rollout'),
                  (h) => { h.body.heightfield.nx = -1; });
    // 0 frames: a header with frames 0 and a body of the heights only
    rewriteHeader(path.join(recDir, trial.file), path.join(badDir, 'zero.rollout'), (h) => { h.body.frames = 0; },
                  (r) => r.bytes.subarray(24 + r.headerBytes + 4 * (r.channels.length + 1) * r.frames));
    // An index whose first entry is null: the rest of the list must still show.
    fs.writeFileSync(path.join(badDir, 'index.json'),
                     JSON.stringify({ format: 'unirelo-eval-index', trials: [null, { file: 'nan.rollout' }] }));
    const badFiles = fs.readdirSync(badDir).filter((f) => f.endsWith('.rollout'));
    const bad = await browser.newPage();
    // Opens a good trial first (the list's first row may be a bad one, depending on listing order).
    await bad.goto(`${server.url}?trial=${encodeURIComponent(trial.file)}`, { waitUntil: 'load' });
    await bad.evaluate(() => window.viewer.ready);
    const badRows = await bad.$$eval('#trials tbody tr', (rows) => rows.length);
    check(badRows === index.trials.length + 1 + badFiles.length,
          `with a "trials: [null]" index the list still shows all ${badRows} trials`);
    const listMsg = await bad.evaluate(() => window.viewer.inspect().message);
    check(listMsg === 'bad/index.json: trials[0] is null, not a trial; skipped', `the bad entry is named: "${listMsg}"`);
    for (const [name, needle] of [['truncated', 'truncated'], ['foreign', 'not a unirelo rollout file'],
                                  ['nomodel', 'cannot load the robot model no_such_robot.urdf'],
                                  ['nan', 'bad/nan.rollout: channel "base.pz" at frame 5 is NaN, not a finite number'],
                                  ['inf', 'bad/inf.rollout: channel "q.left_knee_joint" at frame 1 is Infinity'],
                                  ['huge', 'bad/huge.rollout: channel "base.px" at frame 0 is 3.0000000054977558e+38, ' +
                                           'outside ±10000 m'],
                                  ['zero', 'bad/zero.rollout: the rollout has 0 frames: there is nothing to show'],
                                  ['nx_abc', 'bad/nx_abc.rollout: header field body.heightfield.nx is "abc", expected ' +
                                             'an integer in [0, 2147483647]'],
                                  ['nx_neg', 'bad/nx_neg.rollout: header field body.heightfield.nx is -1, expected an ' +
                                             'integer in [0, 2147483647]']]) {
      const msg = await bad.evaluate(async (n) => {
        try { await window.viewer.open(`bad/${n}.rollout`); return 'opened'; } catch (e) { window.viewer.inspect(); }
        const m = document.getElementById('message');
        return m.hidden ? 'no message shown' : m.textContent;
      }, name);
      check(msg.includes(needle), `${name} file → page message "${msg}"`);
    }
    const stillOk = await bad.evaluate((f) => window.viewer.open(f), trial.file);
    check(stillOk.frames === frames, 'after bad files a good one opens again');
    await bad.close();

    // The server: traversal refused, and a second server on the same port fails clearly.
    const port = Number(new URL(server.url).port);
    const trav = await rawGet(port, '/../../../../etc/passwd');
    check(trav.startsWith('HTTP/1.1 403') && !trav.includes('root:'), 'path traversal → 403');
    // A non-loopback --host is warned about before binding (192.0.2.1 is a documentation address no
    // machine has, so nothing is exposed: the bind then fails).
    const remote = await run(unirelo, ['view', recDir, '--host', '192.0.2.1', '--port', '0']);
    check(remote.code === 2 && remote.stderr.startsWith('unirelo view: warning: --host 192.0.2.1 is not a loopback ' +
                                                        'address, so other machines can connect; the viewer has no ' +
                                                        'authentication') &&
          remote.stderr.includes('cannot listen on 192.0.2.1:0'),
          `non-loopback --host → warning first: ${remote.stderr.trim()}`);
    const second = await run(unirelo, ['view', recDir, '--port', String(port)]);
    check(second.code !== 0 && second.stderr.includes('already in use'),
          `port in use → exit ${second.code}: ${second.stderr.trim()}`);
  } finally {
    await browser.close();
    server.proc.kill('SIGTERM');
  }
  console.log(`browser test: ${failures} failure(s), ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  process.exit(failures ? 1 : 0);
}

main().catch((e) => {
  console.error(`FAIL ${e.stack || e}`);
  process.exit(1);
});
