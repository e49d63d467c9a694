// A campaign: its flights with their jobs (live progress), the closure table
// without/with the thermal correction (GET /v1/campaigns/{cid}/closures),
// the crossover statistics before/after the adjustment (…/crossovers), the
// product downloads (…/products) and the map of the lines; below it the
// selected flight (flight.js).
import { download, fragment, getJson } from './api.js';
import { el, numCell, table } from './dom.js';
import { trackJobs } from './jobs.js';
import { showFlight } from './flight.js';
import { drawMap } from './map.js';

/** The closure table: one row per flight, the numbers of the API with 3 decimals. */
function closureSection(data) {
  const h = (label) => ({ label, num: true });
  const rows = data.closures.map((c) => el('tr', { 'data-flight-id': c.flight_id },
    el('td', {}, c.flight), el('td', {}, c.date), numCell(c.day_of_year, 0),
    numCell(c.sensor_temp_min_c, 2, { 'data-field': 'sensor_temp_min_c' }),
    numCell(c.sensor_temp_max_c, 2, { 'data-field': 'sensor_temp_max_c' }),
    numCell(c.closure_mgal, 3, { 'data-field': 'closure_mgal' }),
    numCell(c.closure_thermal_mgal, 3, { 'data-field': 'closure_thermal_mgal' }),
    numCell(c.duration_h, 3, { 'data-field': 'duration_h' }),
    numCell(c.drift_mgal_per_h, 3, { 'data-field': 'drift_mgal_per_h' }),
    numCell(c.drift_thermal_mgal_per_h, 3, { 'data-field': 'drift_thermal_mgal_per_h' }),
    el('td', {}, c.calibration_method ?? '–')));
  return el('section', { id: 'closures' }, el('h2', {}, 'Closure table'),
    table({ id: 'closure-table' }, ['flight', 'date', h('DOY'), h('T min °C'), h('T max °C'), h('closure mGal'),
      h('closure thermal mGal'), h('duration h'), h('drift mGal/h'), h('drift thermal mGal/h'), 'calibration'], rows),
    el('p', { class: 'muted' }, 'closure: the flight\'s latest job without a calibration; thermal: with the thermal correction (its calibration).'));
}

/** The crossover statistics of both adjustment models. */
function crossoverSection(cid, byModel, flightNames) {
  const stats = [['crossovers', 0], ['used', 0], ['rejected', 0], ['rms_before_mgal', 3], ['rms_after_mgal', 3],
                 ['single_line_before_mgal', 3], ['single_line_after_mgal', 3], ['sigma0', 3]];
  const rows = stats.map(([k, d]) => el('tr', {}, el('td', {}, k),
    ...byModel.map((x) => numCell(x.adjustment?.[k], d, { 'data-model': x.model, 'data-field': k }))));
  const first = byModel[0];
  const name = (f) => flightNames.get(f) ?? f;
  const xrows = first.crossovers.map((x) => el('tr', { class: x.rejected ? 'muted' : undefined },
    el('td', {}, `${name(x.flight_a)} ${x.line_a}`), el('td', {}, `${name(x.flight_b)} ${x.line_b}`),
    numCell(x.lat_deg, 5), numCell(x.lon_deg, 5), numCell(x.diff_mgal, 3), numCell(x.diff_adjusted_mgal, 3),
    el('td', {}, x.rejected ? 'rejected' : '')));
  return el('section', { id: 'crossovers' }, el('h2', {}, 'Crossovers'),
    table({ id: 'crossover-stats' }, ['', ...byModel.map((x) => ({ label: x.model, num: true }))], rows),
    el('h3', {}, `${first.crossovers.length} crossovers (model ${first.model}; diff = a − b)`),
    table({ id: 'crossover-list' }, ['line a', 'line b', { label: 'lat °', num: true }, { label: 'lon °', num: true },
      { label: 'diff mGal', num: true }, { label: 'adjusted mGal', num: true }, ''], xrows));
}

