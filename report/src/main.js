// riskspace report viewer: reads the run's data from <script id="riskspace-data" type="application/json">
// (schema riskspace.report/1, docs/report.md) and builds the report inside #riskspace-report: a 3D replay,
// the plots linked to it, the summary and the scenario. Bundled into one IIFE by report/build.mjs.
import { Replay } from './scene.js';
import { Plots } from './plots.js';
import { scenarioBlock, summaryTable } from './summary.js';
import { cssColor, el, formatNumber, formatTime, lowerIndex, riskColor } from './util.js';

const SCHEMA = 'riskspace.report/1';
const SPEEDS = [0.25, 0.5, 1, 2, 4];
const MAX_PAIR_ROWS = 8;
const REGIONS = [
  { name: 'S_O', text: 'outside — no active pair', cls: 'rs-region-o' },
  { name: 'S_P', text: 'protected', cls: 'rs-region-p' },
  { name: 'S_B', text: 'boundary layer', cls: 'rs-region-b' },
];

function readData() {
  const script = document.getElementById('riskspace-data');
  if (!script) throw new Error('the page has no script element with id riskspace-data');
  return JSON.parse(script.textContent);
}

function showError(root, message) {
  root.replaceChildren(el('div', { class: 'rs-error' }, el('h1', null, 'riskspace report'), el('p', null, message)));
  document.body.dataset.ready = 'error';
}

function finite(v) {
  return typeof v === 'number' && Number.isFinite(v);
}

class App {
  constructor(root, data) {
    this.root = root;
    this.data = data;
    this.frames = data.frames || {};
    this.series = data.series || {};
    const ft = this.frames.t || [];
    const st = this.series.t || [];
    const times = ft.length ? ft : st;
    this.t0 = times.length ? times[0] : 0;
    this.t1 = times.length ? times[times.length - 1] : 0;
    this.time = this.t0;
    this.playing = false;
    this.speed = 1;
    this.lastTick = null;
    this.build();
  }

  build() {
    const { data } = this;
    const s = data.summary || {};
    const facts = [s.robot, s.controller && `controller ${s.controller}`, s.plant && `plant ${s.plant}`,
      finite(s.duration_s) && `${formatNumber(s.duration_s)} s`].filter(Boolean);
    const header = el('header', { class: 'rs-header' },
      el('h1', null, data.title || s.scenario || 'riskspace run'),
      el('span', { class: 'rs-facts' }, facts.join(' · ')),
      data.schema && data.schema !== SCHEMA ? el('span', { class: 'rs-warn' }, `schema ${data.schema}, viewer reads ${SCHEMA}`) : null);

    // Replay.
    this.viewport = el('div', { class: 'rs-viewport' });
    this.badge = el('span', { class: 'rs-region' });
    this.clock = el('span', { class: 'rs-clock' });
    this.info = el('div', { class: 'rs-info' });
    const overlay = el('div', { class: 'rs-overlay rs-top-left' }, el('div', null, this.badge, this.clock), this.info);
    this.legend = el('div', { class: 'rs-overlay rs-bottom-right rs-colorbar', title: 'pair lines: r = (d̄ − d)/d̄ of the pair: 0 at the buffer\'s edge, 1 at contact' });
    this.toggles = el('div', { class: 'rs-overlay rs-top-right rs-toggles' });
    this.pairList = el('div', { class: 'rs-overlay rs-bottom-left rs-pairlist' });
    this.viewport.append(overlay, this.legend, this.toggles, this.pairList);

    this.playButton = el('button', { class: 'rs-play', type: 'button', title: 'play / pause (space)', onclick: () => this.togglePlay() }, '▶');
    this.speedSelect = el('select', { class: 'rs-speed', title: 'playback speed', onchange: () => { this.speed = Number(this.speedSelect.value); } },
      ...SPEEDS.map((v) => el('option', { value: v, selected: v === 1 }, `${v}×`)));
    this.slider = el('input', {
      class: 'rs-slider', type: 'range', min: this.t0, max: this.t1, step: 'any', value: this.t0, 'aria-label': 'replay time',
      oninput: () => { this.pause(); this.setTime(Number(this.slider.value)); },
    });
    this.timeText = el('span', { class: 'rs-time' });
    const reset = el('button', { type: 'button', class: 'rs-reset', title: 'frame the robot', onclick: () => { if (this.replay) { this.replay.frameRobot(); this.replay.render(); } } }, 'Reset view');
    const controls = el('div', { class: 'rs-controls' }, this.playButton, this.speedSelect, this.slider, this.timeText, reset);

    const plotsBox = el('div', { class: 'rs-plots' });
    const plotNote = el('div', { class: 'rs-note' },
      el('span', { class: 'rs-swatch' }), 'boundary layer (S_B) · click a plot to move the replay there · drag to zoom, double-click to reset');

    const left = el('section', { class: 'rs-left' }, this.viewport, controls);
    const right = el('section', { class: 'rs-right' }, plotNote, plotsBox);
    const main = el('main', { class: 'rs-main' }, left, right);

    const bottom = el('div', { class: 'rs-bottom' },
      el('section', { class: 'rs-card' }, el('h2', null, 'Summary'), summaryTable(s)),
      el('section', { class: 'rs-card rs-card-wide' }, el('h2', null, 'Scenario'), scenarioBlock(data.scenario_yaml)));

    this.root.replaceChildren(header, main, bottom);
    this.root.classList.add('rs-root');

    try {
      this.replay = new Replay(this.viewport, data);
    } catch (e) {
      this.replay = null;
      this.viewport.append(el('div', { class: 'rs-overlay rs-center' }, `3D view unavailable: ${e && e.message ? e.message : e}`));
    }
    if (this.replay) {
      this.buildToggles();
      const ramp = [0, 0.25, 0.5, 0.75, 1].map((x) => cssColor(riskColor(x))).join(', ');
      this.legend.append(el('span', null, 'pair: buffer edge'), el('span', { class: 'rs-ramp', style: `background: linear-gradient(to right, ${ramp})` }),
        el('span', null, 'contact'));
    }

    this.plots = new Plots(plotsBox, data, (t) => { this.pause(); this.setTime(t); });

    document.addEventListener('keydown', (e) => this.key(e));
    this.setTime(this.t0);
    requestAnimationFrame((now) => this.tick(now));
  }

