// The run's summary (summary.json) as a table, and the scenario as it ran.
import { el, formatNumber, splitUnit } from './util.js';

// Rows [key path, value, unit] of a summary object; nested objects give dotted keys and inherit the
// unit of their parent's suffix (cycle_time_us.max is in µs).
export function summaryRows(summary, prefix = '', inherited = '') {
  const rows = [];
  for (const [key, value] of Object.entries(summary || {})) {
    const [, own] = splitUnit(key);
    const unit = own || inherited;
    const path = prefix ? `${prefix}.${key}` : key;
    if (value && typeof value === 'object' && !Array.isArray(value)) {
      rows.push(...summaryRows(value, path, unit));
    } else {
      rows.push([path, value, unit]);
    }
  }
  return rows;
}

function valueText(v) {
  if (Array.isArray(v)) return v.map((x) => (typeof x === 'number' ? formatNumber(x) : JSON.stringify(x))).join(', ');
  if (typeof v === 'number') return formatNumber(v);
  if (typeof v === 'boolean') return v ? 'true' : 'false';
  if (v === null || v === undefined) return '—';
  return String(v);
}

export function summaryTable(summary) {
  const body = el('tbody');
  for (const [key, value, unit] of summaryRows(summary)) {
    body.append(el('tr', { 'data-key': key },
      el('th', { scope: 'row' }, key),
      el('td', { class: typeof value === 'number' ? 'rs-num' : 'rs-text', title: typeof value === 'number' ? String(value) : undefined }, valueText(value)),
      el('td', { class: 'rs-unit' }, unit)));
  }
  return el('table', { class: 'rs-summary' },
    el('thead', null, el('tr', null, el('th', null, 'key'), el('th', null, 'value'), el('th', null, 'unit'))),
    body);
}

export function scenarioBlock(yaml) {
  return el('pre', { class: 'rs-yaml' }, yaml || '(no scenario)');
}
