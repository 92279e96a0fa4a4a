// graspmap's web page: edit a scenario, run it against this service
// (POST /v1/evaluate, /v1/pairs, /v1/map, /v1/jobs), and show the answers.
// Plain JavaScript modules; every request goes to this origin.

import { lineChart, scatter } from './charts.js';
import { find, lineOf } from './pointer.js';
import { below, fileName, parseUrdf, proposeBase, proposeTip } from './urdf.js';
import { view3d } from './view3d.js';

const $ = (id) => document.getElementById(id);
const COLOURS = { positive: '#1f6fb4', negative: '#d2601a', c: '#2a9d8f', d: '#7b4fb8', r: '#c23b5a', mag: '#222222' };
// A colour per joint (and per spatial branch label), the planar three first.
const JOINTS = ['#1f6fb4', '#d2601a', '#2a9d8f', '#7b4fb8', '#c23b5a', '#8a6d1a', '#3b7d2e', '#555555'];
const TERMS = ['c', 'd', 'r', 'mag'];
const BRANCHES = ['positive', 'negative'];
const num = (v, digits = 4) => (typeof v === 'number' ? v.toFixed(digits) : '—');

/** An HTML element with attributes (`class`, `data-*`, …) and children. */
function el(name, attrs = {}, ...children) {
  const e = document.createElement(name);
  for (const [k, v] of Object.entries(attrs)) if (v != null) e.setAttribute(k, String(v));
  for (const c of children) e.append(c);
  return e;
}

const state = { scenario: null, evaluation: null, ranking: null, job: null, events: null, mapUrl: null };

// ---- the scenario and the settings form -------------------------------

/** The editor's JSON, or null with the syntax error shown. */
function readScenario() {
  const text = $('editor').value;
  try {
    const value = JSON.parse(text);
    if (value === null || typeof value !== 'object' || Array.isArray(value)) throw new SyntaxError('the scenario must be a JSON object');
    $('editor-status').textContent = '';
    $('editor').classList.remove('invalid');
    return value;
  } catch (e) {
    const at = /position (\d+)/.exec(e.message);
    const where = at ? ` (line ${lineOf(text, +at[1])})` : '';
    $('editor-status').textContent = `Not valid JSON${where}: ${e.message}`;
    $('editor').classList.add('invalid');
    if (at) select(+at[1], +at[1] + 1);
    return null;
  }
}

/** Fills the form from the scenario's own values (blank: the default). */
function fillForm(scenario) {
  const w = scenario.weights ?? {};
  $('w-c').value = w.c ?? '';
  $('w-d').value = w.d ?? '';
  $('w-r').value = w.r ?? '';
  $('normalization').value = scenario.normalization ?? '';
  $('samples').value = scenario.trajectory?.samples ?? '';
  const names = (scenario.manipulators ?? []).map((m) => m.name).filter((n) => typeof n === 'string');
  for (const [id, pick] of [['manipulator', 0], ['arm-a', 0], ['arm-b', 1]]) {
    const select = $(id);
    select.replaceChildren(...names.map((n) => el('option', { value: n }, n)));
    if (names[pick] !== undefined) select.value = names[pick];
  }
  fillLimits(scenario);
  fillUrdfArms(scenario);
  // A spatial map has no planar branch to choose.
  $('map-branch-choice').hidden = isSpatial(scenario);
}

// ---- spatial arms: a URDF file from disk fills an arm's `urdf`, its
// base_link and tip_link chosen from the links the file has -------------

/** Whether an arm is a spatial (URDF) one. */
const isSpatialArm = (arm) => arm !== null && typeof arm === 'object' && ['urdf', 'urdf_file', 'base_link', 'tip_link'].some((k) => k in arm);
/** Whether the scenario is spatial: an arm from a URDF, or a box. */
const isSpatial = (scenario) => (scenario?.manipulators ?? []).some(isSpatialArm) || scenario?.object?.box !== undefined;

/** `<option>`s for `names`, `value` selected (kept even when not listed). */
function options(select, names, value) {
  const all = value && !names.includes(value) ? [value, ...names] : names;
  select.replaceChildren(...all.map((n) => el('option', { value: n }, n)));
  if (value) select.value = value;
}

/** The table of URDF arms: per arm its file, what it holds, base and tip. */
function fillUrdfArms(scenario) {
  const arms = Array.isArray(scenario.manipulators) ? scenario.manipulators : [];
  const rows = arms.flatMap((arm, i) => {
    if (!isSpatialArm(arm)) return [];
    const urdf = typeof arm.urdf === 'string' ? parseUrdf(arm.urdf) : null;
    const file = el('input', { type: 'file', accept: '.urdf,.xml,application/xml,text/xml', 'data-arm': i,
      'data-pointer': `/manipulators/${i}/urdf`, 'aria-label': `URDF of ${arm.name ?? i}` });
    file.addEventListener('change', async () => {
      const f = file.files?.[0];
      if (f) useUrdf([i], f.name, await f.text());
    });
    const what = urdf?.error ? `not usable: ${urdf.error}`
      : urdf ? `${urdf.name || 'robot'}: ${urdf.links.length} links, ${urdf.joints.length} joints`
        : arm.urdf_file ? `pick ${fileName(arm.urdf_file)}` : 'pick a URDF file';
    const base = el('select', { 'data-arm': i, 'data-urdf-field': 'base_link', 'data-pointer': `/manipulators/${i}/base_link`, 'aria-label': `base link of ${arm.name ?? i}` });
    const tip = el('select', { 'data-arm': i, 'data-urdf-field': 'tip_link', 'data-pointer': `/manipulators/${i}/tip_link`, 'aria-label': `tip link of ${arm.name ?? i}` });
    const links = urdf && !urdf.error ? urdf : null;
    options(base, links?.links ?? [], arm.base_link ?? '');
    const tips = () => (links ? below(links, base.value).filter((l) => l.depth > 0).map((l) => l.link) : []);
    options(tip, tips(), arm.tip_link ?? '');
    base.addEventListener('change', () => options(tip, tips(), links ? proposeTip(links, base.value, tip.value) : tip.value));
    return [el('tr', {}, el('td', {}, String(arm.name ?? i)), el('td', {}, file), el('td', { class: 'urdf-what' }, what), el('td', {}, base), el('td', {}, tip))];
  });
  const head = el('thead', {}, el('tr', {}, ...['arm', 'URDF file', 'holds', 'base_link', 'tip_link'].map((h) => el('th', {}, h))));
  $('urdf-arms').replaceChildren(head, el('tbody', {}, ...rows));
  $('spatial-arms').hidden = rows.length === 0;
}

/** Writes the chosen base and tip links into the scenario. */
function applyUrdfArms(scenario) {
  for (const select of document.querySelectorAll('#urdf-arms select[data-urdf-field]')) {
    const arm = scenario.manipulators?.[+select.dataset.arm];
    if (isSpatialArm(arm) && select.value) arm[select.dataset.urdfField] = select.value;
  }
}

