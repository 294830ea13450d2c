// Drives Debian's headless chromium (playwright-core, no browser download) through the dashboard
// served by a running skygvins-server, and checks what an operator would see:
//  - the fleet view lists every expected robot with a live pose (the event stream is open and its
//    event count grows; the pose age stays small), and clicking a robot opens its view;
//  - the robot view draws the trajectory with the replay's ground truth next to it, the sky plot,
//    the sky image, health and time series;
//  - the sky plot shows, for the same epoch, exactly the NLOS (and LOS/out-of-view/unknown, used)
//    satellites that the API's /v1/robots/{id}/satellites reports;
//  - a wrong token gets the login form with the server's 401, and no data;
//  - no console error, no uncaught exception, and no request to anything but the server's loopback
//    origin (every request URL is intercepted and checked; Chromium's resolver also maps every
//    other host to nothing, so nothing can leave even if a check were wrong).
// Screenshots and a summary.json go to --out.
//
// Usage: node dashboard_test.mjs --url http://127.0.0.1:PORT --token-file F --robots id1,id2
//          [--robot id1] [--out DIR] [--min-nlos 1] [--timeout-s 30 (each wait)]
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

function parseArgs(argv) {
  const a = { out: 'web-artifacts', minNlos: 1, timeoutS: 30 };
  for (let i = 2; i < argv.length; i += 2) {
    const k = argv[i], v = argv[i + 1];
    if (v === undefined) throw new Error(`option ${k} needs a value`);
    if (k === '--url') a.url = v.replace(/\/$/, '');
    else if (k === '--token-file') a.token = fs.readFileSync(v, 'utf8').trim();
    else if (k === '--robots') a.robots = v.split(',').filter(Boolean);
    else if (k === '--robot') a.robot = v;
    else if (k === '--out') a.out = v;
    else if (k === '--min-nlos') a.minNlos = Number(v);
    else if (k === '--timeout-s') a.timeoutS = Number(v);
    else throw new Error(`unknown option ${k}`);
  }
  for (const k of ['url', 'token', 'robots']) if (!a[k]) throw new Error(`missing --${k === 'token' ? 'token-file' : k}`);
  a.robot = a.robot || a.robots[0];
  return a;
}

const args = parseArgs(process.argv);
const origin = new URL(args.url).origin;
const host = new URL(args.url).hostname;
if (!['127.0.0.1', 'localhost', '[::1]'].includes(host)) throw new Error(`--url must be loopback, got ${host}`);
fs.mkdirSync(args.out, { recursive: true });

const failures = [];
const consoleErrors = [];
const requests = [];
const offending = [];
const check = (ok, what) => { if (!ok) failures.push(what); console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); return ok; };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, fn, intervalMs = 250) {
  let last;
  const deadline = Date.now() + args.timeoutS * 1000;
  while (Date.now() < deadline) {
    try { last = await fn(); if (last) return last; } catch (e) { last = e; }
    await sleep(intervalMs);
  }
  throw new Error(`timed out waiting for ${what} (last: ${last && last.message ? last.message : JSON.stringify(last)})`);
}

