// Small DOM helpers: elements are built with textContent only (no innerHTML),
// so that no name or message from the API can inject markup.

/** Creates element `tag` with attributes `attrs` (class, data-*, …) and children (nodes or text). */
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'onclick') e.addEventListener('click', v);
    else if (k === 'onsubmit') e.addEventListener('submit', v);
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children.flat()) if (c !== undefined && c !== null) e.append(c instanceof Node ? c : String(c));
  return e;
}

/** A number with `digits` decimals, or "–" when absent. */
export function fmt(v, digits = 3) {
  return typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '–';
}

/** A table cell holding a number; data-value keeps the full value for tests and copy. */
export function numCell(v, digits = 3, attrs = {}) {
  return el('td', { class: 'num', 'data-value': typeof v === 'number' ? String(v) : '', ...attrs }, fmt(v, digits));
}

/** A table from header labels and rows of cells. */
export function table(attrs, headers, rows) {
  return el('table', attrs,
    el('thead', {}, el('tr', {}, headers.map((h) => el('th', { class: h.num ? 'num' : undefined }, h.label ?? h)))),
    el('tbody', {}, rows));
}
