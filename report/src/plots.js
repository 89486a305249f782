// The time-series plots (uPlot): closest distances (to the environment and of the robot to itself), the
// joint-limit margin, ‖r₊‖, tracking error, σ_min and the SSM margin against time, the
// boundary-layer intervals shaded, a cursor at the replay time, x zoom shared by all plots, and a click
// that moves the replay to the time clicked.
import uPlot from 'uplot';
import { el } from './util.js';

const AXIS = '#a9b1bd';
const GRID = 'rgba(255,255,255,0.07)';
const LAYER_FILL = 'rgba(255,150,40,0.16)';
const Y_AXIS_SIZE = 64;
const LOG_DECADES = 12;
const PLOT_HEIGHT = 132;  // [px] five plots beside the replay fit a 1000 px tall window

function finiteOrNull(v) {
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

function specs(data) {
  const dC = finiteOrNull(data.cartesian_buffer_m);
  const dS = finiteOrNull(data.self_buffer_m);
  const dJ = finiteOrNull(data.joint_buffer_rad);
  const sThre = finiteOrNull(data.sigma_threshold);
  const lines = (...ls) => ls.filter((l) => l.value !== null);
  return [
    {
      name: 'min_distance', title: 'Closest distance', unit: 'm', stroke: '#4fc3f7',
      more: [{ name: 'min_self_distance', title: 'to itself', stroke: '#f06292' }],
      lines: lines({ label: 'd_C (buffer)', value: dC, stroke: '#ffb74d' }, { label: 'self buffer', value: dS, stroke: '#f8bbd0' },
        { label: 'contact', value: 0, stroke: '#e53935' }),
    },
    {
      name: 'min_joint_margin', title: 'Joint-limit margin', unit: 'rad', stroke: '#fff176',
      lines: lines({ label: 'd_J (buffer)', value: dJ, stroke: '#ffb74d' }, { label: 'limit', value: 0, stroke: '#e53935' }),
    },
    { name: 'r_plus_norm', title: '‖r₊‖', unit: '', stroke: '#ef5350', lines: [] },
    { name: 'tracking_error', title: 'Tracking error', unit: 'm', stroke: '#81c784', lines: [] },
    {
      name: 'sigma_min', title: 'σ_min', unit: '', stroke: '#ba68c8', log: true,
      lines: sThre === null ? [] : [{ label: 'σ_thre', value: sThre, stroke: '#ffb74d' }],
    },
    // ISO/TS 15066 speed and separation monitoring: distance − protective separation (< 0: violated).
    ...(data.series && data.series.ssm_margin ? [{
      name: 'ssm_margin', title: 'SSM margin', unit: 'm', stroke: '#4dd0e1',
      // Its range spans both signs (about -1 to +1 m): at the default 30 px between ticks only 0 would fit.
      tickSpace: 20,
      lines: [{ label: 'violation', value: 0, stroke: '#e53935' }],
    }] : []),
  ];
}

// Tick labels of a linear axis: as many digits as the tick spacing needs (uPlot's default shows 0.0001
// steps as 0), exponents for tiny or huge values.
function linearTicks(u, vals, axis, space, incr) {
  const a = Math.max(...vals.map((v) => Math.abs(v || 0)));
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return vals.map((v) => (v === 0 ? '0' : v.toExponential(Math.max(0, Math.min(3, Math.ceil(Math.log10(a / incr)) - 1)))));
  let decimals = 0; // as many as the spacing has (0.025 -> 3)
  while (decimals < 8 && Math.abs(incr * 10 ** decimals - Math.round(incr * 10 ** decimals)) > 1e-6 * incr * 10 ** decimals) ++decimals;
  return vals.map((v) => v.toFixed(decimals));
}

// Tick labels of a log axis: every decade, or every 2nd / 3rd one when there are many (counted from the
// lowest labelled decade; when uPlot already spaced its ticks several decades apart, every one of them).
function logTicks(u, vals) {
  const exact = vals.map((v) => v > 0 && Math.abs(Math.log10(v) - Math.round(Math.log10(v))) < 1e-6);
  const decades = vals.filter((v, i) => exact[i]).map((v) => Math.round(Math.log10(v))).sort((a, b) => a - b);
  const span = decades.length ? decades[decades.length - 1] - decades[0] : 0;
  const step = decades.length > 1 ? decades[1] - decades[0] : 1;
  const every = step > 1 ? 1 : span > 12 ? 3 : span > 6 ? 2 : 1;
  return vals.map((v, i) => (exact[i] && (Math.round(Math.log10(v)) - decades[0]) % every === 0 ? `1e${Math.round(Math.log10(v))}` : ''));
}

function fmt(v, unit) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '—';
  const a = Math.abs(v);
  const s = a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toFixed(4);
  return unit ? `${s} ${unit}` : s;
}

