// filmstrip.cjs — renders frames of one recorded trial with the viewer in headless Chromium:
// a filmstrip PNG (frames side by side) and a PNG of the trial's α / gate plot.
// Usage (from the build's npm folder):
//   node filmstrip.cjs UNIRELO DIR TRIAL OUT_STRIP.png OUT_PLOT.png T1,T2,... [TILE_W TILE_H]
// TRIAL is the rollout's path relative to DIR; T1,... are times in seconds.
'use strict';
const fs = require('fs');
const { launchBrowser, startServer, readRolloutFile } = require('./browser.cjs');

async function main() {
  const [unirelo, dir, trial, outStrip, outPlot, times, w = '220', h = '260'] = process.argv.slice(2);
  if (!times) throw new Error('usage: node filmstrip.cjs UNIRELO DIR TRIAL OUT_STRIP.png OUT_PLOT.png T1,T2,... [W H]');
  const file = readRolloutFile(`${dir}/${trial}`);
  const dt = file.header.model.control_dt;
  const frames = times.split(',').map((t) => Math.min(file.frames - 1, Math.round(Number(t) / dt)));
  const server = await startServer(unirelo, dir);
  const browser = await launchBrowser();
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1180, height: 900 });
    await page.goto(`${server.url}?trial=${encodeURIComponent(trial)}`, { waitUntil: 'load' });
    if (!(await page.evaluate(() => window.viewer.ready))) {
      throw new Error(await page.evaluate(() => window.viewer.inspect().message));
    }
    const url = await page.evaluate((f, ww, hh) => window.viewer.filmstrip(f, ww, hh), frames, Number(w), Number(h));
    fs.writeFileSync(outStrip, Buffer.from(url.split(',')[1], 'base64'));
    await page.evaluate(() => window.viewer.seek(0));  // frame marker at t = 0, out of the way
    const plot = await page.$('.plot[data-panel="alpha"]');
    await plot.screenshot({ path: outPlot });
    console.log(`wrote ${outStrip} (frames ${frames.join(', ')}) and ${outPlot}`);
  } finally {
    await browser.close();
    server.proc.kill('SIGTERM');
  }
}

main().catch((e) => {
  console.error(`filmstrip: ${e.message || e}`);
  process.exit(1);
});
