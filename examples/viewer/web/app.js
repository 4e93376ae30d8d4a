// app.js — the viewer page: trial list of the served directory, one rollout played in the 3-D view
// with its plots, and the training-curve tab. window.viewer is the page's scripting interface (the
// browser test and the README filmstrip use it; docs/viewer.md lists it).
import { parseRollout } from './rollout.js';
import { Scene } from './scene.js';
import { Plots, drawCurves } from './plots.js';
import { parseCsv, trainGroups } from './trainlog.js';
import { indexRows } from './trials.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(window.location.search);

const state = { file: null, rollout: null, frame: 0, playing: false, speed: 1, clock: 0, last: 0,
                jointChannels: [], trainCharts: [], trainFile: null };
let scene = null;
let plots = null;

let listNote = '';  // what was wrong with the trial list (bad index entries), shown with every message

function showMessage(text) {
  const m = $('message');
  const all = [text, listNote].filter(Boolean).join('\n');
  m.textContent = all;
  m.hidden = !all;
}

function fail(e) {
  showMessage(e && e.message ? e.message : String(e));
}

const dataUrl = (path) => 'data/' + path.split('/').map(encodeURIComponent).join('/');

async function fetchAs(url, what, kind) {
  let r;
  try {
    r = await fetch(url, { cache: 'no-store' });
  } catch (e) {
    throw new Error(`cannot fetch ${what} (${url}): ${e.message}; is \`unirelo view\` still running?`);
  }
  if (!r.ok) throw new Error(`cannot load ${what} (${url}): HTTP ${r.status}`);
  if (kind === 'json') {
    const text = await r.text();
    try {
      return JSON.parse(text);
    } catch (e) {
      throw new Error(`${what} (${url}) is not valid JSON: ${e.message}`);
    }
  }
  return kind === 'text' ? r.text() : r.arrayBuffer();
}

// ---- the trial list ---------------------------------------------------------------------------
const fmt = (v, d = 2) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '–');

function outcomeText(t) {
  if (t.stood === undefined) return '?';
  if (t.blew_up) return 'blew up';
  if (t.stood) return t.fell ? 'stood, fell' : 'stood';
  return 'did not stand';
}

async function loadList() {
  const list = await fetchAs('api/files', 'the file list', 'json');
  $('root-name').textContent = list.root || '';
  const rows = [];
  const problems = [];
  const covered = new Set();
  for (const f of list.files.filter((x) => x.path === 'index.json' || x.path.endsWith('/index.json'))) {
    let index;
    try {
      index = await fetchAs(dataUrl(f.path), f.path, 'json');
    } catch (e) {
      problems.push(e.message);
      continue;
    }
    const found = indexRows(f.path, index);
    problems.push(...found.problems);
    for (const t of found.rows) {
      covered.add(t.path);
      rows.push(t);
    }
  }
  for (const f of list.files) {
    if (f.path.endsWith('.rollout') && !covered.has(f.path)) rows.push({ path: f.path, file: f.path });
  }
  const body = $('trials').querySelector('tbody');
  body.replaceChildren();
  for (const t of rows) {
    const tr = document.createElement('tr');
    tr.dataset.path = t.path;
    const cells = [t.policy ?? t.file, t.protocol ?? '', t.posture ?? '', t.terrain ?? '', outcomeText(t),
                   t.stood ? fmt(t.tts) : '–'];
    for (const c of cells) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.appendChild(td);
    }
    tr.className = t.stood === undefined ? '' : t.stood && !t.fell ? 'ok' : 'bad';
    tr.title = t.path;
    tr.addEventListener('click', () => openTrial(t.path).catch(fail));
    body.appendChild(tr);
  }
  $('trial-count').textContent = `${rows.length} trial${rows.length === 1 ? '' : 's'}`;
  listNote = problems.join('\n');  // stays on the page under any trial's message
  showMessage('');
  const logs = list.files.filter((x) => x.path === 'train_log.csv' || x.path.endsWith('/train_log.csv'));
  const sel = $('train-file');
  sel.replaceChildren(...logs.map((l) => new Option(l.path, l.path)));
  $('train-none').hidden = logs.length > 0;
  return { rows, logs };
}

// ---- one rollout --------------------------------------------------------------------------------
async function openTrial(path) {
  showMessage('');
  stop();
  const buf = await fetchAs(dataUrl(path), path, 'buffer');
  const r = parseRollout(buf, path);
  const urdf = r.header.model.urdf || 'g1_29dof.urdf';
  const text = await fetchAs('model/' + encodeURIComponent(urdf), `the robot model ${urdf}`, 'text');
  try {
    scene.setRobot(text, r.header.model.bodies);
  } catch (e) {
    throw new Error(`the robot model ${urdf}: ${e.message}`);
  }
  for (const j of r.header.model.joint_names) {
    if (!scene.robot.joints[j]) throw new Error(`the robot model ${urdf} has no joint "${j}" (rollout ${path})`);
    if (!r.data['q.' + j]) throw new Error(`${path}: no channel "q.${j}"`);
  }
  state.file = path;
  state.rollout = r;
  state.jointChannels = r.header.model.joint_names.map((j) => [j, r.data['q.' + j]]);
  scene.setTerrain(r.header.terrain || {}, r.heightfield);
  plots.setRollout(r);
  const scrub = $('scrub');
  scrub.max = String(r.frames - 1);
  describeTrial(r);
  for (const tr of $('trials').querySelectorAll('tr')) tr.classList.toggle('selected', tr.dataset.path === path);
  const url = new URL(window.location.href);
  url.searchParams.set('trial', path);
  window.history.replaceState(null, '', url);
  seek(0);
}

