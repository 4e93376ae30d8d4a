// plots.js — the time plots under the 3-D view (uPlot): α and the three gate weights, the support
// margin, the recovery energy, the reward terms. A vertical line marks the current frame; a click
// on a plot seeks to the frame under the pointer. All plots share the cursor.
import uPlot from 'uplot';

const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf',
                '#7f7f7f', '#bcbd22'];

/** The plot panels: id, title, the rollout channels drawn, fixed y range or null. */
export const PANELS = [
  { id: 'alpha', title: 'α and gate weights', channels: ['alpha', 'gate.frame', 'gate.seq', 'gate.gait'],
    labels: ['α', 'g frame', 'g seq', 'g gait'], range: [0, 1] },
  { id: 'margin', title: 'support margin m_sup [m]', channels: ['margin'], labels: ['m_sup'], range: null },
  { id: 'energy', title: 'recovery energy E', channels: ['energy'], labels: ['E'], range: null },
  { id: 'reward', title: 'reward terms',
    channels: ['total', 'task', 'rise', 'cmd', 'tcg', 'feas', 'potential', 'reg.total'],
    labels: ['R total', 'R task', 'R rise', 'R cmd', 'R tcg', 'R feas', 'potential', 'R reg'], range: null },
];

export class Plots {
  constructor(container, onSeek) {
    this.container = container;
    this.onSeek = onSeek;
    this.plots = [];
    this.markers = [];
    this.frame = 0;
    this.t = null;
    new ResizeObserver(() => this.resize()).observe(container);
  }

  width() { return Math.max(200, this.container.clientWidth - 8); }

  /** Replaces the plots with those of `rollout`. */
  setRollout(rollout) {
    for (const p of this.plots) p.destroy();
    this.container.replaceChildren();
    this.plots = [];
    this.markers = [];
    this.t = rollout.data.t;
    const sync = uPlot.sync('unirelo-rollout');
    for (const panel of PANELS) {
      const present = panel.channels.filter((c) => rollout.data[c]);
      const div = document.createElement('div');
      div.className = 'plot';
      div.dataset.panel = panel.id;
      this.container.appendChild(div);
      const opts = {
        title: panel.title,
        width: this.width(),
        height: 130,
        cursor: { sync: { key: sync.key }, drag: { x: false, y: false } },
        legend: { live: true },
        scales: { x: { time: false }, y: panel.range ? { range: panel.range } : {} },
        axes: [{ label: 't [s]', size: 30, labelSize: 14 }, { size: 50 }],
        series: [{ label: 't' },
                 ...present.map((c, i) => ({ label: panel.labels[panel.channels.indexOf(c)], width: 1.5,
                                             stroke: COLORS[i % COLORS.length] }))],
      };
      const data = [Array.from(this.t), ...present.map((c) => Array.from(rollout.data[c]))];
      const u = new uPlot(opts, data, div);
      u.panel = panel.id;
      const marker = document.createElement('div');
      marker.className = 'frame-marker';
      u.over.appendChild(marker);
      u.over.addEventListener('click', () => {
        const idx = u.cursor.idx;
        if (idx !== null && idx !== undefined) this.onSeek(idx);
      });
      this.plots.push(u);
      this.markers.push(marker);
    }
    this.setFrame(0);
  }

  setFrame(k) {
    this.frame = k;
    if (!this.t) return;
    this.plots.forEach((u, i) => {
      const x = u.valToPos(this.t[k], 'x');
      this.markers[i].style.left = `${x}px`;
    });
  }

  resize() {
    for (const u of this.plots) u.setSize({ width: this.width(), height: 130 });
    this.setFrame(this.frame);
  }

  /** What the plots hold: per panel the series labels and the number of points of each. */
  describe() {
    return this.plots.map((u) => ({ id: u.panel, x: u.data[0].length,
                                    series: u.data.slice(1).map((s, i) => ({ label: u.series[i + 1].label,
                                                                             points: s.length })) }));
  }
}

/** Line charts of a CSV's columns grouped by name (training curves). */
export function drawCurves(container, table, groups) {
  container.replaceChildren();
  const charts = [];
  const xName = table.columns.includes('iteration') ? 'iteration' : table.columns[0];
  const x = table.values[xName];
  for (const g of groups) {
    const cols = g.columns.filter((c) => table.values[c] && table.values[c].some(Number.isFinite));
    if (cols.length === 0) continue;
    const div = document.createElement('div');
    div.className = 'plot curve';
    container.appendChild(div);
    const opts = {
      title: g.title,
      width: Math.max(280, Math.floor((container.clientWidth - 24) / 2)),
      height: 200,
      scales: { x: { time: false } },
      axes: [{ label: xName, size: 30, labelSize: 14 }, { size: 55 }],
      series: [{ label: xName }, ...cols.map((c, i) => ({ label: c, width: 1.25, stroke: COLORS[i % COLORS.length] }))],
    };
    charts.push(new uPlot(opts, [x, ...cols.map((c) => table.values[c].map((v) => (Number.isFinite(v) ? v : null)))],
                          div));
  }
  return charts;
}
