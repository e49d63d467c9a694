// The session (token from the URL fragment, DESIGN.md "Dashboard") and the
// calls to the /v1 API with `Authorization: Bearer`. The token lives in
// this tab only: never a cookie, never localStorage, never a query string.

/** The fragment's fields: token, campaign, flight (strings or undefined). */
export function readFragment() {
  const p = new URLSearchParams(location.hash.replace(/^#/, ''));
  return { token: p.get('token') || undefined, campaign: p.get('campaign') || undefined,
           flight: p.get('flight') || undefined };
}

/** A fragment for `fields` (undefined fields are left out). */
export function fragment(fields) {
  const p = new URLSearchParams();
  for (const k of ['token', 'campaign', 'flight']) if (fields[k]) p.set(k, fields[k]);
  return '#' + p.toString();
}

/** An API failure: HTTP status and the service's error code and message. */
export class ApiFailure extends Error {
  constructor(status, code, message) { super(message); this.status = status; this.code = code; }
}

/** Calls GET `path` with the token; resolves to the Response (throws ApiFailure on 4xx/5xx). */
export async function call(token, path) {
  const r = await fetch(path, { headers: { Authorization: 'Bearer ' + token }, cache: 'no-store' });
  if (!r.ok) {
    let code = 'http_' + r.status, message = r.statusText;
    try { const e = (await r.json()).error; code = e.code; message = e.message; } catch (_) { /* not JSON */ }
    throw new ApiFailure(r.status, code, message);
  }
  return r;
}

/** GET `path` as JSON. */
export async function getJson(token, path) { return (await call(token, path)).json(); }

/** Downloads `path` (which needs the token) as a file called `name`. */
export async function download(token, path, name) {
  const blob = await (await call(token, path)).blob();
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}
