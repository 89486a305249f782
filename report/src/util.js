// Small helpers shared by the viewer's parts.

/** Colour of a risk value r on the 0..1 scale: green (0) -> yellow (0.5) -> red (>= 1). Returns [r, g, b] in 0..1. */
export function riskColor(r) {
  const x = Math.min(1, Math.max(0, Number.isFinite(r) ? r : 1));
  if (x < 0.5) return [0.18 + (0.95 - 0.18) * (x / 0.5), 0.8 + (0.82 - 0.8) * (x / 0.5), 0.25 - 0.2 * (x / 0.5)];
  const y = (x - 0.5) / 0.5;
  return [0.95 + 0.05 * y, 0.82 * (1 - y) + 0.15 * y, 0.05 + 0.1 * y];
}

export function cssColor([r, g, b]) {
  return `rgb(${Math.round(r * 255)},${Math.round(g * 255)},${Math.round(b * 255)})`;
}

/** Index of the last element of the sorted array `t` that is <= x (0 when x precedes it). */
export function lowerIndex(t, x) {
  let lo = 0;
  let hi = t.length - 1;
  if (hi < 0 || x <= t[0]) return 0;
  if (x >= t[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= x) lo = mid;
    else hi = mid;
  }
  return lo;
}

/** A DOM element: el('div', {class: 'x', onclick: f}, child, 'text', ...). */
export function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  if (attrs) {
    for (const [k, v] of Object.entries(attrs)) {
      if (v === undefined || v === null || v === false) continue;
      if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else if (k === 'class') e.className = v;
      else if (k === 'text') e.textContent = v;
      else e.setAttribute(k, v === true ? '' : String(v));
    }
  }
  for (const c of children) {
    if (c === undefined || c === null || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

/** A number for reading: up to `digits` significant digits, no trailing zeros, exponent for tiny/huge values. */
export function formatNumber(v, digits = 6) {
  if (v === null || v === undefined) return '—';
  if (typeof v !== 'number') return String(v);
  if (!Number.isFinite(v)) return String(v);
  if (Number.isInteger(v) && Math.abs(v) < 1e15) return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-4 || a >= 1e9)) return v.toExponential(Math.max(0, digits - 1)).replace(/\.?0+e/, 'e');
  return String(Number(v.toPrecision(digits)));
}

/** Time as seconds with 3 decimals. */
export function formatTime(t) {
  return `${(Number.isFinite(t) ? t : 0).toFixed(3)} s`;
}

// Units named by the suffix of a summary key, longest first.
const UNIT_SUFFIXES = [
  ['_rad_s2', 'rad/s²'], ['_rad_s', 'rad/s'], ['_m_s2', 'm/s²'], ['_m_s', 'm/s'],
  ['_us', 'µs'], ['_ms', 'ms'], ['_ns', 'ns'], ['_hz', 'Hz'], ['_deg', '°'], ['_rad', 'rad'],
  ['_mm', 'mm'], ['_m', 'm'], ['_s', 's'], ['_pct', '%'], ['_percent', '%'],
];

/** [name without the unit suffix, unit] of a summary key ('min_distance_m' -> ['min_distance', 'm']). */
export function splitUnit(key) {
  const k = key.toLowerCase();
  for (const [suffix, unit] of UNIT_SUFFIXES) {
    if (k.length > suffix.length && k.endsWith(suffix)) return [key.slice(0, key.length - suffix.length), unit];
  }
  return [key, ''];
}