export class Plots {
  /**
   * container: element to fill; data: the report; onSeek(t): called when a plot is clicked.
   */
  constructor(container, data, onSeek) {
    this.container = container;
    this.data = data;
    this.onSeek = onSeek;
    this.intervals = (data.boundary_layer_intervals_s || []).filter(
      (iv) => Array.isArray(iv) && iv.length >= 2 && Number.isFinite(iv[0]) && Number.isFinite(iv[1]),
    );
    this.time = 0;
    this.plots = {};
    this.cursors = {};
    this.syncing = false;
    const series = data.series || {};
    const t = (series.t || []).map((v) => Number(v));
    this.t = t;

    for (const spec of specs(data)) {
      let y = (series[spec.name] || []).map(finiteOrNull);
      if (y.length !== t.length) y = t.map((_, i) => (i < y.length ? y[i] : null));
      let log = !!spec.log;
      let logRange = null;
      if (log) {
        // A log axis over whole decades, at most LOG_DECADES of them below the largest value; smaller
        // values (σ_min of numerically dependent rows reaches 1e-26) and zeros are drawn on its floor.
        let hi = 0;
        for (const v of y) if (v !== null && v > hi) hi = v;
        if (hi > 0) {
          const top = Math.ceil(Math.log10(hi) + 1e-9);
          let lo = Infinity;
          for (const v of y) if (v !== null && v > 0 && v < lo) lo = v;
          const bottom = Math.max(top - LOG_DECADES, Math.floor(Math.log10(lo) - 1e-9));
          logRange = [10 ** Math.min(bottom, top - 1), 10 ** top];
          y = y.map((v) => (v === null ? null : Math.max(v, logRange[0])));
          for (const line of spec.lines) line.value = line.value > 0 ? Math.min(Math.max(line.value, logRange[0]), logRange[1]) : line.value;
        } else {
          log = false; // nothing to draw on a log axis
        }
      }
      const cols = [t, y];
      const seriesOpts = [
        { label: 't', value: (u, v) => (v === null || v === undefined ? '—' : `${v.toFixed(3)} s`) },
        { label: spec.title, stroke: spec.stroke, width: 1.5, spanGaps: false, points: { show: false }, value: (u, v) => fmt(v, spec.unit) },
      ];
      for (const more of spec.more || []) {
        let ym = (series[more.name] || []).map(finiteOrNull);
        if (ym.length !== t.length) ym = t.map((_, i) => (i < ym.length ? ym[i] : null));
        cols.push(ym);
        seriesOpts.push({ label: more.title, stroke: more.stroke, width: 1.5, spanGaps: false, points: { show: false }, value: (u, v) => fmt(v, spec.unit) });
      }
      for (const line of spec.lines) {
        if (log && !(line.value > 0)) continue;
        cols.push(t.map(() => line.value));
        seriesOpts.push({
          label: line.label, stroke: line.stroke, width: 1, dash: [6, 4], points: { show: false }, value: () => fmt(line.value, spec.unit),
        });
      }
      const box = el('div', { class: 'rs-plot', 'data-plot': spec.name });
      container.append(box);
      const opts = {
        title: spec.unit ? `${spec.title} [${spec.unit}]` : spec.title,
        width: this.width(),
        height: PLOT_HEIGHT,
        pxAlign: 0,
        scales: { x: { time: false }, y: log ? { distr: 3, log: 10, auto: false, range: () => logRange } : { auto: true } },
        series: seriesOpts,
        axes: [
          { stroke: AXIS, grid: { stroke: GRID, width: 1 }, ticks: { stroke: GRID, width: 1 } },
          {
            stroke: AXIS, size: Y_AXIS_SIZE, grid: { stroke: GRID, width: 1 }, ticks: { stroke: GRID, width: 1 },
            ...(spec.tickSpace ? { space: spec.tickSpace } : {}),
            values: log ? logTicks : linearTicks,
          },
        ],
        cursor: { sync: { key: 'riskspace' }, drag: { x: true, y: false, setScale: true }, points: { size: 6 } },
        legend: { live: true },
        hooks: {
          drawClear: [(u) => this.shade(u)],
          setScale: [(u, key) => this.scaleChanged(u, key)],
          setSize: [(u) => this.placeCursor(spec.name)],
        },
      };
      const u = new uPlot(opts, cols, box);
      this.plots[spec.name] = u;
      const cursor = el('div', { class: 'rs-time-cursor' });
      u.over.append(cursor);
      this.cursors[spec.name] = cursor;
      this.attachSeek(u);
    }
    this.ready = true;
    if (typeof ResizeObserver !== 'undefined') {
      let last = this.width();
      this.observer = new ResizeObserver(() => {
        const w = this.width();
        if (w === last) return;
        last = w;
        for (const u of Object.values(this.plots)) u.setSize({ width: w, height: PLOT_HEIGHT });
      });
      this.observer.observe(container);
    }
  }