async function api(p) {
  const r = await fetch(args.url + p, { headers: { Authorization: 'Bearer ' + args.token } });
  if (!r.ok) throw new Error(`GET ${p}: HTTP ${r.status}`);
  return r.json();
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'skygvins-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1400, height: 1000 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    `--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE ${host}`],
});
let exitCode = 1;
try {
  // Every request the page makes passes here: anything not on the server's origin is refused.
  await context.route('**/*', (route) => {
    const u = route.request().url();
    requests.push(u);
    const proto = new URL(u).protocol;
    if (proto === 'data:' || proto === 'blob:' || new URL(u).origin === origin) return route.continue();
    offending.push(u);
    return route.abort('blockedbyclient');
  });
  const page = context.pages()[0] || await context.newPage();
  page.on('request', (r) => { const u = r.url(); if (!u.startsWith('data:') && !u.startsWith('blob:') && new URL(u).origin !== origin && !offending.includes(u)) offending.push(u); });
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push('uncaught: ' + e.message));

  // ---- fleet view
  await page.goto(`${args.url}/#token=${encodeURIComponent(args.token)}`);
  check(!(await page.evaluate(() => location.href)).includes('token='), 'token removed from the address bar');
  await until('every robot in the fleet table', async () => {
    const ids = await page.$$eval('#fleet-table tbody tr', (rows) => rows.map((r) => r.dataset.robot));
    return args.robots.every((id) => ids.includes(id));
  });
  await until('the event stream open', () => page.$eval('#stream-status', (e) => e.dataset.state === 'open'));
  const ev0 = Number(await page.$eval('#stream-status', (e) => e.dataset.events || 0));
  await until('live poses in the fleet table', async () => {
    const rows = await page.$$eval('#fleet-table tbody tr', (rs) => rs.map((r) => [...r.cells].map((c) => c.textContent)));
    return rows.length >= args.robots.length && rows.every((c) => c[1] !== '—' && c[4] !== '—' && c[5] !== '—');
  });
  await sleep(2000);
  const ev1 = Number(await page.$eval('#stream-status', (e) => e.dataset.events || 0));
  check(ev1 > ev0, `stream events keep arriving without reload (${ev0} -> ${ev1} in 2 s)`);
  // Every robot's pose becomes fresh (< 5 s old) and stays so: a robot still initializing its
  // VIO window (on a loaded machine that can take several seconds without a new pose) is waited
  // for, up to --timeout-s; one that never publishes fresh poses fails below.
  const readFleet = () => page.$$eval('#fleet-table tbody tr', (rs) => rs.map((r) => [...r.cells].map((c) => c.textContent)));
  const fresh = (rows) => args.robots.every((id) => { const c = rows.find((x) => x[0] === id); return c && /s$/.test(c[4]) && parseFloat(c[4]) < 5; });
  await until('a fresh pose (< 5 s) for every robot', async () => fresh(await readFleet())).catch(() => null);
  const fleetRows = await readFleet();
  for (const id of args.robots) {
    const row = fleetRows.find((c) => c[0] === id);
    const ageS = row ? parseFloat(row[4]) : NaN;
    check(row && /s$/.test(row[4]) && ageS < 5, `fleet row ${id}: state ${row && row[1]}, pose age ${row && row[4]}, health ${row && row[5]}`);
  }
  const apiRobots = await api('/v1/robots');
  const apiIds = (Array.isArray(apiRobots) ? apiRobots : apiRobots.robots || []).map((r) => (typeof r === 'string' ? r : r.id ?? r.robot_id));
  check(fleetRows.length === apiIds.length, `fleet table has the ${apiIds.length} robots of /v1/robots (shows ${fleetRows.length})`);
  await page.screenshot({ path: path.join(args.out, 'fleet.png') });

  // ---- robot view (opened by clicking its row, as an operator would)
  await page.click(`#fleet-table tbody tr[data-robot="${args.robot}"]`);
  await until('the robot view', () => page.$eval('#robot-view', (e) => !e.hidden));
  const p0 = await until('trajectory points', async () => Number(await page.$eval('canvas.trajectory', (c) => c.dataset.points || 0)) >= 2 &&
    Number(await page.$eval('canvas.trajectory', (c) => c.dataset.points)));
  await until('the sky image', () => page.$eval('#sky-image', (i) => i.complete && i.naturalWidth > 0));
  await until('health components', async () => (await page.$$('#health-table tbody tr')).length > 0);
  await until('satellite time series', async () => Number(await page.$eval('#ts-sats', (e) => e.dataset.samples || 0)) >= 2);
  await sleep(1500);
  const p1 = Number(await page.$eval('canvas.trajectory', (c) => c.dataset.points));
  check(p1 > p0, `trajectory grows live (${p0} -> ${p1} points)`);
  // Ground truth of the replayed dataset (/v1/robots/{id}/groundtruth, in ECEF) drawn in the
  // estimate's ENU frame: it grows, and the latest estimate lies near it (a frame or axis mix-up
  // would put them kilometres apart; the simulated SPP-level estimate is within metres).
  const g0 = await until('ground-truth points', async () => Number(await page.$eval('canvas.trajectory', (c) => c.dataset.gtPoints || 0)) >= 2 &&
    Number(await page.$eval('canvas.trajectory', (c) => c.dataset.gtPoints)));
  const gtOffset = await until('estimate vs truth distance', async () => {
    const v = await page.$eval('canvas.trajectory', (c) => c.dataset.gtOffsetM);
    return v === undefined ? null : Number(v);
  });
  await sleep(1500);
  const g1 = Number(await page.$eval('canvas.trajectory', (c) => c.dataset.gtPoints));
  check(g1 > g0, `ground truth grows live (${g0} -> ${g1} points)`);
  check(Number.isFinite(gtOffset) && gtOffset < 30, `latest estimate ${gtOffset} m from the ground truth (horizontal, < 30 m)`);
  const apiTruth = await api(`/v1/robots/${encodeURIComponent(args.robot)}/groundtruth`);
  check(Array.isArray(apiTruth.points) && apiTruth.points.length >= g0, `API ground truth has ${apiTruth.points.length} points (page drew ${g0})`);
  const comps = await page.$$eval('#health-table tbody tr', (rs) => rs.map((r) => [r.cells[0].textContent, r.cells[1].textContent, r.cells[2].textContent]));
  const apiHealth = await api(`/v1/robots/${encodeURIComponent(args.robot)}/health`);
  const apiComps = apiHealth.components ? (Array.isArray(apiHealth.components) ? apiHealth.components.map((c) => c.name ?? c.component) : Object.keys(apiHealth.components)) : [];
  check(apiComps.length > 0 && apiComps.every((n) => comps.some((c) => c[0] === n)),
    `health table shows every component of the API (${apiComps.join(', ')})`);
  // Solve time: the estimator health component's solve_ms, one sample per new pose time.
  const solveSamples = await until('solve-time samples', async () => {
    const n = Number(await page.$eval('#ts-solve', (e) => e.dataset.samples || 0));
    return n >= 2 && n;
  }).catch(() => Number(0));
  check(solveSamples >= 2, `solve time plotted live (${solveSamples} samples)`);

  // ---- the sky plot against the API, compared at the same epoch
  const tally = (sats, maskValid) => {
    const t = { LOS: 0, NLOS: 0, OUT_OF_VIEW: 0, UNKNOWN: 0, used: 0 };
    for (const s of sats) {
      let v = String(s.verdict || 'UNKNOWN').toUpperCase();
      if (!(v in t) || v === 'used') v = 'UNKNOWN';
      // The dashboard's documented rule (web/js/model.js): the sky module's OUT_OF_VIEW, which the
      // estimator reports as UNKNOWN with in_image false or with the verdict in `detail`.
      if (v === 'UNKNOWN' && maskValid && (s.in_image === false || /^OUT_OF_VIEW\b/.test(s.detail || ''))) v = 'OUT_OF_VIEW';
      t[v] += 1;
      if (s.used) t.used += 1;
    }
    return t;
  };
  // Compared at the same epoch (the page's svg carries the epoch it draws). With a valid sky mask
  // the epoch must show >= --min-nlos NLOS satellites (street02 is a deep canyon); while the
  // estimator reports no valid mask at all, every verdict is UNKNOWN and that is said loudly.
  // The page draws every GNSS epoch from the event stream (`satellites` events) and the API
  // answers with its latest snapshot. The page records every epoch its sky plot draws (a
  // MutationObserver on #skyplot) and every API answer is kept by epoch; the comparison itself stays
  // exact, at one epoch both have shown. (Only ~2 in 10 epochs carry sky verdicts with 1 Hz sky
  // images, and NLOS comes in stretches of the trajectory: a page that sampled /satellites at 2 Hz
  // missed every qualifying epoch in about 1 run in 4.) Epoch keys are the JSON numbers as strings:
  // t_ns beyond 2^53 lose precision as JS numbers, identically on both sides, and 100 ms epochs
  // (multiples of 2^8 ns) are exact doubles anyway.
  await page.evaluate(() => {
    window.__skyDrawn = new Map();
    const box = document.getElementById('skyplot');
    const record = () => {
      const svg = box.querySelector('svg.skyplot');
      if (!svg || !svg.dataset.tNs) return;
      const n = (sel) => svg.querySelectorAll(sel).length;
      window.__skyDrawn.set(svg.dataset.tNs, { t: svg.dataset.tNs, LOS: n('g.sat[data-verdict="LOS"]'),
        NLOS: n('g.sat[data-verdict="NLOS"]'), OUT_OF_VIEW: n('g.sat[data-verdict="OUT_OF_VIEW"]'),
        UNKNOWN: n('g.sat[data-verdict="UNKNOWN"]'), used: n('g.sat[data-used="1"]') });
    };
    new MutationObserver(record).observe(box, { subtree: true, childList: true, attributes: true });
    record();
  });
  let compared = null, sameEpoch = null, maxNlos = 0, maskSeen = false, maskReason = '';
  const apiByEpoch = new Map();
  for (let tries = 0; tries < 300 && !compared; tries++) {
    const apiSats = await api(`/v1/robots/${encodeURIComponent(args.robot)}/satellites`);
    const list = Array.isArray(apiSats) ? apiSats : apiSats.satellites || [];
    const drawable = list.filter((s) => Number.isFinite(s.az_deg ?? s.azimuth_deg) && Number.isFinite(s.el_deg ?? s.elevation_deg));
    const maskValid = apiSats.mask_valid === true;
    maskSeen = maskSeen || maskValid;
    if (!maskValid) maskReason = apiSats.mask_reason || maskReason;
    const want = tally(drawable, maskValid);
    maxNlos = Math.max(maxNlos, want.NLOS);
    apiByEpoch.set(String(apiSats.t_ns ?? ''), { want, maskValid });
    const drawn = await page.evaluate(() => [...window.__skyDrawn.values()]);
    for (const got of drawn) {
      const seen = apiByEpoch.get(got.t);
      if (!seen) continue;
      sameEpoch = { tNs: got.t, want: seen.want, got, maskValid: seen.maskValid };
      if (seen.maskValid && seen.want.NLOS >= args.minNlos) { compared = sameEpoch; break; }
    }
    if (!compared) await sleep(50);
  }
  {
    const drawnNow = await page.evaluate(() => [...window.__skyDrawn.values()]);
    const qualifying = [...apiByEpoch.values()].filter((x) => x.maskValid && x.want.NLOS >= args.minNlos).length;
    console.log(`info sky-plot comparison: ${apiByEpoch.size} API epochs polled (${qualifying} with a valid mask and >= ${args.minNlos} NLOS), ` +
      `${drawnNow.length} epochs drawn by the page, ${drawnNow.filter((g) => apiByEpoch.has(g.t)).length} in both`);
  }
  if (!compared && !maskSeen && sameEpoch) {
    console.log(`note the API reported no valid sky mask in any epoch (mask_reason "${maskReason}"): ` +
      'no verdict comes from a sky image, so NLOS is compared without a minimum; with a valid mask this check needs ' +
      `>= ${args.minNlos} NLOS`);
    compared = sameEpoch;
  }
  if (check(compared !== null, `sky plot and API at the same epoch${maskSeen ? ` with >= ${args.minNlos} NLOS` : ''} ` +
      `(max NLOS seen in the API: ${maxNlos}, valid sky mask seen: ${maskSeen})`)) {
    const { want, got } = compared;
    for (const k of ['NLOS', 'LOS', 'OUT_OF_VIEW', 'UNKNOWN', 'used']) {
      check(got[k] === want[k], `sky plot ${k}: ${got[k]} drawn, API says ${want[k]} (epoch ${compared.tNs})`);
    }
  }
  await page.screenshot({ path: path.join(args.out, 'robot.png'), fullPage: true });
  await page.locator('#skyplot').screenshot({ path: path.join(args.out, 'skyplot.png') });

  // ---- hygiene
  check(requests.length > 0 && requests.every((u) => u.startsWith(origin + '/') || u.startsWith('data:') || u.startsWith('blob:')),
    `all ${requests.length} requests went to ${origin}`);
  check(offending.length === 0, `no request left localhost${offending.length ? ': ' + offending.slice(0, 5).join(' ') : ''}`);
  check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? ': ' + consoleErrors.slice(0, 5).join(' | ') : ''}`);
  // ---- a wrong token: the login form with the server's refusal, no data shown (its expected 401
  // is the only console error of this phase, so the checks above are done first)
  await context.clearCookies();
  const before = consoleErrors.length;
  await page.goto(`${args.url}/#token=wrong-token-0123456789`);
  await until('the login form', () => page.$eval('#login', (e) => !e.hidden));
  const loginText = await page.$eval('#login-error', (e) => e.textContent);
  check(/401/.test(loginText) && await page.$eval('#fleet-view', (e) => e.hidden),
    `wrong token: login form says "${loginText}", no fleet shown`);
  await page.screenshot({ path: path.join(args.out, 'login.png') });
  const extra = consoleErrors.splice(before);
  check(extra.every((m) => /401/.test(m)), `wrong token: only the 401 in the console (${extra.length})`);
  fs.writeFileSync(path.join(args.out, 'summary.json'), JSON.stringify({ failures, consoleErrors, offending, requests: requests.length, compared }, null, 2));
  exitCode = failures.length ? 1 : 0;
} catch (e) {
  console.log('FAIL ' + (e && e.stack ? e.stack : e));
  try { await context.pages()[0].screenshot({ path: path.join(args.out, 'failure.png'), fullPage: true }); } catch (_) { /* best effort */ }
  exitCode = 1;
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
console.log(exitCode === 0 ? 'dashboard test passed' : `dashboard test failed (${failures.length} checks)`);
process.exit(exitCode);
