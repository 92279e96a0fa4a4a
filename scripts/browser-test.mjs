// Browser test of the web page: headless Chromium (Debian's, driven by
// playwright-core; no browser is downloaded) opens the page served by a
// running graspmap, runs the paper's example, and checks that the map, the
// ranking, the chart, a time series and a job's progress appear, that an API
// error is shown beside its field and a warning at its line, that a spatial
// scenario's arms take a URDF file through the file input, that the two-UR5
// scenario is shown end to end (the candidates' solutions, the ranking, the
// map's three views, a solution's time series against its limits, a job with
// its IK phase; each checked against the answers this test fetches itself),
// and that the page made no request outside loopback.
//
// usage: PLAYWRIGHT_DIR=DIR node scripts/browser-test.mjs BASE_URL [SCREENSHOT.png]
//   DIR holds node_modules/playwright-core (npm install --prefix DIR playwright-core@1)

import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

const [base, screenshot] = process.argv.slice(2);
if (!base || !process.env.PLAYWRIGHT_DIR) {
  console.error('usage: PLAYWRIGHT_DIR=DIR node scripts/browser-test.mjs BASE_URL [SCREENSHOT.png]');
  process.exit(2);
}
const { chromium } = createRequire(join(process.env.PLAYWRIGHT_DIR, 'package.json'))('playwright-core');

const LOOPBACK = new Set(['127.0.0.1', 'localhost', '[::1]']);
const TIMEOUT = 60_000;

/** The host a request goes to; blob: URLs carry their origin inside. */
function hostOf(url) {
  const u = new URL(url);
  if (u.protocol === 'blob:') return new URL(u.pathname).hostname;
  if (u.protocol === 'data:') return 'localhost';
  return u.hostname;
}

function check(condition, message) {
  if (!condition) throw new Error(`check failed: ${message}`);
  console.log(`ok: ${message}`);
}

/** JSON with object keys sorted: equal values give equal strings. */
function canonical(value) {
  const sort = (v) => (Array.isArray(v) ? v.map(sort) : v && typeof v === 'object'
    ? Object.fromEntries(Object.keys(v).sort().map((k) => [k, sort(v[k])])) : v);
  return JSON.stringify(sort(value));
}

/** `value` without the fields `names`. */
const withoutFields = (value, names) => Object.fromEntries(Object.entries(value).filter(([k]) => !names.includes(k)));

/** The (x, y) points of an SVG path made of M and L commands. */
const points = (d) => [...(d ?? '').matchAll(/[ML](-?[\d.]+),(-?[\d.]+)/g)].map((m) => [+m[1], +m[2]]);

/** The least-squares line y = a + b·v through [v, y] pairs. */
function line(pairs) {
  const n = pairs.length;
  const mv = pairs.reduce((s, [v]) => s + v, 0) / n;
  const my = pairs.reduce((s, [, y]) => s + y, 0) / n;
  const b = pairs.reduce((s, [v, y]) => s + (v - mv) * (y - my), 0) / pairs.reduce((s, [v]) => s + (v - mv) ** 2, 0);
  return { a: my - b * mv, b };
}

