// Browser test of the web page: headless Chromium (Debian's, driven by
// playwright-core; no browser is downloaded) opens the page served by a
// running graspmap, runs the paper's example, and checks that the map, the
// ranking, the chart, a time series and a job's progress appear, that an API
// error is shown beside its field and a warning at its line, that a spatial
// scenario's arms take a URDF file through the file input, and that the page
// made no request outside loopback.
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