function describeTrial(r) {
  const h = r.header;
  const o = h.outcome || {};
  const t = h.terrain || {};
  const lines = [
    ['policy', `${h.policy?.label ?? '?'} (${h.policy?.source ?? '?'})`],
    ['protocol', `${h.protocol?.name ?? '?'}, u = [${(h.protocol?.command || []).map((v) => fmt(v)).join(', ')}]`],
    ['start', `${h.trial?.posture ?? '?'} (template ${h.trial?.template ?? '?'}), seed ${h.trial?.seed ?? '?'}, trial ${h.trial?.trial ?? '?'}`],
    ['terrain', `${t.type ?? '?'}${t.slope_deg ? ` (${fmt(t.slope_deg, 0)}°)` : ''}, friction ${fmt(t.friction)}`],
    ['outcome', `${outcomeText(o)}${o.stood ? `, TTS ${fmt(o.tts)} s` : ''}`],
    ['frames', `${r.frames} × ${fmt(h.model?.control_dt, 3)} s`],
  ];
  $('trial-info').replaceChildren(...lines.map(([k, v]) => {
    const div = document.createElement('div');
    const b = document.createElement('b');
    b.textContent = k + ' ';
    div.append(b, v);
    return div;
  }));
}

function frameValues(k) {
  const r = state.rollout;
  const d = r.data;
  const p = [d['base.px'][k], d['base.py'][k], d['base.pz'][k]];
  const q = [d['base.qw'][k], d['base.qx'][k], d['base.qy'][k], d['base.qz'][k]];
  const joints = {};
  for (const [name, ch] of state.jointChannels) joints[name] = ch[k];
  const bits = r.contacts[k];
  const contacts = new Set(r.header.model.bodies.filter((_, b) => b < 32 && ((bits >>> b) & 1) === 1));
  return { p, q, joints, contacts };
}

function seek(k) {
  const r = state.rollout;
  if (!r) return;
  k = Math.max(0, Math.min(r.frames - 1, Math.round(Number(k) || 0)));
  state.frame = k;
  const v = frameValues(k);
  scene.pose(v.p, v.q, v.joints, v.contacts);
  plots.setFrame(k);
  $('scrub').value = String(k);
  const d = r.data;
  $('frame-label').textContent = `frame ${k} / ${r.frames - 1}   t = ${fmt(d.t[k])} s`;
  $('frame-values').textContent =
    `α ${fmt(d.alpha[k])}   gates ${fmt(d['gate.frame'][k])} / ${fmt(d['gate.seq'][k])} / ${fmt(d['gate.gait'][k])}` +
    `   m_sup ${fmt(d.margin[k], 3)} m   E ${fmt(d.energy[k])}   h ${fmt(d.h ? d.h[k] : NaN)} m`;
  $('contacts').textContent = v.contacts.size ? `contact: ${[...v.contacts].join(', ')}` : 'contact: none';
}

// ---- playback -----------------------------------------------------------------------------------
function tick(now) {
  if (!state.playing || !state.rollout) return;
  const dt = state.rollout.header.model.control_dt || 0.02;
  state.clock += ((now - state.last) / 1000) * state.speed;
  state.last = now;
  const steps = Math.floor(state.clock / dt);
  if (steps > 0) {
    state.clock -= steps * dt;
    if (state.frame + steps >= state.rollout.frames - 1) {
      seek(state.rollout.frames - 1);
      stop();
      return;
    }
    seek(state.frame + steps);
  }
  requestAnimationFrame(tick);
}

function play() {
  if (!state.rollout) return;
  if (state.frame >= state.rollout.frames - 1) seek(0);
  state.playing = true;
  state.clock = 0;
  state.last = performance.now();
  $('play').textContent = '❚❚ pause';
  requestAnimationFrame(tick);
}

function stop() {
  state.playing = false;
  $('play').textContent = '▶ play';
}

// ---- training curves ----------------------------------------------------------------------------
async function openTrainLog(path) {
  showMessage('');
  const text = await fetchAs(dataUrl(path), path, 'text');
  const table = parseCsv(text, path);
  state.trainCharts.forEach((c) => c.destroy());
  state.trainCharts = drawCurves($('train-plots'), table, trainGroups(table.columns));
  state.trainFile = path;
  $('train-summary').textContent = `${path}: ${table.rows} rows, ${table.columns.length} columns`;
}

