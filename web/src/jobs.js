// Live progress of a flight's jobs: one poller per flight asks GET
// /v1/jobs/{id} for the newest unfinished job every 2 s (at most 0.5
// requests per second per flight, issue 15), and stops once every job of the
// flight has finished.
import { getJson } from './api.js';
import { el } from './dom.js';

const FINISHED = new Set(['succeeded', 'failed', 'cancelled']);
const POLL_MS = 2000;
const timers = new Set();

/** Stops every poll (the view changes). */
export function stopAllPolls() {
  for (const t of timers) clearTimeout(t);
  timers.clear();
}

/** The cell content of one job: state, progress bar while running, stage or error. */
function jobView(job) {
  const parts = [el('span', { class: 'state-' + job.state }, job.state)];
  if (!FINISHED.has(job.state)) parts.push(' ', el('progress', { max: 1, value: job.progress ?? 0 }), ' ', job.stage ?? '');
  if (job.error) parts.push(' ', el('span', { class: 'error' }, job.error));
  return el('span', { 'data-job-id': job.job_id, 'data-state': job.state }, `#${job.job_id} `, ...parts);
}

/** Renders `jobs` into `cell` and keeps unfinished ones up to date; `onDone` runs when a job finishes. */
export function trackJobs(token, cell, jobs, onDone) {
  let polls = 0;  // shown as data-polls: the browser test checks the rate
  const byId = new Map(jobs.map((j) => [j.job_id, j]));
  const render = () => cell.replaceChildren(...[...byId.values()].flatMap((j, i) => (i ? [el('br'), jobView(j)] : [jobView(j)])));
  render();
  const tick = async () => {
    const pending = [...byId.values()].filter((j) => !FINISHED.has(j.state));
    if (!pending.length) return;
    try {
      cell.dataset.polls = String(++polls);
      const job = await getJson(token, `/v1/jobs/${pending[0].job_id}`);  // one request per tick
      byId.set(job.job_id, job);
      render();
      if (FINISHED.has(job.state) && onDone) onDone(job);
    } catch (_) { /* transient: try again next tick */ }
    const t = setTimeout(() => { timers.delete(t); tick(); }, POLL_MS);
    timers.add(t);
  };
  if ([...byId.values()].some((j) => !FINISHED.has(j.state))) {
    const t = setTimeout(() => { timers.delete(t); tick(); }, POLL_MS);
    timers.add(t);
  }
}