const profile = mkdtempSync(join(tmpdir(), 'graspmap-chromium-'));
const requests = [];
const problems = [];
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--no-first-run'],
  viewport: { width: 1440, height: 1000 },
});
try {
  const page = context.pages()[0] ?? await context.newPage();
  page.setDefaultTimeout(TIMEOUT);
  page.on('request', (r) => requests.push(r.url()));
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => {
    // One exception: Chromium's DOMParser answers XML that is not
    // well-formed with a <parsererror> element carrying a style attribute,
    // which the CSP blocks in the parsed (never shown) document; reported
    // at the parseFromString line of urdf.js.
    const parserError = /Applying inline style/.test(m.text()) && m.location().url.endsWith('/urdf.js');
    if (m.type() === 'error' && /Content Security Policy|Refused to/i.test(m.text()) && !parserError) problems.push(`console: ${m.text()}`);
  });

  /** POSTs `body` to the service (not through the page): its JSON, or with `raw` {status, body}. */
  const post = async (path, body, raw = false) => {
    const r = await fetch(new URL(path, base), { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
    const json = await r.json();
    if (raw) return { status: r.status, body: json };
    if (!r.ok) throw new Error(`${path} answered ${r.status}: ${JSON.stringify(json)}`);
    return json;
  };
  /** A spatial map's views (parsed by the browser's DOMParser): id, candidates' ids and fills, best rings, segments. */
  const viewsOf = (text) => page.evaluate((svgText) => {
    const doc = new DOMParser().parseFromString(svgText, 'image/svg+xml');
    return [...doc.querySelectorAll('g.view')].map((g) => ({
      id: g.id,
      candidates: [...g.querySelectorAll('circle.candidate')].map((c) => c.getAttribute('data-id')),
      fills: Object.fromEntries([...g.querySelectorAll('circle.candidate')].map((c) => [c.getAttribute('data-id'), c.getAttribute('fill')])),
      best: [...g.querySelectorAll('circle.best')].map((c) => c.getAttribute('data-id')),
      segments: g.querySelectorAll('line.segment').length,
    }));
  }, text);

  const answer = await page.goto(base);
  check(answer.ok(), `GET / answers ${answer.status()}`);
  check(/default-src 'none'/.test(answer.headers()['content-security-policy'] ?? ''), 'the page has a restrictive CSP');
  await page.waitForSelector('body[data-ready="true"]');

  // The paper's example: evaluation, ranking, map and chart.
  await page.click('#load-example');
  await page.waitForFunction(() => document.getElementById('editor').value.includes('manipulators'));
  check(await page.inputValue('#samples') === '101', "the form shows the example's samples");
  await page.click('#run');
  await page.waitForSelector('#ranking tbody tr');
  const ranking = await page.$$eval('#ranking tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  check(ranking.length === 20, `the ranking shows 20 rows (${ranking.length})`);
  const aligned = await page.$$eval('#ranking', ([t]) => [...t.tHead.rows[0].cells]
    .map((th, i) => [th.textContent, getComputedStyle(th).textAlign, getComputedStyle(t.tBodies[0].rows[0].cells[i]).textAlign]));
  check(aligned.every(([, head, cell]) => head === cell), `the ranking's headers line up with their columns (${aligned.map((a) => a.join(' ')).join(', ')})`);
  check(await page.$eval('link[rel="icon"]', (l) => l.href.endsWith('/favicon.svg')), 'the page names its favicon');
  check(ranking[0][0] === '1' && /^\d+ \+ \d+$/.test(ranking[0][1]), `the ranking's first row is rank 1 of a pair (${ranking[0].join(' | ')})`);
  await page.waitForSelector('#evaluation tbody tr');
  check(await page.$$eval('#evaluation tbody tr', (r) => r.length) === 16, 'the evaluation shows the 16 candidates');
  await page.waitForSelector('#chart svg path.series');
  const chart = await page.$$eval('#chart svg', (svgs) => svgs.map((s) => s.querySelectorAll('circle.marker').length));
  check(chart.length === 4 && chart.every((n) => n === 32), `the chart shows C, D, R and MAG for 16 candidates × 2 branches (${chart})`);
  check(await page.$$eval('#pareto tbody tr', (r) => r.length) > 0, 'the Pareto front is listed');
  check(await page.$$eval('#pareto-plot circle.front', (c) => c.length) > 0, 'the Pareto front is plotted');
  await page.waitForFunction(() => {
    const img = document.getElementById('map');
    return (!img.hidden && img.complete && img.naturalWidth > 0) || document.getElementById('map-error').textContent.startsWith('No map');
  });
  const map = await page.$eval('#map', (img) => ({ hidden: img.hidden, width: img.naturalWidth, src: img.src, error: document.getElementById('map-error').textContent }));
  if (/\(404\) No route answers POST \/v1\/map/.test(map.error)) {
    // Until POST /v1/map is routed, the page must say so in place of the map.
    check(map.hidden, `the page degrades without POST /v1/map (${map.error})`);
    console.log('NOTE: POST /v1/map is not served yet; the map itself was not checked');
  } else {
    check(!map.hidden && map.width > 0 && map.src.startsWith('blob:'), `the map is shown (${map.width} px wide${map.error ? `; ${map.error}` : ''})`);
    await page.selectOption('#map-term', 'r');
    await page.waitForFunction((before) => {
      const img = document.getElementById('map');
      return img.src !== before && img.complete && img.naturalWidth > 0;
    }, map.src);
    check(true, 'the map is redrawn for another term');
  }

  // A configuration's time series.
  await page.click('#evaluation td.pick[data-id="6"][data-branch="negative"]');
  await page.waitForFunction(() => document.querySelectorAll('#series svg').length === 5);
  check(await page.$$eval('#series svg path.series', (p) => p.filter((e) => e.getAttribute('d').length > 100).length) >= 8,
    'the time series of candidate 6 (negative) is plotted');

  // A job: progress from its server-sent events, then its ranking.
  await page.click('#job-submit');
  await page.waitForFunction(() => /: (succeeded|failed|cancelled),/.test(document.getElementById('job-status').textContent));
  const job = await page.$eval('#job-progress', (p) => ({ value: p.value, max: p.max, text: document.getElementById('job-status').textContent }));
  check(/succeeded/.test(job.text) && job.value === job.max && job.max === 960, `the job ran to the end (${job.text})`);
  check(await page.isDisabled('#job-cancel'), 'cancel is disabled once the job ended');

  if (screenshot) {
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: screenshot, fullPage: true });
    console.log(`screenshot: ${screenshot}`);
  }

  // An API error beside the field it names, and in the list under the editor.
  await page.fill('#samples', '1');
  await page.click('#run-evaluate');
  await page.waitForSelector('#errors li.field[data-pointer="/trajectory/samples"]');
  check(await page.$eval('#samples', (i) => i.classList.contains('has-error') && i.nextElementSibling?.classList.contains('field-error')),
    'the samples error is shown beside the samples field');
  const selected = await page.$eval('#editor', (t) => t.value.slice(t.selectionStart, t.selectionEnd));
  check(/"samples":\s*1/.test(selected), `the editor highlights the JSON path (${JSON.stringify(selected)})`);

  // Motor limits from the form: a shoulder rate limit fails some
  // candidates, and a feasible one's rates are drawn against the limit.
  await page.fill('#samples', '101');
  await page.fill('#motor-limits input[data-arm="0"][data-link="0"][data-limit="velocity_limit"]', '0.6');
  await page.fill('#motor-limits input[data-arm="0"][data-link="1"][data-limit="torque_limit"]', '65');
  await page.click('#run-evaluate');
  await page.waitForFunction(() => /velocity_limit/.test(document.getElementById('evaluation').textContent));
  check(/"velocity_limit": 0\.6/.test(await page.inputValue('#editor')), 'the form wrote the rate limit into the JSON');
  const peaks = await page.$$eval('#evaluation td.peak', (cells) => cells.map((c) => c.textContent));
  check(peaks.some((p) => /^0\.\d{3}$/.test(p)), `the candidate table shows the peak ratios (${peaks.join(' ')})`);
  await page.click('#evaluation td.pick[data-id="6"][data-branch="negative"]');
  await page.waitForFunction(() => document.querySelectorAll('#series svg path.series.dashed').length >= 2);
  check(true, 'the time series draws the limits as dashed lines');

  // A warning beside its field: degrees written as radians are answered,
  // with the angle's warning listed under the editor at its line.
  check(await page.$$eval('#warnings li', (l) => l.length) === 0, "the paper's example has no warnings");
  await page.evaluate(() => {
    const editor = document.getElementById('editor');
    const scenario = JSON.parse(editor.value);
    scenario.trajectory.psi = { constant: 90 };
    editor.value = JSON.stringify(scenario, null, 2);
  });
  await page.click('#run-evaluate');
  const warned = '#warnings li.field[data-pointer="/trajectory/psi/constant"]';
  await page.waitForSelector(warned);
  const warning = await page.textContent(warned);
  check(/90 rad/.test(warning) && /\(line \d+\)/.test(warning), `the angle's warning is listed with its line (${warning})`);
  check(await page.$$eval('#errors li', (l) => l.length) === 0, 'a warning is not an error: the evaluation is shown');
  await page.click(warned);
  const value = await page.$eval('#editor', (t) => t.value.slice(t.selectionStart, t.selectionEnd));
  check(/"constant":\s*90/.test(value), `the editor highlights the warned value (${JSON.stringify(value)})`);

  // A large job (a dense grid of candidates), cancelled while it runs.
  await page.evaluate(() => {
    const editor = document.getElementById('editor');
    const scenario = JSON.parse(editor.value);
    scenario.candidates = { grid: { spacing: 0.005 } };
    editor.value = JSON.stringify(scenario, null, 2);
  });
  await page.click('#job-submit');
  await page.waitForFunction(() => /: (queued|running),/.test(document.getElementById('job-status').textContent));
  await page.click('#job-cancel');
  await page.waitForFunction(() => /: (cancelled|succeeded|failed),/.test(document.getElementById('job-status').textContent));
  const cancelled = await page.textContent('#job-status');
  check(/: cancelled,/.test(cancelled), `the large job is cancelled (${cancelled})`);

  // A spatial scenario: the two UR5 arms uploaded as JSON, their URDF
  // picked through the file input; base and tip links chosen from the file.
  const URDF = resolve('examples/urdf/ur5.urdf');
  const urdfText = readFileSync(URDF, 'utf8');
  const urdfLinks = [...urdfText.matchAll(/<link name="([^"]+)"/g)].map((m) => m[1]);
  await page.setInputFiles('#upload', resolve('examples/ur5-pair.json'));
  await page.waitForFunction(() => document.getElementById('editor').value.includes('"urdf_file": "urdf/ur5.urdf"'));
  check(await page.isVisible('#spatial-arms'), 'a spatial scenario shows its URDF arms');
  check((await page.$$eval('#urdf-arms .urdf-what', (c) => c.map((x) => x.textContent))).every((t) => t === 'pick ur5.urdf'),
    'each arm asks for the file its urdf_file names');
  await page.setInputFiles('#urdf-files', URDF);
  await page.waitForFunction(() => !document.getElementById('editor').value.includes('"urdf_file":'));
  const filled = JSON.parse(await page.inputValue('#editor'));
  check(filled.manipulators.length === 2 && filled.manipulators.every((m) => m.urdf === urdfText && m.base_link === 'base_link' && m.tip_link === 'tool0'),
    'the one URDF file fills both arms\' urdf, their base and tip links kept');
  const links = await page.$$eval('#urdf-arms select', (s) => s.map((x) => [x.dataset.urdfField, x.value, [...x.options].map((o) => o.value)]));
  const bases = links.filter(([f]) => f === 'base_link');
  const tipLists = links.filter(([f]) => f === 'tip_link');
  check(bases.length === 2 && bases.every(([, , o]) => o.join() === urdfLinks.join()), `the base link is chosen among the file's ${urdfLinks.length} links`);
  // Below base_link: every link but base_link itself and world, its parent.
  const belowBase = urdfLinks.filter((l) => l !== 'base_link' && l !== 'world').sort().join();
  check(tipLists.every(([, v, o]) => v === 'tool0' && [...o].sort().join() === belowBase), `the tip link is chosen among the links below the base (${tipLists[0][2].join(' ')})`);
  await page.selectOption('#urdf-arms select[data-arm="0"][data-urdf-field="tip_link"]', 'wrist_3_link');
  await page.click('#run-evaluate');
  await page.waitForFunction(() => /"tip_link": "wrist_3_link"/.test(document.getElementById('editor').value));
  check(JSON.parse(await page.inputValue('#editor')).manipulators.map((m) => m.tip_link).join() === 'wrist_3_link,tool0', 'a tip link chosen in the form is written into the JSON');
  await page.selectOption('#urdf-arms select[data-arm="0"][data-urdf-field="tip_link"]', 'tool0');
  await page.setInputFiles('#urdf-files', { name: 'broken.urdf', mimeType: 'application/xml', buffer: Buffer.from('<robot name="x"><link name="a"></robot>') });
  await page.waitForFunction(() => /broken\.urdf: not well-formed XML/.test(document.getElementById('urdf-status').textContent));
  check(true, 'a URDF file that is not XML is refused in the page, the arms unchanged');

  // ---- A spatial scenario end to end: the two UR5 arms (their URDF read
  // through the file input above), evaluated and ranked; every check is
  // against the service's answers fetched here, with a request built here.
  const spatial = JSON.parse(readFileSync('examples/ur5-pair.json', 'utf8'));
  for (const m of spatial.manipulators) {
    m.urdf = urdfText;
    delete m.urdf_file;
  }
  // The maps the page is given from here on, tapped on their way (the
  // browser keeps no body of an answer the page reads as a blob).
  const mapWaiters = [];
  await page.route('**/v1/map', async (route) => {
    const response = await route.fetch();
    const body = await response.body();
    const headers = withoutFields(response.headers(), ['content-encoding', 'content-length']);
    const entry = { request: route.request().postDataJSON(), status: response.status(), type: headers['content-type'] ?? '', text: body.toString('utf8') };
    for (const w of mapWaiters.filter((x) => x.match(entry))) {
      mapWaiters.splice(mapWaiters.indexOf(w), 1);
      w.resolve(entry);
    }
    await route.fulfill({ status: response.status(), headers, body });
  });
  const nextMap = (match) => new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no such map was asked for')), 240_000);
    mapWaiters.push({ match, resolve: (entry) => { clearTimeout(timer); resolve(entry); } });
  });
  // The map this run asks for: MAG, of the evaluated arm (the steps above left R and the pair's chosen).
  await page.selectOption('#map-term', 'mag');
  await page.selectOption('#map-of', 'arm');
  const mapAnswer = nextMap((m) => canonical(withoutFields(m.request, ['manipulator', 'term'])) === canonical(spatial));
  await page.click('#run');
  await page.waitForFunction(() => /Arm left: \d+ candidates/.test(document.getElementById('summary').textContent)
    && /Arms left and right/.test(document.getElementById('ranking-summary').textContent));
  check(canonical(JSON.parse(await page.inputValue('#editor'))) === canonical(spatial), 'the page ran the scenario this test built (the URDF inline, both tips tool0)');
  const evaluation = await post('/v1/evaluate', { ...spatial, manipulator: 'left' });
  const pairs = await post('/v1/pairs', { ...spatial, arms: ['left', 'right'], top: 20 });
  const solutions = evaluation.results.reduce((n, c) => n + c.solutions.length, 0);

  // The candidate table: a body per candidate, its best solution first, the
  // others folded; point, rpy, q0, the terms or the reason as answered.
  const table = await page.$$eval('#evaluation tbody', (bodies) => bodies.map((b) => ({
    id: b.dataset.id,
    rows: [...b.rows].map((r) => ({ hidden: r.hidden, best: r.classList.contains('best'), solution: r.dataset.solution, cells: [...r.cells].map((c) => c.textContent) })),
  })));
  check(table.length === evaluation.results.length && table.every((b, i) => b.id === evaluation.results[i].id),
    `the table has a body per candidate, in order (${table.length} of ${evaluation.results.length})`);
  const fixed = (v, d) => v.map((x) => x.toFixed(d)).join(', ');
  const wrong = [];
  evaluation.results.forEach((c, i) => {
    const rows = table[i].rows;
    if (c.solutions.length === 0) {
      if (rows.length !== 1 || !rows[0].cells.join(' ').includes(c.reason ?? 'no solution')) wrong.push(`${c.id}: no solution`);
      return;
    }
    const lead = c.solutions.find((s) => s.solution === c.best_solution) ?? c.solutions[0];
    if (rows.length !== c.solutions.length || rows[0].solution !== String(lead.solution)) wrong.push(`${c.id}: rows or lead`);
    if (rows[0].cells[2] !== fixed(c.point, 3) || rows[0].cells[3] !== fixed(c.rpy, 3)) wrong.push(`${c.id}: point or rpy`);
    for (const s of c.solutions) {
      const row = rows.find((r) => r.solution === String(s.solution));
      const text = row?.cells ?? [];
      const terms = s.feasible ? text[7] === s.mag.toFixed(4) && text[8] === s.c.toFixed(4) && text[10] === s.r.toFixed(4)
        : text[7]?.includes(`${s.reason} at t = ${s.at.toFixed(3)}`);
      if (!row || text[5] !== s.branch || text[6] !== fixed(s.q0, 3) || !terms) wrong.push(`${c.id}/${s.solution}`);
      if (row && row.hidden !== (s !== lead)) wrong.push(`${c.id}/${s.solution} folded`);
      const best = evaluation.best?.id === c.id && evaluation.best.solution === s.solution;
      if (row && row.best !== best) wrong.push(`${c.id}/${s.solution} best`);
    }
  });
  check(wrong.length === 0, `each candidate's solutions show their number, branch, q0 (6 joints), terms or reason, the best marked${wrong.length ? `: ${wrong.slice(0, 5).join(', ')}` : ''}`);
  const visible = () => page.$$eval('#evaluation tbody tr', (r) => r.filter((x) => !x.hidden).length);
  check(await visible() === evaluation.results.length, `folded, the table shows one row per candidate (${evaluation.results.length})`);
  const folded = evaluation.results.find((c) => c.solutions.length > 1);
  await page.focus(`#evaluation tbody[data-id="${folded.id}"] button.fold`);
  await page.keyboard.press('Enter');
  check(await visible() === evaluation.results.length + folded.solutions.length - 1, `Enter on candidate ${folded.id}'s fold shows its ${folded.solutions.length} solutions`);
  await page.click('#expand-all');
  const none = evaluation.results.filter((c) => c.solutions.length === 0).length;
  check(await visible() === solutions + none, `"Show every solution" lists all ${solutions} solutions (and a row for each of the ${none} candidates without one)`);

  // The ranking: pairs of two arms, each arm's solution and branch.
  const rankRows = await page.$$eval('#ranking tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const rankHead = await page.$$eval('#ranking thead th', (h) => h.map((x) => x.textContent));
  check(rankHead.slice(0, 4).join() === 'rank,ids,solutions,branches', `the ranking names each arm's solutions (${rankHead.join(', ')})`);
  check(pairs.ranking.length === 20 && rankRows.length === pairs.ranking.length && pairs.ranking.every((row, i) => row.ids.length === 2
    && rankRows[i].slice(0, 5).join('|') === [row.rank, row.ids.join(' + '), row.solutions.join(' + '), row.branches.join(' + '), row.mag.toFixed(4)].join('|')),
  `the ranking shows the ${pairs.ranking.length} best pairs as answered (first: ${rankRows[0]?.slice(0, 5).join(' | ')})`);

  // The 3-D view: every candidate, the best candidate's and the top pair's frames, turned by the keyboard.
  check(await page.isVisible('#view3d'), 'a spatial evaluation shows the 3-D view');
  const drawn = await page.$eval('#view3d', (c) => ({ candidates: c.dataset.candidates, frames: c.dataset.frames }));
  check(drawn.candidates === String(evaluation.results.length) && drawn.frames === [...new Set([evaluation.best.id, ...pairs.ranking[0].ids])].join(' '),
    `the 3-D view draws the ${drawn.candidates} candidates and the frames of the best (${evaluation.best.id}) and the top pair (${pairs.ranking[0].ids.join(' + ')})`);
  const picture = () => page.$eval('#view3d', (c) => c.toDataURL());
  const before = await picture();
  const inked = await page.$eval('#view3d', (c) => {
    const { data } = c.getContext('2d').getImageData(0, 0, c.width, c.height);
    let n = 0;
    for (let i = 3; i < data.length; i += 4) if (data[i] > 0) n++;
    return n / (c.width * c.height);
  });
  await page.focus('#view3d');
  await page.keyboard.press('ArrowLeft');
  check(inked > 0.005 && await picture() !== before, `the 3-D view is drawn (${(100 * inked).toFixed(1)} % of its pixels) and turns with the arrow keys`);
  // A ranking row chosen with the keyboard: its pair's frames.
  const other = pairs.ranking.findIndex((row) => row.ids.join() !== pairs.ranking[0].ids.join());
  const chosen = pairs.ranking[other];
  await page.focus(`#ranking tbody tr:nth-child(${other + 1})`);
  await page.keyboard.press('Enter');
  check(other > 0 && await page.$eval('#view3d', (c) => c.dataset.frames) === [...new Set([evaluation.best.id, ...chosen.ids])].join(' ')
    && await page.$$eval('#ranking tbody tr.selected', (r) => r.map((x) => x.cells[0].textContent).join()) === String(chosen.rank),
  `Enter on the ranking's row ${chosen.rank} shows its pair (${chosen.ids.join(' + ')}) in the 3-D view`);

  // The map: three views, a marker for every candidate in each, the best ringed.
  check(await page.isHidden('#map-branch-choice'), 'a spatial map offers no planar branch');
  const shownMap = await mapAnswer;
  check(shownMap.status === 200 && /image\/svg\+xml/.test(shownMap.type), `the map is answered as SVG (${shownMap.status})`);
  const views = await viewsOf(shownMap.text);
  const ids = evaluation.results.map((c) => c.id).sort().join();
  check(views.map((v) => v.id).join() === 'view-top,view-front,view-side', `the map has its three views (${views.map((v) => v.id).join(', ')})`);
  check(shownMap.request.manipulator === 'left' && shownMap.request.arms === undefined && shownMap.request.term === 'mag', "the map is of the evaluated arm's MAG");
  check(views.every((v) => v.candidates.sort().join() === ids), `each view marks all ${evaluation.results.length} candidates`);
  check(views.every((v) => v.best.join() === evaluation.best.id), `each view rings the best candidate (${evaluation.best.id})`);
  const open = evaluation.results.filter((c) => c.best_solution === null).map((c) => c.id);
  check(open.length > 0 && views.every((v) => evaluation.results.every((c) => (v.fills[c.id] === 'white') === open.includes(c.id))),
    `each view leaves open exactly the ${open.length} candidates without a feasible solution, the others coloured`);
  await page.waitForFunction(() => { const img = document.getElementById('map'); return !img.hidden && img.complete && img.naturalWidth > 0; });
  const mapSrc = await page.$eval('#map', (img) => img.src);
  check(mapSrc.startsWith('blob:') && await page.textContent('#map-error') === '', 'the spatial map is shown');
  const redrawn = nextMap(() => true);
  await page.selectOption('#map-term', 'd');
  const dMap = await redrawn;
  check(dMap.request.term === 'd' && dMap.request.branch === undefined, 'the map is asked again for D (no planar branch)');
  await page.waitForFunction((before) => { const img = document.getElementById('map'); return img.src !== before && img.complete && img.naturalWidth > 0; }, mapSrc);
  check((await viewsOf(dMap.text)).length === 3, 'the map is redrawn for D in three views');

  // The time series of the best solution: every joint's angle, rate and
  // torque drawn from the answer, the limits dashed at their values.
  const seriesAnswer = await post('/v1/evaluate', { ...spatial, manipulator: 'left', series: [{ id: evaluation.best.id, solution: evaluation.best.solution }] }, true);
  await page.click(`#evaluation td.pick[data-id="${evaluation.best.id}"][data-solution="${evaluation.best.solution}"]`);
  check(seriesAnswer.status === 200, `the spatial series is answered (${seriesAnswer.status})`);
  const s = seriesAnswer.body.series[0];
  await page.waitForFunction((title) => document.getElementById('series-title').textContent.startsWith(title)
    && !/loading/.test(document.getElementById('series-title').textContent), `— arm left, candidate ${evaluation.best.id}, solution ${evaluation.best.solution} `);
  check(await page.$$eval('#series svg', (svgs) => svgs.length) === 5, 'the series is drawn in five charts');
  check(s.feasible && s.solution === evaluation.best.solution && s.q.length === s.t.length, `the series of candidate ${evaluation.best.id}, solution ${s.solution} is answered with ${s.t.length} samples`);
  const charts = await page.$$eval('#series svg', (svgs) => svgs.map((g) => [...g.querySelectorAll('path.series')]
    .map((p) => ({ name: p.dataset.series, dashed: p.classList.contains('dashed'), d: p.getAttribute('d') }))));
  const n = seriesAnswer.body.joints.length;
  const cases = [['angles', 0, 'q', s.q, s.limits.position, (l) => l], ['rates', 1, 'q̇', s.qdot, s.limits.velocity, (l) => [l, -l]],
    ['torques', 2, 'τ', s.tau, s.limits.torque, (l) => [l, -l]]];
  for (const [what, at, sym, rows, limits, ends] of cases) {
    const paths = charts[at];
    const curves = Array.from({ length: n }, (_, j) => paths.find((p) => p.name === `${sym}${j + 1}` && !p.dashed));
    const bounds = limits.flatMap((l, j) => (l == null ? [] : ends(l).map((v) => [j, v])));
    const lines = paths.filter((p) => p.dashed && p.name.endsWith(' limit'));
    // y = a + b·value must hold for every drawn point of every curve and limit line (one scale).
    const pairs = [...curves.flatMap((c, j) => points(c?.d).map(([, y], i) => [rows[i]?.[j], y])),
      ...lines.flatMap((l, k) => points(l.d).map(([, y]) => [bounds[k]?.[1], y]))];
    const fit = line(pairs);
    const worst = Math.max(...pairs.map(([v, y]) => Math.abs(fit.a + fit.b * v - y)));
    check(curves.every((c) => c && points(c.d).length === s.t.length) && bounds.length > 0 && lines.length === bounds.length
      && lines.every((l, k) => l.name === `${sym}${bounds[k][0] + 1} limit`) && fit.b < 0 && worst < 0.2,
    `joint ${what}: ${n} joints × ${s.t.length} samples and ${bounds.length} limit lines drawn at the answered values (worst ${worst.toFixed(3)} px)`);
  }
  // An infeasible solution's series: its reason and time, as answered.
  const failing = evaluation.results.flatMap((c) => c.solutions.filter((x) => !x.feasible).map((x) => [c.id, x]))[0];
  const failed = (await post('/v1/evaluate', { ...spatial, manipulator: 'left', series: [{ id: failing[0], solution: failing[1].solution }] })).series[0];
  await page.click(`#evaluation td.pick[data-id="${failing[0]}"][data-solution="${failing[1].solution}"]`);
  await page.waitForFunction((text) => document.getElementById('series').textContent === text,
    `This configuration is infeasible: ${failed.reason} at t = ${failed.at.toFixed(3)} s.`);
  check(!failed.feasible && failed.t.length === 0, `an infeasible solution's series (${failing[0]}, solution ${failing[1].solution}) says why and when: ${failed.reason} at ${failed.at} s`);

  // Jobs. Each is run from the editor's scenario; what the page showed of
  // its status is recorded, then checked against the job fetched here.
  await page.selectOption('#map-term', 'mag');
  await page.evaluate(() => {
    window.jobTexts = [];
    new MutationObserver(() => window.jobTexts.push(document.getElementById('job-status').textContent))
      .observe(document.getElementById('job-status'), { childList: true, characterData: true, subtree: true });
  });
  const runJob = async (scenario) => {
    await page.evaluate((text) => { document.getElementById('editor').value = text; window.jobTexts = []; }, JSON.stringify(scenario, null, 2));
    await page.fill('#samples', String(scenario.trajectory.samples));
    const before = /Job ([0-9a-f-]+):/.exec(await page.textContent('#job-status'))?.[1];
    await page.click('#job-submit');
    await page.waitForFunction((old) => {
      const text = document.getElementById('job-status').textContent;
      return /: (succeeded|failed|cancelled),/.test(text) && /Job ([0-9a-f-]+):/.exec(text)?.[1] !== old;
    }, before, { timeout: 240_000 });
    const id = /Job ([0-9a-f-]+):/.exec(await page.textContent('#job-status'))[1];
    const view = await (await fetch(new URL(`/v1/jobs/${id}`, base))).json();
    const bar = await page.$eval('#job-progress', (p) => [p.value, p.max]);
    check(view.status === 'succeeded' && bar[0] === view.progress.total && bar[1] === view.progress.total && view.progress.done === view.progress.total,
      `the spatial job ran to the end (${bar[0]} of ${view.progress.total} configurations)`);
    await page.waitForFunction((n) => document.querySelectorAll('#ranking tbody tr').length === n
      && /Arms left and right: \d+ of \d+ configurations feasible; the best \d+ \(rows/.test(document.getElementById('ranking-summary').textContent), view.result.ranking.length);
    const rows = await page.$$eval('#ranking tbody tr', (r) => r.map((x) => [...x.cells].slice(0, 5).map((c) => c.textContent).join('|')));
    check(view.result.ranking.length > 0 && view.result.ranking.every((row, i) => rows[i] === [row.rank, row.ids.join(' + '), row.solutions.join(' + '), row.branches.join(' + '), row.mag.toFixed(4)].join('|')),
      `the job's ranking is shown as its result answers (${rows[0]})`);
    return { view, texts: await page.evaluate(() => window.jobTexts) };
  };

  // The example as a job: its ranking, and the pair's map with the best pairs.
  const pairMap = nextMap((m) => m.request.arms !== undefined);
  const small = await runJob(spatial);
  const pairDrawn = await pairMap;
  check(canonical(withoutFields(pairDrawn.request, ['arms', 'top', 'term'])) === canonical(spatial) && pairDrawn.request.arms.join() === 'left,right'
    && await page.inputValue('#map-of') === 'pair', "the job's result is drawn as the pair's map of its scenario and arms");
  const pairViews = await viewsOf(pairDrawn.text);
  const firstPair = small.view.result.ranking[0].ids;
  check(pairDrawn.status === 200 && pairViews.length === 3 && pairViews.every((v) => v.candidates.length === evaluation.results.length
    && v.segments === small.view.result.ranking.length && v.best.sort().join() === [...firstPair].sort().join()),
  `the pair's map shows the ${evaluation.results.length} candidates, the ${small.view.result.ranking.length} best pairs and the best pair ringed (${firstPair.join(' + ')}) in each view`);

  // A denser grid of frames at more samples: its preparation (the IK phase)
  // seen as it runs; the pair's map refused (too many configurations to
  // draw at once), the evaluated arm's map of the job's scenario shown.
  const dense = structuredClone(spatial);
  dense.candidates.box_faces.spacing = 0.05;
  dense.trajectory.samples = 101;
  const denseMaps = [nextMap((m) => m.request.arms !== undefined), nextMap((m) => m.request.arms === undefined && m.request.trajectory.samples === 101)];
  const big = await runJob(dense);
  const denseCandidates = (await post('/v1/evaluate', { ...dense, manipulator: 'left' })).results.length;
  const preparing = big.texts.map((t) => /: (?:queued|running), preparing (\d+) of (\d+) steps \(solving each arm's IK/.exec(t)).filter(Boolean);
  check(preparing.length > 0 && preparing.every((p) => +p[2] === 2 * 2 * denseCandidates && +p[1] <= +p[2]),
    `the job's IK phase was shown as it ran (${preparing.length} updates, ${preparing.map((p) => p[1]).join(' ')} of ${2 * 2 * denseCandidates} steps: two per arm and candidate)`);
  const [refused, armMap] = await Promise.all(denseMaps);
  await page.waitForFunction(() => /The pair's map was refused/.test(document.getElementById('map-error').textContent));
  check(refused.status === 422 && armMap.status === 200 && armMap.request.manipulator === 'left' && await page.inputValue('#map-of') === 'arm'
    && /The pair's map was refused \(.*\/candidates: /.test(await page.textContent('#map-error')),
  `the dense job's pair map is refused and said so (${await page.textContent('#map-error')})`);
  const armViews = await viewsOf(armMap.text);
  check(armViews.length === 3 && armViews.every((v) => v.candidates.length === denseCandidates) && await page.isVisible('#map'),
    `the evaluated arm's map of the job's ${denseCandidates} candidates is shown instead`);

  // The API documentation under its own CSP: Swagger UI renders the document.
  const docs = await page.goto(new URL('/docs/', base).href);
  check(/frame-ancestors 'none'/.test(docs.headers()['content-security-policy'] ?? ''), '/docs has a restrictive CSP');
  await page.waitForSelector('.swagger-ui .info .title');
  check(/graspmap/.test(await page.textContent('.swagger-ui .info .title')), 'Swagger UI shows the document under it');
  check(await page.$$eval('.swagger-ui .opblock', (o) => o.length) > 10, 'Swagger UI lists the operations');

  const outside = requests.filter((u) => !LOOPBACK.has(hostOf(u)));
  check(requests.length > 0 && outside.length === 0, `all ${requests.length} requests stayed on loopback${outside.length ? `: ${outside.join(', ')}` : ''}`);
  check(problems.length === 0, `no page errors or CSP violations${problems.length ? `: ${problems.join('; ')}` : ''}`);
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log('browser test passed');