/** Download buttons for the campaign's products (fetched with the token, saved as a Blob). */
function downloadSection(token, cid) {
  const adjusted = el('input', { type: 'checkbox', id: 'adjusted' });
  const status = el('span', { class: 'muted' });
  const button = (format, ext) => el('button', { type: 'button', 'data-format': format, onclick: async () => {
    const adj = adjusted.checked;
    status.textContent = `downloading ${format}…`;
    try {
      await download(token, `/v1/campaigns/${cid}/products?format=${format}${adj ? '&adjusted=true' : ''}`,
        `campaign-${cid}${adj ? '-adjusted' : ''}.${ext}`);
      status.textContent = '';
    } catch (e) { status.textContent = 'download failed: ' + e.message; }
  } }, format.toUpperCase());
  return el('section', { id: 'downloads' }, el('h2', {}, 'Products'),
    button('csv', 'csv'), button('xyz', 'xyz'), button('geojson', 'geojson'),
    el('label', {}, adjusted, ' with the crossover adjustment'), ' ', status);
}

/** The flights with their jobs; a finished job reloads the view (new results). */
async function flightSection(token, cid, flights, current) {
  const jobLists = await Promise.all(flights.map((f) => getJson(token, `/v1/flights/${f.id}/jobs`)));
  const reload = (job) => { if (job.state === 'succeeded') window.dispatchEvent(new HashChangeEvent('hashchange')); };
  const rows = flights.map((f, k) => {
    const jobsCell = el('td', {});
    trackJobs(token, jobsCell, jobLists[k].jobs, reload);
    return el('tr', { 'data-flight-id': f.id, class: String(f.id) === current ? 'current' : undefined },
      el('td', {}, el('a', { href: fragment({ token, campaign: cid, flight: f.id }) }, f.name)), el('td', {}, f.date),
      el('td', {}, f.uploads?.imu?.complete ? 'imu ✓' : 'imu –', ' ', f.uploads?.gnss?.complete ? 'gnss ✓' : 'gnss –'),
      jobsCell);
  });
  return el('section', { id: 'flights' }, el('h2', {}, 'Flights'), table({ id: 'flight-table' }, ['flight', 'date', 'uploads', 'jobs'], rows));
}

/** Renders campaign `cid` (and flight `fid` when given) into `main`. */
export async function showCampaign(main, token, cid, fid) {
  const [campaign, { flights }, closures, bias, drift] = await Promise.all([
    getJson(token, `/v1/campaigns/${cid}`), getJson(token, `/v1/campaigns/${cid}/flights`),
    getJson(token, `/v1/campaigns/${cid}/closures`), getJson(token, `/v1/campaigns/${cid}/crossovers?model=bias`),
    getJson(token, `/v1/campaigns/${cid}/crossovers?model=bias-drift`)]);
  const names = new Map(flights.map((f) => [String(f.id), f.name]));
  const mapSection = el('section', { id: 'map' }, el('h2', {}, 'Map of the lines (dgd) and crossovers'));
  const flightView = el('div', { id: 'flight' });
  main.replaceChildren(
    el('section', {}, el('h2', { id: 'campaign-name' }, campaign.name),
      el('p', { class: 'muted' }, `IMU ${campaign.imu?.model ?? ''} ${campaign.imu?.serial ?? ''} · ${flights.length} flights · campaign ${campaign.id}`)),
    await flightSection(token, cid, flights, fid), closureSection(closures), crossoverSection(cid, [bias, drift], names),
    downloadSection(token, cid), flightView, mapSection);
  document.body.dataset.view = 'campaign';
  const done = [];
  if (fid) done.push(showFlight(flightView, token, fid).catch((e) => flightView.replaceChildren(el('p', { class: 'error' }, 'flight: ' + e.message))));
  done.push(drawMap(mapSection, token, bias.flights.filter((f) => !f.skipped), bias.crossovers)
    .catch((e) => mapSection.append(el('p', { class: 'error' }, 'map: ' + e.message))));
  await Promise.all(done);
  document.body.dataset.ready = 'true';
}