  width() {
    return Math.max(240, Math.floor(this.container.clientWidth) - 4);
  }

  shade(u) {
    if (!this.intervals.length) return;
    const { ctx, bbox } = u;
    const xmin = u.scales.x.min;
    const xmax = u.scales.x.max;
    ctx.save();
    ctx.fillStyle = LAYER_FILL;
    for (const [t0, t1] of this.intervals) {
      if (t1 < xmin || t0 > xmax) continue;
      const x0 = Math.max(bbox.left, u.valToPos(Math.max(t0, xmin), 'x', true));
      const x1 = Math.min(bbox.left + bbox.width, u.valToPos(Math.min(t1, xmax), 'x', true));
      ctx.fillRect(x0, bbox.top, Math.max(1, x1 - x0), bbox.height);
    }
    ctx.restore();
  }

  scaleChanged(u, key) {
    if (key === 'x') {
      for (const name of Object.keys(this.plots)) this.placeCursor(name);
    }
    if (key !== 'x' || this.syncing || !this.ready) return;
    this.syncing = true;
    const { min, max } = u.scales.x;
    for (const other of Object.values(this.plots)) {
      if (other !== u) other.setScale('x', { min, max });
    }
    this.syncing = false;
  }

  attachSeek(u) {
    let downX = null;
    u.over.addEventListener('mousedown', (e) => { downX = e.clientX; });
    u.over.addEventListener('click', (e) => {
      if (downX !== null && Math.abs(e.clientX - downX) > 3) return; // a drag (zoom), not a click
      const rect = u.over.getBoundingClientRect();
      const t = u.posToVal(e.clientX - rect.left, 'x');
      if (Number.isFinite(t)) this.onSeek(t);
    });
  }

  placeCursor(name) {
    const u = this.plots[name];
    const c = this.cursors[name];
    if (!u || !c) return;
    const { min, max } = u.scales.x;
    if (!(this.time >= min && this.time <= max)) {
      c.style.display = 'none';
      return;
    }
    c.style.display = '';
    c.style.left = `${u.valToPos(this.time, 'x').toFixed(1)}px`;
  }

  setTime(t) {
    this.time = t;
    for (const name of Object.keys(this.plots)) this.placeCursor(name);
  }
}
