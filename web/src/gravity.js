// The gravity product of a flight (GET /v1/flights/{fid}/gravity?format=json:
// gravity.csv's columns of DESIGN.md), fetched once per view and shared by
// the flight view and the map.
import { getJson } from './api.js';

const cache = new Map();

/** Column arrays of flight `fid`'s product: {job_id, columns, col(name) -> array|undefined, n}. */
export function gravityOf(token, fid) {
  const key = token + ' ' + fid;
  if (!cache.has(key)) cache.set(key, getJson(token, `/v1/flights/${fid}/gravity?format=json`).then(toColumns));
  return cache.get(key);
}

/** Rows to columns (numbers stay numbers; null stays null). */
function toColumns(doc) {
  const cols = doc.columns.map(() => []);
  for (const row of doc.rows) for (let i = 0; i < cols.length; ++i) cols[i].push(row[i]);
  const index = new Map(doc.columns.map((c, i) => [c, i]));
  return { job_id: doc.job_id, columns: doc.columns, n: doc.rows.length,
           col: (name) => (index.has(name) ? cols[index.get(name)] : undefined) };
}

/** The sample indices of each line id, in time order: Map line -> [i…]. */
export function lineIndices(g) {
  const line = g.col('line') ?? [];
  const out = new Map();
  line.forEach((id, i) => {
    if (id === null || id === undefined || id === '') return;
    if (!out.has(String(id))) out.set(String(id), []);
    out.get(String(id)).push(i);
  });
  return out;
}

/** Every `step`-th of `idx` (and the last), so that a plot holds at most about `max` points. */
export function thin(idx, max) {
  const step = Math.max(1, Math.ceil(idx.length / max));
  const out = idx.filter((_, k) => k % step === 0);
  if (idx.length && out[out.length - 1] !== idx[idx.length - 1]) out.push(idx[idx.length - 1]);
  return out;
}

/** A colour for `v` on a blue–green–red hue scale between lo and hi (readable on white). */
export function colour(v, lo, hi) {
  const t = hi > lo ? Math.min(1, Math.max(0, (v - lo) / (hi - lo))) : 0.5;
  return `hsl(${Math.round(240 * (1 - t))}, 85%, 45%)`;
}