/**
 * Puts the URDF `text` (from the file `name`) into arms `indices`: their
 * `urdf` (replacing `urdf_file`, which only the command line reads), with
 * base_link and tip_link kept when the file has them, else its root link
 * and its deepest link below the base.
 */
function useUrdf(indices, name, text) {
  const scenario = readScenario();
  if (!scenario) return false;
  const urdf = parseUrdf(text);
  if (urdf.error) {
    $('urdf-status').textContent = `${name}: ${urdf.error}`;
    return false;
  }
  const filled = [];
  for (const i of indices) {
    const arm = scenario.manipulators?.[i];
    if (!isSpatialArm(arm)) continue;
    arm.urdf = text;
    delete arm.urdf_file;
    arm.base_link = proposeBase(urdf, arm.base_link);
    arm.tip_link = proposeTip(urdf, arm.base_link, arm.tip_link);
    filled.push(`${arm.name ?? i} (${arm.base_link} to ${arm.tip_link})`);
  }
  $('editor').value = JSON.stringify(scenario, null, 2);
  fillForm(scenario);
  $('urdf-status').textContent = filled.length
    ? `${name} (${urdf.name || 'robot'}, ${urdf.links.length} links) for ${filled.join(', ')}.`
    : `${name}: the scenario has no arm from a URDF to put it in.`;
  return filled.length > 0;
}

/**
 * Several URDF files: each goes to the arms whose `urdf_file` has its name,
 * else to the first arm still without a URDF.
 */
async function useUrdfFiles(files) {
  const taken = new Set();
  const notes = [];
  for (const file of files) {
    const scenario = readScenario();
    if (!scenario) return;
    const arms = (scenario.manipulators ?? []).map((arm, i) => [arm, i]).filter(([arm]) => isSpatialArm(arm));
    let targets = arms.filter(([arm]) => arm.urdf_file && fileName(arm.urdf_file) === file.name).map(([, i]) => i);
    if (!targets.length) {
      const free = arms.find(([arm, i]) => typeof arm.urdf !== 'string' && !taken.has(i));
      targets = free ? [free[1]] : [];
    }
    for (const i of targets) taken.add(i);
    useUrdf(targets, file.name, await file.text());
    notes.push($('urdf-status').textContent);
  }
  $('urdf-status').textContent = notes.join(' ');
}

const LIMITS = [['velocity_limit', 'rate limit (rad/s)'], ['torque_limit', 'torque limit (N m)']];
const CHECKS = ['position', 'velocity', 'torque'];

/** The links of arm `i` when the scenario has them as objects. */
function linksOf(scenario, i) {
  const links = scenario.manipulators?.[i]?.links;
  return Array.isArray(links) ? links.filter((l) => l && typeof l === 'object') : [];
}

/** The motor-limit table: per arm and link, its two limits (blank: none). */
function fillLimits(scenario) {
  for (const k of CHECKS) $(`check-${k}`).checked = scenario.limits?.[k] !== false;
  const arms = Array.isArray(scenario.manipulators) ? scenario.manipulators : [];
  const head = el('thead', {}, el('tr', {}, el('th', {}, 'arm'), el('th', {}, 'joint'), ...LIMITS.map(([, label]) => el('th', {}, label))));
  const rows = arms.flatMap((arm, i) => linksOf(scenario, i).map((link, j) => el('tr', {},
    el('td', {}, String(arm?.name ?? i)), el('td', {}, String(j + 1)),
    ...LIMITS.map(([field, label]) => {
      const input = el('input', { type: 'number', step: 'any', min: '0', 'data-limit': field, 'data-arm': i, 'data-link': j,
        'data-pointer': `/manipulators/${i}/links/${j}/${field}`, 'aria-label': `${arm?.name ?? i} joint ${j + 1} ${label}` });
      input.value = typeof link[field] === 'number' ? String(link[field]) : '';
      return el('td', {}, input);
    }))));
  $('motor-limits').replaceChildren(head, el('tbody', {}, ...rows));
}

/** Writes the motor-limit table and the check switches into the scenario. */
function applyLimits(scenario) {
  for (const input of document.querySelectorAll('#motor-limits input[data-limit]')) {
    const link = linksOf(scenario, +input.dataset.arm)[+input.dataset.link];
    if (!link) continue;
    if (input.value === '') delete link[input.dataset.limit];
    else link[input.dataset.limit] = Number(input.value);
  }
  const checks = Object.fromEntries(CHECKS.map((k) => [k, $(`check-${k}`).checked]));
  if (scenario.limits !== undefined || CHECKS.some((k) => !checks[k])) scenario.limits = checks;
}

/** Writes the form's scenario settings into the JSON (and the editor). */
function applyForm(scenario) {
  const before = JSON.stringify(scenario);
  const weights = ['c', 'd', 'r'].map((k) => $(`w-${k}`).value);
  if (weights.some((v) => v !== '')) {
    scenario.weights = Object.fromEntries(['c', 'd', 'r'].map((k, i) => [k, weights[i] === '' ? 0 : Number(weights[i])]));
  }
  if ($('normalization').value) scenario.normalization = $('normalization').value;
  if ($('samples').value !== '' && scenario.trajectory && typeof scenario.trajectory === 'object') {
    scenario.trajectory.samples = Number($('samples').value);
  }
  applyLimits(scenario);
  applyUrdfArms(scenario);
  if (JSON.stringify(scenario) !== before) $('editor').value = JSON.stringify(scenario, null, 2);
  return scenario;
}

function setScenario(text) {
  $('editor').value = text;
  clearErrors();
  const scenario = readScenario();
  if (scenario) fillForm(scenario);
}

// ---- errors next to the field they name --------------------------------

function clearErrors() {
  $('errors').replaceChildren();
  $('warnings').replaceChildren();
  for (const e of document.querySelectorAll('.field-error, .field-warning')) e.remove();
  for (const e of document.querySelectorAll('.has-error')) e.classList.remove('has-error');
  for (const e of document.querySelectorAll('.has-warning')) e.classList.remove('has-warning');
  $('editor').classList.remove('invalid');
}

/** Selects characters [start, end) of the editor and scrolls to them. */
function select(start, end) {
  const editor = $('editor');
  editor.focus();
  editor.setSelectionRange(start, end);
  const line = lineOf(editor.value, start);
  const height = parseFloat(getComputedStyle(editor).lineHeight) || 16;
  editor.scrollTop = Math.max(0, (line - 3) * height);
}

/** The form control a pointer names (pointers into the request body). */
function controlsFor(pointer) {
  return [...document.querySelectorAll('[data-pointer]')].filter((c) => {
    const p = c.dataset.pointer;
    return p === pointer || p.startsWith(`${pointer}/`);
  });
}

