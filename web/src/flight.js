// A flight: closure and drift (GET /v1/flights/{fid}/closure), the lines'
// truth-free statistics (…/lines), and per line the dgd profile with its
// ±1σ band (uPlot; the product of …/gravity), and the sensor temperature when
// the product carries it.
import uPlot from './uPlot.esm.js';
import { getJson } from './api.js';
import { el, numCell, table } from './dom.js';
import { gravityOf, lineIndices, thin } from './gravity.js';

const MAX_POINTS = 2000;  // per plot: more than a laptop screen's width

/** The closure document as a small table. */
function closureView(c) {
  const row = (label, v, d, field) => el('tr', {}, el('td', {}, label), numCell(v, d, { 'data-field': field }));
  return el('div', { id: 'flight-closure' }, el('h3', {}, 'Closure and drift'), el('table', {}, el('tbody', {},
    row('pre-flight dgd mGal', c.pre?.dgd_mgal, 3, 'pre'), row('post-flight dgd mGal', c.post?.dgd_mgal, 3, 'post'),
    row('closure mGal', c.closure_mgal, 3, 'closure_mgal'), row('duration h', c.duration_h, 3, 'duration_h'),
    row('drift mGal/h', c.drift_mgal_per_h, 3, 'drift_mgal_per_h'),
    row('sensor T min °C', c.sensor_temp_min_c, 2, 'sensor_temp_min_c'),
    row('sensor T max °C', c.sensor_temp_max_c, 2, 'sensor_temp_max_c'))));
}

/** The lines' statistics (lines.json). */
function linesView(lines) {
  const rows = lines.map((l) => el('tr', { 'data-line': l.id }, el('td', {}, l.id), numCell(l.length_km, 2),
    numCell(l.heading_deg, 1), numCell(l.mean_h_m, 1), numCell(l.mean_dg_mgal?.d, 3), numCell(l.rms_dg_mgal?.d, 3),
    numCell(l.mean_sigma_mgal?.d, 3)));
  return el('div', {}, el('h3', {}, 'Lines'), table({ id: 'line-table' }, ['line', { label: 'km', num: true },
    { label: 'heading °', num: true }, { label: 'mean h m', num: true }, { label: 'mean dgd mGal', num: true },
    { label: 'RMS dgd mGal', num: true }, { label: 'mean σ dgd mGal', num: true }], rows));
}

/** One uPlot in `box`; marks the box with data-drawn (the browser test looks for it). */
function plot(box, title, series, data, bands) {
  const width = Math.max(400, Math.min(1100, box.parentElement?.clientWidth || 900));
  const u = new uPlot({ title, width, height: 240, series, bands, scales: { x: { time: false } },
                        axes: [{ label: 'time since the start s' }, { label: series[1].label }] }, data, box);
  box.dataset.drawn = String(data[0].length);
  return u;
}

/** The dgd profile of one line with its ±1σ band. */
function lineProfile(box, g, id, idx) {
  const t = g.col('time_s'), d = g.col('dgd_mgal'), s = g.col('sdgd_mgal');
  const k = thin(idx, MAX_POINTS);
  const lo = k.map((i) => (s && s[i] !== null ? d[i] - s[i] : null));
  const hi = k.map((i) => (s && s[i] !== null ? d[i] + s[i] : null));
  const t0 = t[k[0]];
  plot(box, `line ${id}: dgd ±1σ`, [{ label: 's' }, { label: 'dgd mGal', stroke: '#1f5fa8', width: 1.5 },
    { label: '+σ', stroke: 'rgba(31,95,168,0.3)' }, { label: '−σ', stroke: 'rgba(31,95,168,0.3)' }],
  [k.map((i) => t[i] - t0), k.map((i) => d[i]), hi, lo], [{ series: [2, 3], fill: 'rgba(31,95,168,0.15)' }]);
}

/** Renders flight `fid` into `box`. */
export async function showFlight(box, token, fid) {
  const [flight, closure, lines, g] = await Promise.all([getJson(token, `/v1/flights/${fid}`),
    getJson(token, `/v1/flights/${fid}/closure`), getJson(token, `/v1/flights/${fid}/lines`), gravityOf(token, fid)]);
  const plots = el('div', { id: 'profiles' });
  box.replaceChildren(el('section', { id: 'flight-view', 'data-flight-id': fid },
    el('h2', {}, `Flight ${flight.name} (${flight.date}), job ${g.job_id}`),
    closureView(closure), linesView(lines.lines ?? []), el('h3', {}, 'Profiles'), plots));
  for (const [id, idx] of lineIndices(g)) {
    const p = el('div', { class: 'plot profile', 'data-line': id });
    plots.append(p);
    lineProfile(p, g, id, idx);
  }
  const tempName = g.columns.find((c) => /temp/i.test(c));
  if (tempName) {
    const t = g.col('time_s'), v = g.col(tempName);
    const all = thin([...t.keys()], MAX_POINTS);
    const p = el('div', { class: 'plot temperature' });
    plots.append(el('h3', {}, 'Sensor temperature'), p);
    plot(p, tempName, [{ label: 's' }, { label: tempName, stroke: '#b3261e' }], [all.map((i) => t[i] - t[0]), all.map((i) => v[i])]);
  }
}
