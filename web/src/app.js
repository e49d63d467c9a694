// The dashboard's entry point: reads the session from the URL fragment
// (#token=TOKEN&campaign=CID[&flight=FID]), checks the token, and shows the
// campaigns list, or a campaign (and one of its flights). A wrong or missing
// token shows the sign-in form with the error, never data.
import { ApiFailure, fragment, getJson, readFragment } from './api.js';
import { el } from './dom.js';
import { showCampaign } from './campaign.js';
import { stopAllPolls } from './jobs.js';

const main = document.getElementById('main');

/** The sign-in form, with `error` (a message) above it when given. */
function showSignIn(error) {
  const input = el('input', { type: 'password', name: 'token', autocomplete: 'off', placeholder: 'sgt_…', required: true });
  const form = el('form', { class: 'signin', onsubmit: (ev) => {
    ev.preventDefault();
    location.hash = fragment({ ...readFragment(), token: input.value.trim() });
  } }, el('label', {}, 'Token ', input), ' ', el('button', { type: 'submit' }, 'Sign in'));
  main.replaceChildren(el('section', { id: 'signin' }, el('h2', {}, 'Sign in'),
    error ? el('p', { class: 'error', id: 'signin-error' }, error) : null,
    el('p', { class: 'muted' }, 'The token stays in this tab (the URL fragment is never sent to the server).'),
    form));
  document.body.dataset.view = 'signin';
}

/** The campaigns of the token's organization. */
function showCampaigns(token, list) {
  const rows = list.campaigns.map((c) => el('tr', {},
    el('td', {}, el('a', { href: fragment({ token, campaign: c.id }) }, c.name)),
    el('td', {}, c.imu ? `${c.imu.model} ${c.imu.serial}` : ''), el('td', { class: 'num' }, c.id)));
  main.replaceChildren(el('section', { id: 'campaigns' }, el('h2', {}, 'Campaigns'),
    rows.length ? el('table', {}, el('thead', {}, el('tr', {}, el('th', {}, 'name'), el('th', {}, 'IMU'),
      el('th', { class: 'num' }, 'id'))), el('tbody', {}, rows)) : el('p', { class: 'muted' }, 'No campaigns yet.')));
  document.body.dataset.view = 'campaigns';
}

/** Renders what the fragment names. */
async function route() {
  stopAllPolls();
  const { token, campaign, flight } = readFragment();
  document.getElementById('home').setAttribute('href', token ? fragment({ token }) : '#');
  const who = document.getElementById('who');
  who.replaceChildren();
  if (!token) return showSignIn();
  let list;
  try {
    list = await getJson(token, '/v1/campaigns');  // also checks the token
  } catch (e) {
    const why = e instanceof ApiFailure && e.status === 401 ? 'The token was refused: ' + e.message
                                                           : 'The service did not answer: ' + e.message;
    return showSignIn(why);
  }
  // Signing out forgets the token: it lived only in this tab's URL fragment.
  who.replaceChildren(el('a', { href: '#', id: 'sign-out' }, 'sign out'));
  try {
    if (campaign) await showCampaign(main, token, campaign, flight);
    else showCampaigns(token, list);
  } catch (e) {
    main.replaceChildren(el('section', {}, el('p', { class: 'error', id: 'load-error' }, 'Could not load: ' + e.message)));
  }
}

window.addEventListener('hashchange', route);
route();