/**
 * Shows a problem's errors: listed under the editor with their pointers and
 * lines (click: select that JSON path), and beside the form controls they
 * name. `strip` is removed from the pointers first (a job's `/scenario`).
 */
/**
 * Lists `{pointer, detail}` in `list` with its pointer and line (click:
 * select that JSON path in the editor) and shows the detail beside the form
 * controls it names, marked as `kind` ('error' or 'warning'). `strip` is
 * removed from the pointer first (a job's `/scenario`). Where it is found
 * in the editor's text (or null), and the controls it names.
 */
function showAt(list, { pointer: given, detail }, kind, strip) {
  const pointer = strip && given.startsWith(strip) ? given.slice(strip.length) : given;
  const text = $('editor').value;
  const found = find(text, pointer);
  const where = found ? `line ${lineOf(text, found.start)}${found.exact ? '' : `, in ${found.pointer || 'the document'}`}` : '';
  const item = el('li', { class: 'field', 'data-pointer': pointer },
    el('code', {}, pointer || '(the whole body)'), ' ', detail, where ? el('span', { class: 'where' }, ` (${where})`) : '');
  if (found) {
    item.tabIndex = 0;
    item.title = 'Show in the editor';
    const show = () => select(found.start, found.end);
    item.addEventListener('click', show);
    item.addEventListener('keydown', (e) => { if (e.key === 'Enter') show(); });
  }
  list.append(item);
  const controls = controlsFor(pointer);
  for (const control of controls) {
    control.classList.add(`has-${kind}`);
    control.after(el('span', { class: `field-${kind}` }, detail));
  }
  return { found, controls };
}

/**
 * Shows a problem's errors: listed under the editor with their pointers and
 * lines, and beside the form controls they name; the first is selected in
 * the editor. `strip` is removed from the pointers first (a job's `/scenario`).
 */
function showProblem(what, problem, strip = '') {
  const list = $('errors');
  list.append(el('li', { class: 'problem-title' }, `${what}: ${problem.title ?? 'Error'} (${problem.status ?? '?'}) — ${problem.detail ?? ''}`));
  const found = (problem.errors ?? []).map((error) => {
    const { found: at, controls } = showAt(list, error, 'error', strip);
    if (at && !controls.length) $('editor').classList.add('invalid');
    return at;
  });
  const first = found.find((f) => f && f.pointer !== '');
  if (first) select(first.start, first.end);
}

/**
 * Shows an answer's warnings (valid values that are probably not what was
 * meant) under the editor and beside the fields they name, each once
 * however many answers repeat it.
 */
function showWarnings(warnings, strip = '') {
  const list = $('warnings');
  if (!warnings?.length) return;
  if (!list.children.length) list.append(el('li', { class: 'problem-title' }, 'Warnings: the answer was computed, but these values look wrong'));
  const shown = new Set([...list.querySelectorAll('li.field')].map((li) => `${li.dataset.pointer}\n${li.dataset.detail}`));
  for (const warning of warnings) {
    const pointer = strip && warning.pointer.startsWith(strip) ? warning.pointer.slice(strip.length) : warning.pointer;
    if (shown.has(`${pointer}\n${warning.detail}`)) continue;
    shown.add(`${pointer}\n${warning.detail}`);
    showAt(list, warning, 'warning', strip);
    list.lastElementChild.dataset.detail = warning.detail;
  }
}

// ---- talking to the service --------------------------------------------

// ---- the API key: asked for when the service answers 401, kept in this
// tab's sessionStorage only, sent as `Authorization: Bearer` on every call.

const KEY_STORE = 'graspmap.api-key';
const auth = { waiting: null };

function apiKey() {
  try { return sessionStorage.getItem(KEY_STORE) ?? ''; } catch { return ''; }
}

/** `headers` with the API key, when there is one. */
function withKey(headers) {
  const key = apiKey();
  return key ? { ...headers, authorization: `Bearer ${key}` } : headers;
}

function showKeyState() {
  $('auth-set').hidden = apiKey() === '' || !$('auth').hidden;
}

/**
 * Shows the key form; resolves to true once a key is entered, false when
 * the form is cancelled. Every call refused meanwhile waits on the same form.
 * `rejected`: a key was sent and refused.
 */
function askForKey(rejected) {
  $('auth-status').textContent = rejected
    ? 'The service did not accept this API key; enter another.'
    : 'This service needs an API key.';
  $('auth').hidden = false;
  showKeyState();
  $('api-key').focus();
  if (!auth.waiting) {
    let resolve;
    const promise = new Promise((r) => { resolve = r; });
    auth.waiting = { promise, resolve };
  }
  return auth.waiting.promise;
}

function settleKey(entered) {
  const waiting = auth.waiting;
  auth.waiting = null;
  $('auth').hidden = true;
  showKeyState();
  waiting?.resolve(entered);
}

$('auth').addEventListener('submit', (e) => {
  e.preventDefault();
  const key = $('api-key').value.trim();
  if (!key) return;
  try { sessionStorage.setItem(KEY_STORE, key); } catch { /* storage off: nothing to keep */ }
  $('api-key').value = '';
  settleKey(true);
});
$('auth-cancel').addEventListener('click', () => settleKey(false));
$('auth-forget').addEventListener('click', () => {
  try { sessionStorage.removeItem(KEY_STORE); } catch { /* nothing kept */ }
  showKeyState();
});

/** `fetch`, with the API key; on a 401, asks for a key and tries again. */
async function fetchWithKey(path, options) {
  for (;;) {
    const sent = apiKey() !== '';
    const response = await fetch(path, { ...options, headers: withKey(options.headers ?? {}) });
    if (response.status !== 401 || !(await askForKey(sent))) return response;
  }
}

// ---- talking to the service --------------------------------------------