function showTab(name) {
  for (const t of ['rollouts', 'training']) {
    $(`tab-${t}`).hidden = t !== name;
    $(`tab-button-${t}`).classList.toggle('active', t === name);
  }
  if (name === 'training' && !state.trainFile && $('train-file').value) openTrainLog($('train-file').value).catch(fail);
  if (name === 'rollouts') scene.resize();
}

// ---- the scripting interface ----------------------------------------------------------------------
function inspect() {
  const back = scene.readBack();
  return {
    file: state.file,
    frames: state.rollout ? state.rollout.frames : 0,
    frame: state.frame,
    joints: back ? back.joints : null,
    base: back ? back.base : null,
    contacts: state.rollout ? [...frameValues(state.frame).contacts] : [],
    plots: plots.describe(),
    message: $('message').hidden ? null : $('message').textContent,
    trainCharts: state.trainCharts.map((u) => ({ title: u.root.querySelector('.u-title')?.textContent ?? '',
                                                  series: u.data.length - 1, points: u.data[0].length })),
  };
}

/** Renders `frames` side by side (each w × h, labelled with its time) and returns a PNG data URL. */
function filmstrip(frames, w, h) {
  const strip = document.createElement('canvas');
  strip.width = w * frames.length;
  strip.height = h;
  const ctx = strip.getContext('2d');
  const r = scene.renderer;
  const saved = scene.camera.position.clone().sub(scene.controls.target);
  // A closer view than the page's default, from the same side.
  scene.camera.position.copy(scene.controls.target).add(saved.clone().multiplyScalar(0.75));
  r.setPixelRatio(1);
  r.setSize(w, h, false);
  scene.camera.aspect = w / h;
  scene.camera.updateProjectionMatrix();
  frames.forEach((k, i) => {
    seek(k);
    scene.render();
    ctx.drawImage(r.domElement, i * w, 0, w, h);
    ctx.fillStyle = '#222';
    ctx.font = '14px sans-serif';
    ctx.fillText(`t = ${state.rollout.data.t[state.frame].toFixed(1)} s`, i * w + 8, h - 10);
    if (i > 0) ctx.fillRect(i * w, 0, 1, h);
  });
  r.setPixelRatio(window.devicePixelRatio || 1);
  scene.camera.position.copy(scene.controls.target).add(saved);
  scene.resize();
  return strip.toDataURL('image/png');
}

// ---- start --------------------------------------------------------------------------------------
const timings = {};
const mark = (name) => { timings[name] = Math.round(performance.now()); };

async function start() {
  mark('script');
  scene = new Scene($('view'));
  mark('webgl');
  plots = new Plots($('plots'), (k) => { stop(); seek(k); });
  $('play').addEventListener('click', () => (state.playing ? stop() : play()));
  $('scrub').addEventListener('input', (e) => { stop(); seek(e.target.value); });
  $('prev').addEventListener('click', () => { stop(); seek(state.frame - 1); });
  $('next').addEventListener('click', () => { stop(); seek(state.frame + 1); });
  $('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value) || 1; });
  $('follow').addEventListener('change', (e) => { scene.follow = e.target.checked; seek(state.frame); });
  $('tab-button-rollouts').addEventListener('click', () => showTab('rollouts'));
  $('tab-button-training').addEventListener('click', () => showTab('training'));
  $('train-file').addEventListener('change', (e) => openTrainLog(e.target.value).catch(fail));
  document.addEventListener('keydown', (e) => {
    if (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT' && e.target.type !== 'range') return;
    if (e.key === ' ') { e.preventDefault(); state.playing ? stop() : play(); }
    if (e.key === 'ArrowRight') { stop(); seek(state.frame + 1); }
    if (e.key === 'ArrowLeft') { stop(); seek(state.frame - 1); }
  });
  const { rows, logs } = await loadList();
  mark('list');
  const wanted = params.get('trial');
  if (wanted) await openTrial(wanted);
  else if (rows.length) await openTrial(rows[0].path);
  else if (logs.length) showTab('training');  // a training run: its curves are what there is to see
  else showMessage('no rollout files and no train_log.csv in this directory: record trials with ' +
                   '`unirelo eval --record DIR` or `unirelo rollout --out DIR/trial.rollout`');
  if (params.has('frame')) seek(Number(params.get('frame')));
  if (params.get('tab') === 'training') showTab('training');
  mark('ready');
}

window.addEventListener('error', (e) => showMessage(`page error: ${e.message}`));
window.addEventListener('unhandledrejection', (e) => fail(e.reason));

const shown = (promise) => promise.then(inspect, (e) => { fail(e); throw e; });  // errors also go on the page
window.viewer = {
  ready: null,  // set below: true once the first trial (or the training tab) is up, false on an error
  open: (path) => shown(openTrial(path)),
  seek: (k) => { stop(); seek(k); return inspect(); },
  inspect,
  filmstrip,
  timings,
  openTrainLog: (path) => shown(openTrainLog(path)),
  showTab,
};
window.viewer.ready = start().then(() => true, (e) => { fail(e); return false; });
