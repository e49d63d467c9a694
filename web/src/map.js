// The map of the campaign's lines coloured by dgd, with the crossovers
// marked, drawn on a canvas from the products' coordinates (no tile server:
// the machines have no internet). An equirectangular projection about the
// mean latitude is exact enough over a survey block.
import { el, fmt } from './dom.js';
import { colour, gravityOf, lineIndices, thin } from './gravity.js';

/** Draws the lines of `flights` (CampaignFlight rows) and `crossovers` into `section`. */
export async function drawMap(section, token, flights, crossovers) {
  const products = await Promise.all(flights.map((f) => gravityOf(token, f.flight_id)));
  const tracks = [];
  let lo = Infinity, hi = -Infinity;
  for (const g of products) {
    const lat = g.col('lat_deg'), lon = g.col('lon_deg'), d = g.col('dgd_mgal');
    for (const [, idx] of lineIndices(g)) {
      const k = thin(idx, 1500);
      tracks.push(k.map((i) => [lon[i], lat[i], d[i]]));
      for (const i of k) if (d[i] !== null) { lo = Math.min(lo, d[i]); hi = Math.max(hi, d[i]); }
    }
  }
  if (!tracks.length) { section.append(el('p', { class: 'muted' }, 'No lines processed yet.')); return; }
  const pts = tracks.flat();
  const lat0 = pts.reduce((s, p) => s + p[1], 0) / pts.length;
  const kx = Math.cos(lat0 * Math.PI / 180);
  const xs = pts.map((p) => p[0] * kx), ys = pts.map((p) => p[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const canvas = el('canvas', { class: 'map', id: 'map-canvas' });
  section.append(canvas, el('p', { class: 'legend' }, `dgd ${fmt(lo, 1)} mGal (blue) … ${fmt(hi, 1)} mGal (red); ○ crossover, × rejected`));
  const w = canvas.clientWidth || 900, h = canvas.clientHeight || 420, dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(w * dpr);
  canvas.height = Math.round(h * dpr);
  const c = canvas.getContext('2d');
  c.scale(dpr, dpr);
  const pad = 20, s = Math.min((w - 2 * pad) / (x1 - x0 || 1e-6), (h - 2 * pad) / (y1 - y0 || 1e-6));
  const px = (lon, lat) => [pad + (lon * kx - x0) * s, h - pad - (lat - y0) * s];
  c.lineWidth = 3;
  for (const t of tracks)
    for (let i = 1; i < t.length; ++i) {
      if (t[i][2] === null) continue;
      c.strokeStyle = colour(t[i][2], lo, hi);
      c.beginPath();
      c.moveTo(...px(t[i - 1][0], t[i - 1][1]));
      c.lineTo(...px(t[i][0], t[i][1]));
      c.stroke();
    }
  c.lineWidth = 1.5;
  c.strokeStyle = '#000';
  for (const x of crossovers) {
    const [X, Y] = px(x.lon_deg, x.lat_deg);
    c.beginPath();
    if (x.rejected) { c.moveTo(X - 5, Y - 5); c.lineTo(X + 5, Y + 5); c.moveTo(X + 5, Y - 5); c.lineTo(X - 5, Y + 5); }
    else c.arc(X, Y, 6, 0, 2 * Math.PI);
    c.stroke();
  }
  canvas.dataset.drawn = String(tracks.length);
}