/** Sends `body` as JSON; {ok, status, data, problem, response}. */
async function call(method, path, body, accept = 'application/json') {
  let response;
  try {
    response = await fetchWithKey(path, {
      method,
      headers: body === undefined ? { accept } : { 'content-type': 'application/json', accept },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
  } catch (e) {
    return { ok: false, status: 0, problem: { title: 'No answer', detail: String(e), errors: [] } };
  }
  const type = response.headers.get('content-type') ?? '';
  if (response.ok && !type.includes('json')) return { ok: true, status: response.status, response };
  let data = null;
  try { data = await response.json(); } catch { data = null; }
  if (response.ok) return { ok: true, status: response.status, data, response };
  const problem = data && typeof data === 'object' ? data : { title: response.statusText, detail: `HTTP ${response.status}`, errors: [] };
  return { ok: false, status: response.status, problem };
}

/** Calls `on(event, data)` for each server-sent event of `body` (LF or CRLF lines). */
async function readEvents(body, on) {
  const reader = body.pipeThrough(new TextDecoderStream()).getReader();
  let buffer = '';
  let event = 'message';
  let data = [];
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buffer += value;
    let at;
    while ((at = buffer.indexOf('\n')) >= 0) {
      const line = buffer.slice(0, at).replace(/\r$/, '');
      buffer = buffer.slice(at + 1);
      if (line === '') {
        if (data.length) on(event, data.join('\n'));
        event = 'message';
        data = [];
      } else if (!line.startsWith(':')) {
        const colon = line.indexOf(':');
        const field = colon < 0 ? line : line.slice(0, colon);
        const text = colon < 0 ? '' : line.slice(colon + 1).replace(/^ /, '');
        if (field === 'event') event = text;
        else if (field === 'data') data.push(text);
      }
    }
  }
}

/**
 * Follows the server-sent events at `path` with `fetch` (an EventSource
 * cannot send the Authorization header), calling `on(event, data)`; a
 * dropped stream is reopened, up to 5 times in a row 1 s apart, until
 * `close()`. `onEnd(why)` tells why it stopped on its own.
 */
function followEvents(path, on, onEnd) {
  const controller = new AbortController();
  let closed = false;
  const stop = (why) => { if (!closed) { closed = true; onEnd(why); } };
  (async () => {
    for (let failures = 0; !closed;) {
      try {
        const response = await fetchWithKey(path, { headers: { accept: 'text/event-stream' }, cache: 'no-store', signal: controller.signal });
        if (!response.ok || !response.body) {
          stop(`the event stream answered ${response.status}`);
          return;
        }
        failures = 0;
        await readEvents(response.body, on);
      } catch (e) {
        if (closed) return;
      }
      if (closed) return;
      if (++failures > 5) { stop('the event stream closed'); return; }
      await new Promise((resolve) => { setTimeout(resolve, 1000); });
    }
  })();
  return { close() { closed = true; controller.abort(); } };
}

const withoutEndpointFields = ({ manipulator, arms, top, pareto, series, term, branch, ...scenario }) => scenario;

function evaluateBody(scenario, extra = {}) {
  return { ...withoutEndpointFields(scenario), manipulator: $('manipulator').value || undefined, ...extra };
}

function pairsBody(scenario, extra = {}) {
  const arms = [$('arm-a').value, $('arm-b').value];
  const top = $('top').value === '' ? undefined : Number($('top').value);
  return { ...withoutEndpointFields(scenario), arms: arms.every(Boolean) ? arms : undefined, top, ...extra };
}

function prepare() {
  clearErrors();
  const scenario = readScenario();
  if (!scenario) return null;
  state.scenario = applyForm(scenario);
  return state.scenario;
}

/** Whether an answer is a spatial one (it names its arm's joints). */
const isSpatialAnswer = (answer) => Array.isArray(answer?.joints);

async function runEvaluate(scenario) {
  $('summary').textContent = 'Evaluating…';
  const reply = await call('POST', '/v1/evaluate', evaluateBody(scenario, { pareto: true }));
  if (!reply.ok) {
    $('summary').textContent = 'The evaluation failed: see the errors under the editor.';
    showProblem('Evaluation', reply.problem);
    return;
  }
  state.evaluation = reply.data;
  showWarnings(reply.data.warnings);
  showSummary(reply.data);
  state.evaluationOf = scenario;
  if (isSpatialAnswer(reply.data)) {
    showSpatialEvaluation(reply.data);
    showSpatialChart(reply.data);
    showView3d();
  } else {
    $('view3d-panel').hidden = true;
    showEvaluation(reply.data);
    showChart(reply.data);
  }
  showPareto();
  if ($('map-of').value === 'arm') await showMap();
}

async function runPairs(scenario) {
  $('ranking-summary').textContent = 'Ranking pairs…';
  const reply = await call('POST', '/v1/pairs', pairsBody(scenario, { pareto: true }));
  if (!reply.ok) {
    $('ranking-summary').textContent = 'The ranking failed: see the errors under the editor.';
    showProblem('Pair ranking', reply.problem);
    return;
  }
  state.ranking = reply.data;
  state.rankingOf = scenario;
  showWarnings(reply.data.warnings);
  showRanking(reply.data);
  showPareto();
  showView3d();
  if ($('map-of').value === 'pair') await showMap();
}

// ---- the answers --------------------------------------------------------

function showSummary(answer) {
  const spatial = isSpatialAnswer(answer);
  const parts = [`Arm ${answer.manipulator}: ${answer.results.length} candidates.`];
  if (spatial) parts.push(`${answer.results.reduce((n, c) => n + c.solutions.length, 0)} IK solutions listed over joints ${answer.joints.join(', ')}.`);
  if (answer.best) {
    parts.push(spatial
      ? `Best: candidate ${answer.best.id}, solution ${answer.best.solution} (branch ${answer.best.branch}), MAG ${num(answer.best.mag)}.`
      : `Best: candidate ${answer.best.id} on the ${answer.best.branch} branch, MAG ${num(answer.best.mag)}.`);
  } else parts.push('No feasible configuration.');
  if (answer.recommended_branch) parts.push(`Recommended branch: ${answer.recommended_branch}.`);
  for (const [b, s] of Object.entries(answer.branch_summary ?? {})) {
    parts.push(`${b}: ${s.feasible} feasible, mean MAG ${num(s.mean_mag)}, best ${num(s.best_mag)}.`);
  }
  $('summary').textContent = parts.join(' ');
}

const PEAKS = ['peak_velocity_ratio', 'peak_torque_ratio'];
const PEAK_HEADS = ['rate/limit', 'torque/limit'];

/** A peak ratio's cell (— where the arm has no such limit). */
const peakCell = (v) => el('td', { class: typeof v === 'number' && v > 1 ? 'num over' : 'num peak' }, num(v, 3));

/** Makes cell `e` act on a click, Enter or Space (focusable, still a cell). */
function pickable(e, action) {
  e.tabIndex = 0;
  e.addEventListener('click', action);
  e.addEventListener('keydown', (k) => {
    if (k.key === 'Enter' || k.key === ' ') { k.preventDefault(); action(); }
  });
  return e;
}

function outcomeCells(outcome, id, branch) {
  const columns = TERMS.length + PEAKS.length;
  if (!outcome) return Array.from({ length: columns }, () => el('td', { class: 'absent' }, ''));
  if (!outcome.feasible) {
    return [el('td', { colspan: columns, class: 'infeasible' }, `infeasible: ${outcome.reason} at t = ${num(outcome.at, 3)} s`)];
  }
  const terms = ['mag', 'c', 'd', 'r'].map((k) => pickable(
    el('td', { class: 'num pick', 'data-id': id, 'data-branch': branch, title: `Time series of ${id}, ${branch}` }, num(outcome[k])),
    () => showSeries(id, { branch })));
  return [...terms, ...PEAKS.map((k) => peakCell(outcome[k]))];
}

function showEvaluation(answer) {
  const head = el('thead', {},
    el('tr', {}, el('th', { rowspan: 2 }, 'id'), el('th', { rowspan: 2 }, 'point (m)'),
      el('th', { colspan: 6, class: 'positive' }, 'positive branch'), el('th', { colspan: 6, class: 'negative' }, 'negative branch'),
      el('th', { rowspan: 2 }, 'best')),
    el('tr', {}, ...BRANCHES.flatMap(() => ['MAG', 'C', 'D', 'R', ...PEAK_HEADS].map((t) => el('th', { class: 'num' }, t)))));
  const best = answer.best;
  const body = el('tbody', {}, ...answer.results.map((c) => {
    const row = el('tr', { class: best && best.id === c.id ? 'best' : null },
      el('td', {}, c.id), el('td', { class: 'num' }, vector(c.point)),
      ...outcomeCells(c.branches.positive, c.id, 'positive'), ...outcomeCells(c.branches.negative, c.id, 'negative'),
      el('td', {}, c.best_branch ?? '—'));
    return row;
  }));
  $('evaluation').replaceChildren(head, body);
  $('evaluation-tools').hidden = true;
}

/** Numbers to `digits` places, comma-separated. */
const vector = (values, digits = 3) => values.map((v) => num(v, digits)).join(', ');

/**
 * A spatial solution's cells: its number, branch and q0, then its terms
 * (a click or Enter on one plots its time series) and peaks, or why it is
 * infeasible (a click plots the series up to the failure, when given).
 */
function solutionCells(c, s) {
  const series = () => showSeries(c.id, { solution: s.solution });
  const title = `Time series of candidate ${c.id}, solution ${s.solution}`;
  const cells = [el('td', { class: 'num' }, String(s.solution)), el('td', { class: 'branch' }, s.branch), el('td', { class: 'num q0' }, vector(s.q0))];
  if (!s.feasible) {
    return [...cells, pickable(el('td', { colspan: TERMS.length + PEAKS.length, class: 'infeasible pick', 'data-id': c.id, 'data-solution': s.solution, title },
      `infeasible: ${s.reason} at t = ${num(s.at, 3)} s`), series)];
  }
  const terms = ['mag', 'c', 'd', 'r'].map((k) => pickable(
    el('td', { class: 'num pick', 'data-id': c.id, 'data-solution': s.solution, title }, num(s[k])), series));
  return [...cells, ...terms, ...PEAKS.map((k) => peakCell(s[k]))];
}

/**
 * A spatial answer: one row per candidate (its best solution, else its
 * first), its other solutions folded under it (the ▸ button, or "Show
 * every solution"), so hundreds of candidates × 8 solutions stay readable.
 */
function showSpatialEvaluation(answer) {
  const heads = ['', 'id', 'point (m)', 'rpy (rad)', 'solution', 'branch', 'q0 (rad)'];
  const head = el('thead', {}, el('tr', {}, ...heads.map((h) => el('th', h === 'q0 (rad)' ? { title: answer.joints.join(', ') } : {}, h)),
    ...['MAG', 'C', 'D', 'R', ...PEAK_HEADS].map((t) => el('th', { class: 'num' }, t))));
  const best = answer.best;
  const columns = TERMS.length + PEAKS.length + 3;
  const bodies = answer.results.map((c) => {
    const where = [el('td', {}, c.id), el('td', { class: 'num' }, vector(c.point)), el('td', { class: 'num' }, vector(c.rpy))];
    const body = el('tbody', { 'data-id': c.id });
    if (c.solutions.length === 0) {
      body.append(el('tr', {}, el('td', {}), ...where, el('td', { colspan: columns, class: 'infeasible' },
        c.reason ? `no solution: ${c.reason} at t = ${num(c.at, 3)} s` : 'no solution on the requested branches')));
      return body;
    }
    const first = c.solutions.find((s) => s.solution === c.best_solution) ?? c.solutions[0];
    const rest = c.solutions.filter((s) => s !== first);
    const rowOf = (s, lead, cells) => el('tr', {
      class: [best && best.id === c.id && best.solution === s.solution ? 'best' : '', lead ? '' : 'more'].join(' ').trim() || null,
      'data-solution': s.solution,
    }, ...cells, ...solutionCells(c, s));
    const toggle = el('td', {});
    if (rest.length) {
      const button = el('button', { type: 'button', class: 'fold', 'aria-expanded': 'false',
        'aria-label': `Show the ${c.solutions.length} solutions of candidate ${c.id}` }, `▸ ${c.solutions.length}`);
      button.addEventListener('click', () => fold(body, button.getAttribute('aria-expanded') !== 'true'));
      toggle.append(button);
    }
    body.append(rowOf(first, true, [toggle, ...where]));
    for (const s of rest) {
      const row = rowOf(s, false, [el('td', {}), el('td', { class: 'same' }, c.id), el('td', {}), el('td', {})]);
      row.hidden = true;
      body.append(row);
    }
    return body;
  });
  $('evaluation').replaceChildren(head, ...bodies);
  $('evaluation-tools').hidden = false;
  $('evaluation-note').textContent = `${answer.results.length} candidates; each row shows a candidate's best solution (else its first), ▸ lists all of them. q0 is over ${answer.joints.join(', ')}.`;
}

/** Shows (`open`) or folds the other solutions of one candidate's rows. */
function fold(body, open) {
  for (const row of body.querySelectorAll('tr.more')) row.hidden = !open;
  const button = body.querySelector('button.fold');
  if (!button) return;
  button.setAttribute('aria-expanded', String(open));
  button.textContent = `${open ? '▾' : '▸'} ${body.rows.length}`;
}

/** The candidates' ids as x ticks, thinned to about 24 labels. */
function candidateTicks(results) {
  const every = Math.max(1, Math.ceil(results.length / 24));
  return results.flatMap((c, i) => (i % every === 0 ? [{ at: i, label: c.id }] : []));
}

function showChart(answer) {
  const x = answer.results.map((_, i) => i);
  const xTicks = candidateTicks(answer.results);
  const value = (c, b, t) => {
    const o = c.branches[b];
    return o && o.feasible ? o[t] : null;
  };
  const charts = TERMS.map((t) => lineChart({
    title: `${t === 'mag' ? 'MAG' : t.toUpperCase()} index`,
    x, xTicks, markers: true, height: 170,
    xLabel: t === 'mag' ? 'candidate' : undefined,
    series: BRANCHES.filter((b) => answer.settings.branches.includes(b))
      .map((b) => ({ name: b, color: COLOURS[b], dashed: b === 'negative', values: answer.results.map((c) => value(c, b, t)) })),
  }));
  $('chart').replaceChildren(...charts);
}

/** A spatial answer's chart: per candidate and branch label, its best solution's terms. */
function showSpatialChart(answer) {
  const labels = [...new Set(answer.results.flatMap((c) => c.solutions.map((s) => s.branch)))].sort();
  const x = answer.results.map((_, i) => i);
  const value = (c, label, t) => {
    const feasible = c.solutions.filter((s) => s.branch === label && s.feasible);
    return feasible.length ? feasible.reduce((a, s) => (s.mag > a.mag ? s : a))[t] : null;
  };
  const charts = TERMS.map((t) => lineChart({
    title: `${t === 'mag' ? 'MAG' : t.toUpperCase()} index (best solution per branch)`,
    x, xTicks: candidateTicks(answer.results), markers: true, height: 170,
    xLabel: t === 'mag' ? 'candidate' : undefined,
    series: labels.map((label, i) => ({ name: label, color: JOINTS[i % JOINTS.length], dashed: i % 2 === 1, values: answer.results.map((c) => value(c, label, t)) })),
  }));
  $('chart').replaceChildren(...charts);
}

/** The headers of the MAG, C, D and R columns, aligned as their numbers. */
function numberHeads() {
  return ['MAG', 'C', 'D', 'R'].map((h) => el('th', { class: 'num' }, h));
}

/** A ranking row's arms' solutions (spatial) and branches, as shown. */
const solutionsText = (row) => (row.solutions ?? []).map((s) => String(s)).join(' + ');

/** A ranking; `paged`: a job's `page` (which rows of how many it holds). */
function showRanking(answer, paged) {
  const spatial = answer.ranking.some((row) => Array.isArray(row.solutions));
  const page = paged ? ` (rows ${paged.offset + 1}–${paged.offset + answer.ranking.length} of ${paged.rows})` : '';
  $('ranking-summary').textContent = `Arms ${answer.arms.join(' and ')}: ${answer.feasible} of ${answer.evaluated} configurations feasible; the best ${answer.ranking.length}${page}:`;
  const heads = spatial ? ['rank', 'ids', 'solutions', 'branches'] : ['rank', 'ids', 'branches'];
  const head = el('thead', {}, el('tr', {}, ...heads.map((h) => el('th', {}, h)), ...numberHeads(),
    ...PEAK_HEADS.map((h) => el('th', { class: 'num' }, h))));
  // A row's peaks per arm, in arm order (— for an arm without such limits).
  const perArm = (values) => {
    const list = values ?? [];
    const over = list.some((v) => typeof v === 'number' && v > 1);
    return el('td', { class: over ? 'num over' : 'num peak' }, list.map((v) => num(v, 3)).join(' + '));
  };
  state.rankRow = answer.ranking[0] ?? null;
  const body = el('tbody', {}, ...answer.ranking.map((row) => {
    const tr = el('tr', {},
      el('td', {}, row.rank), el('td', {}, row.ids.join(' + ')), ...(spatial ? [el('td', { class: 'solutions' }, solutionsText(row))] : []),
      el('td', {}, row.branches.join(' + ')),
      ...['mag', 'c', 'd', 'r'].map((k) => el('td', { class: 'num' }, num(row[k]))),
      ...PEAKS.map((k) => perArm(row[k])));
    if (!spatial) return tr;
    // A spatial row, clicked or with Enter: its pair's frames in the 3-D view.
    tr.title = 'Show this pair in the 3-D view';
    if (row === state.rankRow) tr.classList.add('selected');
    return pickable(tr, () => {
      for (const other of tr.parentElement.rows) other.classList.toggle('selected', other === tr);
      state.rankRow = row;
      showView3d();
    });
  }));
  $('ranking').replaceChildren(head, body);
}

function showPareto() {
  const rows = [];
  const points = [];
  const evaluation = state.evaluation;
  const spatial = isSpatialAnswer(evaluation);
  if (evaluation?.pareto) {
    const key = (id, choice) => `${id}/${choice}`;
    const front = new Set(evaluation.pareto.map((p) => key(p.id, spatial ? p.solution : p.branch)));
    for (const c of evaluation.results) {
      const outcomes = spatial
        ? c.solutions.map((s) => [s.solution, `solution ${s.solution} (${s.branch})`, s])
        : BRANCHES.map((b) => [b, b, c.branches[b]]);
      for (const [choice, named, o] of outcomes) {
        if (o?.feasible) points.push({ x: o.c, y: o.r, size: o.d, front: front.has(key(c.id, choice)), label: `arm ${evaluation.manipulator}: ${c.id} ${named}: C ${num(o.c)}, D ${num(o.d)}, R ${num(o.r)}` });
      }
    }
    rows.push(...evaluation.pareto.map((p) => [`arm ${evaluation.manipulator}`, p.id, spatial ? `${p.solution} (${p.branch})` : p.branch, p]));
  }
  if (state.ranking?.pareto) {
    rows.push(...state.ranking.pareto.map((p) => [`pair ${state.ranking.arms.join('+')}`, p.ids.join(' + '),
      p.solutions ? p.solutions.map((s, i) => `${s} (${p.branches[i]})`).join(' + ') : p.branches.join(' + '), p]));
  }
  const head = el('thead', {}, el('tr', {}, ...['set', 'ids', spatial ? 'solutions (branches)' : 'branches'].map((h) => el('th', {}, h)), ...numberHeads()));
  const body = el('tbody', {}, ...rows.map(([set, ids, branches, p]) => el('tr', {},
    el('td', {}, set), el('td', {}, ids), el('td', {}, branches), ...['mag', 'c', 'd', 'r'].map((k) => el('td', { class: 'num' }, num(p[k]))))));
  $('pareto').replaceChildren(head, body);
  $('pareto-plot').replaceChildren(points.length
    ? scatter({ title: 'One arm: R against C (size: D; filled: the front)', points, xLabel: 'C', yLabel: 'R' })
    : '');
}

/**
 * The map of the last scenario run: of the evaluated arm, or with `arms`
 * of the ranked pair (its best pairs drawn). A spatial scenario's map is
 * its three views; it has no planar branch to choose.
 */
async function showMap({ quiet = false } = {}) {
  if (!state.scenario) return false;
  const options = { term: $('map-term').value, branch: isSpatial(state.scenario) ? undefined : $('map-branch').value };
  const body = $('map-of').value === 'pair' ? pairsBody(state.scenario, options) : evaluateBody(state.scenario, options);
  $('map-error').textContent = 'Drawing the map…';
  const reply = await call('POST', '/v1/map', body, 'image/svg+xml');
  const img = $('map');
  if (!reply.ok || !reply.response) {
    img.hidden = true;
    const p = reply.problem ?? { title: 'Not an image', detail: '' };
    const pointers = (p.errors ?? []).map((e) => `${e.pointer}: ${e.detail}`).join('; ');
    $('map-error').textContent = `No map: ${p.title ?? ''} (${reply.status}) ${p.detail ?? ''}${pointers ? ` — ${pointers}` : ''}`;
    if (reply.status !== 404 && !quiet) showProblem('Map', p);
    return false;
  }
  const blob = await reply.response.blob();
  if (state.mapUrl) URL.revokeObjectURL(state.mapUrl);
  state.mapUrl = URL.createObjectURL(blob);
  img.src = state.mapUrl;
  img.alt = `The Object Grasping Map (${$('map-term').selectedOptions[0]?.textContent ?? ''}) of ${$('map-of').value === 'pair' ? 'the ranked pair' : 'the evaluated arm'}${isSpatial(state.scenario) ? ', in three views' : ''}`;
  img.hidden = false;
  $('map-error').textContent = '';
  return true;
}

/**
 * The 3-D view of the last spatial evaluation: its candidates by their best
 * MAG (scaled over the values shown), the best candidate's contact frame,
 * and the selected ranking row's (the first at first) when the ranking is
 * of the same run.
 */
function showView3d() {
  const answer = state.evaluation;
  if (!isSpatialAnswer(answer)) return;
  const best = (c) => Math.max(...c.solutions.filter((s) => s.feasible).map((s) => s.mag));
  const values = answer.results.map((c) => (c.best_solution == null ? null : best(c)));
  const finite = values.filter((v) => v != null);
  const [lo, hi] = [Math.min(...finite), Math.max(...finite)];
  const points = answer.results.map((c, i) => ({ id: c.id, point: c.point, value: values[i] == null ? null : (hi > lo ? (values[i] - lo) / (hi - lo) : 1) }));
  const byId = new Map(answer.results.map((c) => [c.id, c]));
  const frames = [];
  if (answer.best) frames.push({ ...byId.get(answer.best.id), label: `${answer.best.id}: best for ${answer.manipulator}` });
  const top = state.rankRow;
  if (top && state.rankingOf === state.evaluationOf && top.ids.every((id) => byId.has(id))) {
    top.ids.forEach((id, k) => {
      const label = `pair of rank ${top.rank}, ${state.ranking.arms[k]}`;
      const same = frames.find((f) => f.id === id);
      if (same) same.label += `; ${label}`;
      else frames.push({ ...byId.get(id), label: `${id}: ${label}` });
    });
  }
  $('view3d-panel').hidden = false;
  const canvas = $('view3d');
  canvas.dataset.candidates = String(points.length);
  canvas.dataset.frames = frames.map((f) => f.id).join(' ');
  view3d(canvas, { box: state.evaluationOf?.object?.box?.size ?? null, points, frames });
  $('view3d-note').textContent = finite.length
    ? `${points.length} candidates, MAG ${num(lo)} (dark) to ${num(hi)} (yellow); frames: ${frames.map((f) => f.label).join('; ')}.`
    : `${points.length} candidates, none feasible.`;
}

/** A colour per joint, repeated past eight. */
const jointColour = (j) => JOINTS[j % JOINTS.length];

/**
 * A configuration's time series: `choice` is `{branch}` (planar) or
 * `{solution}` (spatial). Each joint's angle, rate and torque, drawn with
 * its limits dashed (a range's two ends, a rate's or torque's ±limit),
 * then power and the terms.
 */
async function showSeries(id, choice) {
  if (!state.scenario) return;
  const what = choice.solution !== undefined ? `solution ${choice.solution}` : `${choice.branch} branch`;
  $('series-title').textContent = `— candidate ${id}, ${what} (loading…)`;
  const reply = await call('POST', '/v1/evaluate', evaluateBody(state.scenario, { series: [{ id, ...choice }] }));
  if (!reply.ok) {
    $('series-title').textContent = '';
    showProblem('Time series', reply.problem);
    return;
  }
  const s = reply.data.series?.[0];
  const label = s?.branch && choice.solution !== undefined ? `${what} (branch ${s.branch})` : what;
  $('series-title').textContent = `— arm ${reply.data.manipulator}, candidate ${id}, ${label}`;
  if (!s) { $('series').textContent = 'No series in the answer.'; return; }
  const failed = s.feasible ? '' : `This configuration is infeasible: ${s.reason} at t = ${num(s.at, 3)} s.`;
  // An infeasible configuration's columns are absent (planar) or empty (spatial).
  if (!Array.isArray(s.t) || s.t.length === 0) {
    $('series').textContent = failed || 'The answer has no samples.';
    return;
  }
  const names = reply.data.joints ?? ['1', '2', '3'].map((j) => `joint ${j}`);
  const limits = s.limits ?? planarLimits(reply.data.manipulator, names.length);
  const joints = (rows, sym) => names.map((_, j) => ({ name: `${sym}${j + 1}`, color: jointColour(j), values: rows.map((r) => r[j]) }));
  // A limit as dashed lines in its joint's colour, named once in the legend.
  const bounds = (list, sym, ends) => {
    const lines = (list ?? []).flatMap((limit, j) => (limit == null ? [] : ends(limit).map((v) => (
      { name: `${sym}${j + 1} limit`, color: jointColour(j), dashed: true, legend: false, values: s.t.map(() => v) }))));
    return lines.length ? [...lines, { name: 'limits', color: '#777777', dashed: true, values: [] }] : [];
  };
  const chart = (title, series, yLabel, xLabel) => lineChart({ width: 480, height: 220, title, x: s.t, series, yLabel, xLabel });
  const caption = el('p', { class: 'joints' }, `${failed} Joints: ${names.map((n, j) => `${j + 1} ${n}`).join(', ')}.`.trim());
  $('series').replaceChildren(
    caption,
    chart('Joint angles', [...joints(s.q, 'q'), ...bounds(limits.position, 'q', (r) => r)], 'rad'),
    chart('Joint rates', [...joints(s.qdot, 'q̇'), ...bounds(limits.velocity, 'q̇', (v) => [v, -v])], 'rad/s'),
    chart('Joint torques', [...joints(s.tau, 'τ'), ...bounds(limits.torque, 'τ', (v) => [v, -v])], 'N m'),
    chart('Actuator power', [{ name: 'power', color: COLOURS.mag, values: s.power }], 'W'),
    chart('Terms along the task', ['c', 'd', 'r'].map((k) => ({ name: k.toUpperCase(), color: COLOURS[k], values: s[k] })), '[0, 1]', 't (s)'),
  );
}

/** A planar arm's motor limits from the scenario (its ranges are not drawn). */
function planarLimits(name, n) {
  const arm = (state.scenario.manipulators ?? []).find((m) => m?.name === name);
  const of = (field) => Array.from({ length: n }, (_, j) => (typeof arm?.links?.[j]?.[field] === 'number' ? arm.links[j][field] : null));
  return { position: [], velocity: of('velocity_limit'), torque: of('torque_limit') };
}

// ---- jobs: a pair ranking as a job, its progress from server-sent events

function showJob(view) {
  const { done, total, eta_seconds: eta, preparation } = view.progress;
  const bar = $('job-progress');
  const etaText = eta != null && view.status === 'running' ? `, about ${Math.ceil(eta)} s left` : '';
  let text = `${done} of ${total} configurations${etaText}`;
  if (preparation && !['succeeded', 'failed', 'cancelled'].includes(view.status)) {
    bar.max = Math.max(preparation.total, 1);
    bar.value = preparation.done;
    const how = state.jobSpatial
      ? "solving each arm's IK at each candidate and following its solutions, then settling which take part"
      : 'following each arm configuration along the task, then settling which take part';
    text = `preparing ${preparation.done} of ${preparation.total} steps (${how})`;
  } else {
    bar.max = Math.max(total, 1);
    bar.value = done;
  }
  bar.setAttribute('aria-label', preparation ? 'Job preparation' : 'Job progress');
  $('job-status').textContent = `Job ${view.id}: ${view.status}, ${text}${view.error ? ` — ${view.error}` : ''}`;
  $('job-cancel').disabled = ['succeeded', 'failed', 'cancelled'].includes(view.status);
}

async function submitJob() {
  const scenario = prepare();
  if (!scenario) return;
  const { arms, top } = pairsBody(scenario);
  state.jobSpatial = isSpatial(scenario);
  const reply = await call('POST', '/v1/jobs', { kind: 'pairs', scenario: withoutEndpointFields(scenario), arms, top });
  if (!reply.ok) {
    $('job-status').textContent = `The job was not accepted: ${reply.problem.title ?? ''} ${reply.problem.detail ?? ''}`;
    showProblem('Job', reply.problem, '/scenario');
    return;
  }
  state.job = reply.data.id;
  showJob(reply.data);
  state.events?.close();
  const events = followEvents(`/v1/jobs/${encodeURIComponent(state.job)}/events`, async (event, data) => {
    if (event === 'progress') {
      showJob(JSON.parse(data));
      return;
    }
    if (event !== 'end') return;
    events.close();
    const view = JSON.parse(data);
    showJob(view);
    if (view.status !== 'succeeded') return;
    const done = await call('GET', `/v1/jobs/${encodeURIComponent(view.id)}`);
    if (done.ok && done.data.result) {
      showWarnings(done.data.result.warnings, '/scenario');
      state.ranking = done.data.result;
      state.rankingOf = scenario;
      showRanking(done.data.result, done.data.page);
      showView3d();
      showPareto();
      // The job's ranking on the map: its scenario, the pair's map, or the
      // evaluated arm's when the pair's is refused (too many configurations
      // to draw at once, the size a job is for).
      $('map-of').value = 'pair';
      if (!(await showMap({ quiet: true }))) {
        const why = $('map-error').textContent.replace(/^No map: /, '');
        $('map-of').value = 'arm';
        if (await showMap()) $('map-error').textContent = `The pair's map was refused (${why}); this is the evaluated arm's map of the job's scenario.`;
      }
    }
  }, (why) => { $('job-status').textContent += ` (${why})`; });
  state.events = events;
}

async function cancelJob() {
  if (!state.job) return;
  const reply = await call('POST', `/v1/jobs/${encodeURIComponent(state.job)}/cancel`);
  if (reply.ok) {
    state.events?.close();
    showJob(reply.data);
  } else {
    $('job-status').textContent += ` — cancel: ${reply.problem.detail ?? reply.problem.title}`;
  }
}

// ---- wiring ---------------------------------------------------------------

async function loadExample() {
  const reply = await call('GET', '/examples/paper.json');
  if (reply.ok) setScenario(JSON.stringify(reply.data, null, 2));
  else $('editor-status').textContent = `Cannot load the example: ${reply.problem.detail ?? reply.status}`;
}

/** The two-UR5 example, its `urdf_file` fetched from beside it. */
async function loadSpatialExample() {
  const reply = await call('GET', '/examples/ur5-pair.json');
  if (!reply.ok) {
    $('editor-status').textContent = `Cannot load the example: ${reply.problem.detail ?? reply.status}`;
    return;
  }
  setScenario(JSON.stringify(reply.data, null, 2));
  const files = [...new Set((reply.data.manipulators ?? []).map((m) => m.urdf_file).filter(Boolean))];
  for (const path of files) {
    const response = await fetchWithKey(`/examples/${path}`, { headers: { accept: 'application/xml' } });
    if (!response.ok) {
      $('urdf-status').textContent = `Cannot load ${path}: ${response.status}`;
      return;
    }
    const scenario = readScenario();
    const arms = (scenario?.manipulators ?? []).flatMap((m, i) => (m.urdf_file === path ? [i] : []));
    useUrdf(arms, fileName(path), await response.text());
  }
}

async function busy(button, work) {
  const buttons = document.querySelectorAll('.actions button');
  for (const b of buttons) b.disabled = true;
  document.body.classList.add('busy');
  try { await work(); } finally {
    for (const b of buttons) b.disabled = false;
    document.body.classList.remove('busy');
  }
}

$('load-example').addEventListener('click', loadExample);
$('load-spatial').addEventListener('click', loadSpatialExample);
$('urdf-files').addEventListener('change', async (e) => {
  const files = [...(e.target.files ?? [])];
  if (files.length) await useUrdfFiles(files);
});
$('upload').addEventListener('change', async (e) => {
  const file = e.target.files?.[0];
  if (file) setScenario(await file.text());
});
$('editor').addEventListener('change', () => {
  const scenario = readScenario();
  if (scenario) fillForm(scenario);
});
$('run').addEventListener('click', () => busy($('run'), async () => {
  const scenario = prepare();
  if (scenario) await Promise.all([runEvaluate(scenario), runPairs(scenario)]);
}));
$('run-evaluate').addEventListener('click', () => busy($('run-evaluate'), async () => {
  const scenario = prepare();
  if (scenario) await runEvaluate(scenario);
}));
$('run-pairs').addEventListener('click', () => busy($('run-pairs'), async () => {
  const scenario = prepare();
  if (scenario) await runPairs(scenario);
}));
$('map-term').addEventListener('change', showMap);
$('map-branch').addEventListener('change', showMap);
$('map-of').addEventListener('change', showMap);
$('expand-all').addEventListener('click', () => {
  const open = $('expand-all').getAttribute('aria-expanded') !== 'true';
  for (const body of $('evaluation').tBodies) fold(body, open);
  $('expand-all').setAttribute('aria-expanded', String(open));
  $('expand-all').textContent = open ? 'Fold the solutions' : 'Show every solution';
});
$('job-submit').addEventListener('click', submitJob);
$('job-cancel').addEventListener('click', cancelJob);
showKeyState();
document.body.dataset.ready = 'true';
