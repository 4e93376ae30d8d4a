// browser.cjs — shared by the browser test and the filmstrip tool: start `unirelo view` on a free
// port, launch headless Chromium (puppeteer-core, software WebGL), read a rollout file in Node.
'use strict';
const fs = require('fs');
const { spawn } = require('child_process');
const puppeteer = require('puppeteer-core');

function chromiumPath() {
  const candidates = [process.env.CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser'].filter(Boolean);
  const found = candidates.find((p) => fs.existsSync(p));
  if (!found) throw new Error('chromium not found (apt-get install chromium, or set CHROMIUM=/path/to/chromium)');
  return found;
}

async function launchBrowser() {
  const args = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
                '--no-first-run', '--no-default-browser-check', '--disable-dev-shm-usage'];
  if (process.getuid && process.getuid() === 0) args.push('--no-sandbox');  // Chromium refuses root otherwise
  return puppeteer.launch({ executablePath: chromiumPath(), headless: true, args, protocolTimeout: 120000 });
}

/** Starts `unirelo view DIR --port 0`; resolves {url, proc} once it printed its URL. */
function startServer(unirelo, dir, extra = []) {
  return new Promise((resolve, reject) => {
    const proc = spawn(unirelo, ['view', dir, '--port', '0', ...extra], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error(`unirelo view printed no URL in 20 s:\n${out}${err}`)), 20000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/open (http:\/\/\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ url: m[1], proc });
      }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`unirelo view exited (${code}) before serving:\n${out}${err}`));
    });
  });
}

/** Runs a command to completion; resolves {code, stdout, stderr}. */
function run(cmd, args) {
  return new Promise((resolve) => {
    const p = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let stdout = '', stderr = '';
    p.stdout.on('data', (d) => { stdout += d; });
    p.stderr.on('data', (d) => { stderr += d; });
    p.on('exit', (code) => resolve({ code, stdout, stderr }));
  });
}

/** A rollout file read with Node's Buffer (independent of the page's reader). */
function readRolloutFile(path) {
  const b = fs.readFileSync(path);
  if (b.toString('latin1', 0, 16) !== 'unirelo-rollout\n') throw new Error(`${path}: bad magic`);
  const h = b.readUInt32LE(20);
  const header = JSON.parse(b.toString('utf8', 24, 24 + h));
  const { frames, channels } = header.body;
  const start = 24 + h;
  const value = (name, k) => {
    const c = channels.indexOf(name);
    if (c < 0) throw new Error(`${path}: no channel ${name}`);
    return b.readFloatLE(start + 4 * (c * frames + k));
  };
  const contacts = (k) => b.readUInt32LE(start + 4 * (channels.length * frames + k));
  return { header, frames, channels, value, contacts, headerBytes: h, bytes: b };
}

/**
 * Writes a copy of a rollout with a modified header (re-padded), for bad-input tests. `body(r)`
 * gives the bytes after the header (default: the source's own body).
 */
function rewriteHeader(src, dst, edit, body = (r) => r.bytes.subarray(24 + r.headerBytes)) {
  const r = readRolloutFile(src);
  const header = JSON.parse(JSON.stringify(r.header));
  edit(header);
  let json = JSON.stringify(header);
  while (Buffer.byteLength(json) % 4 !== 0) json += ' ';
  const head = Buffer.alloc(24);
  head.write('unirelo-rollout\n', 0, 'latin1');
  head.writeUInt32LE(1, 16);
  head.writeUInt32LE(Buffer.byteLength(json), 20);
  fs.writeFileSync(dst, Buffer.concat([head, Buffer.from(json), body(r)]));
}

module.exports = { chromiumPath, launchBrowser, startServer, run, readRolloutFile, rewriteHeader };