  buildToggles() {
    const groups = new Set((this.data.bodies || []).map((b) => (b.group === 'robot' || b.group === 'human' ? b.group : 'environment')));
    const items = [
      ['robot', 'Robot', groups.has('robot')],
      ['environment', 'Environment', groups.has('environment')],
      ['human', 'People', groups.has('human')],
      ['links', 'Link frames', (this.data.links || []).length > 0],
      ['pairs', 'Active pairs', true],
      ['grid', 'Grid', true],
    ];
    for (const [layer, label, present] of items) {
      if (!present) continue;
      const box = el('input', { type: 'checkbox', checked: true, 'data-layer': layer });
      box.addEventListener('change', () => { this.replay.setLayer(layer, box.checked); this.replay.render(); });
      this.toggles.append(el('label', null, box, label));
    }
  }

  key(e) {
    const tag = e.target && e.target.tagName;
    if (tag === 'INPUT' && e.target.type !== 'range' && e.target.type !== 'checkbox') return;
    if (tag === 'SELECT' || tag === 'TEXTAREA' || (tag === 'BUTTON' && e.key === ' ')) return;
    const ft = this.frames.t || [];
    if (e.key === ' ') {
      this.togglePlay();
      e.preventDefault();
    } else if ((e.key === 'ArrowRight' || e.key === 'ArrowLeft') && ft.length && tag !== 'INPUT') {
      const k = this.frameIndex() + (e.key === 'ArrowRight' ? 1 : -1);
      this.pause();
      this.setTime(ft[Math.max(0, Math.min(ft.length - 1, k))]);
      e.preventDefault();
    }
  }

  togglePlay() {
    if (this.playing) this.pause();
    else this.play();
  }

  play() {
    if (this.time >= this.t1) this.setTime(this.t0);
    this.playing = true;
    this.lastTick = null;
    this.playButton.textContent = '❚❚';
    this.playButton.classList.add('rs-playing');
  }

  pause() {
    this.playing = false;
    this.playButton.textContent = '▶';
    this.playButton.classList.remove('rs-playing');
  }

  frameIndex() {
    const ft = this.frames.t || [];
    return ft.length ? lowerIndex(ft, this.time) : -1;
  }

  setTime(t) {
    if (!finite(t)) return;
    this.time = Math.max(this.t0, Math.min(this.t1, t));
    const k = this.frameIndex();
    if (this.replay && k >= 0) {
      this.replay.setFrame(k);
      this.replay.render();
    }
    this.plots.setTime(this.time);
    if (document.activeElement !== this.slider || Number(this.slider.value) !== this.time) this.slider.value = String(this.time);
    this.timeText.textContent = `${formatTime(this.time)} / ${formatTime(this.t1)}`;
    this.clock.textContent = `t = ${formatTime(this.time)}`;

    const region = k >= 0 && this.frames.region ? REGIONS[this.frames.region[k]] : null;
    this.badge.className = `rs-region ${region ? region.cls : 'rs-region-none'}`;
    this.badge.textContent = region ? `${region.name} · ${region.text}` : 'no region';
    this.badge.dataset.region = region ? region.name : '';

    const st = this.series.t || [];
    const parts = [];
    if (k >= 0) parts.push(`frame ${k + 1} / ${(this.frames.t || []).length}`);
    if (this.replay) parts.push(`${this.replay.pairCount} active pair${this.replay.pairCount === 1 ? '' : 's'}`);
    if (st.length) {
      const i = lowerIndex(st, this.time);
      const d = (this.series.min_distance || [])[i];
      const r = (this.series.r_plus_norm || [])[i];
      parts.push(`d = ${finite(d) ? `${d.toFixed(4)} m` : '—'}`);
      parts.push(`‖r₊‖ = ${finite(r) ? formatNumber(r, 4) : '—'}`);
    }
    this.info.textContent = parts.join(' · ');
    this.showPairs(k);
  }

  // The frame's active pairs, highest r₊ first: which robot body is near which body, how near.
  showPairs(k) {
    const f = this.frames;
    const off = f.pair_offsets;
    const rows = [];
    if (k >= 0 && off && f.pair_data && k + 1 < off.length) {
      for (let p = off[k]; p < off[k + 1]; ++p) {
        const index = f.pair_index ? f.pair_index[p] : -1;
        const pair = (this.data.pairs || [])[index] || {};
        const d = f.pair_distance ? f.pair_distance[p] : null;
        const ratio = Number.isFinite(pair.buffer) && pair.buffer > 0 && Number.isFinite(d) ? (pair.buffer - d) / pair.buffer : f.pair_data[7 * p + 6];
        rows.push({ r: f.pair_data[7 * p + 6], ratio, d, name: pair.name || `pair ${index}`, kind: pair.kind || '' });
      }
    }
    rows.sort((a, b) => b.r - a.r);
    const shown = rows.slice(0, MAX_PAIR_ROWS);
    const body = el('tbody', null, ...shown.map((row) => el('tr', { 'data-pair': row.name },
      el('td', null, el('span', { class: 'rs-dot', style: `background: ${cssColor(riskColor(row.ratio))}` })),
      el('td', { class: 'rs-pair-name' }, row.name),
      el('td', { class: 'rs-num' }, finite(row.d) ? row.d.toFixed(3) : '—'),
      el('td', { class: 'rs-num' }, formatNumber(row.r, 3)))));
    if (rows.length > shown.length) body.append(el('tr', null, el('td', { colspan: 4, class: 'rs-more' }, `and ${rows.length - shown.length} more`)));
    this.pairList.replaceChildren(...(rows.length ? [el('table', null,
      el('thead', null, el('tr', null, el('th'), el('th', null, 'active pair (robot | other)'), el('th', null, 'd [m]'), el('th', null, 'r₊'))), body)] : []));
    this.pairList.style.display = rows.length ? '' : 'none';
  }

  tick(now) {
    if (this.playing) {
      if (this.lastTick !== null) {
        const dt = Math.min(0.25, (now - this.lastTick) / 1000);
        const t = this.time + dt * this.speed;
        this.setTime(t);
        if (t >= this.t1) this.pause();
      }
      this.lastTick = now;
    }
    if (this.replay && this.replay.dirty) this.replay.render();
    requestAnimationFrame((n) => this.tick(n));
  }
}

function start() {
  let root = document.getElementById('riskspace-report');
  if (!root) {
    root = el('div', { id: 'riskspace-report' });
    document.body.append(root);
  }
  let data;
  try {
    data = readData();
  } catch (e) {
    showError(root, `The report's data could not be read: ${e && e.message ? e.message : e}`);
    console.error('riskspace report: cannot read the data:', e);
    return;
  }
  const app = new App(root, data);
  window.riskspaceReport = {
    data,
    setTime: (t) => app.setTime(Number(t)),
    getTime: () => app.time,
    frameIndex: () => app.frameIndex(),
    play: () => app.play(),
    pause: () => app.pause(),
    setSpeed: (v) => { app.speed = Number(v); app.speedSelect.value = String(v); },
    plots: app.plots.plots,
    replay: app.replay,
    renderer: app.replay ? app.replay.renderer : null,
    ready: true,
  };
  document.body.dataset.ready = '1';
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
