// Sky-GVINS operator dashboard: fleet view and robot view, kept live by the server's event
// stream (/v1/stream). Routes: #/ (fleet) and #/robot/<id>.
import * as api from './api.js';
import { parsePose, parseHealth, parseSatellites, parseGroundTruth, ecefToEnu, robotList, findValue, fmt, worstLevel } from './model.js';
import { SkyPlot } from './skyplot.js';
import { TrajectoryPlot } from './trajectory.js';
import { TimeSeries } from './timeseries.js';

const $ = (id) => document.getElementById(id);
// Satellites come with every GNSS epoch on the event stream (events=...,satellites); /satellites
// is read once when a robot view opens, so the sky plot never waits for the first event.
const STREAM_PATH = '/v1/stream?events=pose,health,satellites';
const IMAGE_REFRESH_MS = 1000; // at most one sky.png per second
const TRUTH_REFRESH_MS = 1000; // ground-truth increments (?since_ns=) at most once a second
const enc = encodeURIComponent;

const robots = new Map();  // id -> {id, pose, poseWallMs, health}
let route = { view: 'fleet' };
let stream = null;
let view = null;  // the open robot view's state

function robot(id) {
  let r = robots.get(id);
  if (!r) {
    r = { id, pose: null, poseWallMs: 0, health: null, summary: {} };
    robots.set(id, r);
  }
  return r;
}

function showError(msg) {
  const bar = $('error-bar');
  bar.textContent = msg;
  bar.hidden = !msg;
}

function levelBadge(level) {
  const s = document.createElement('span');
  s.className = 'level';
  s.dataset.level = level || 'NONE';
  s.textContent = level || '—';
  return s;
}

function setLevel(elm, level) {
  elm.dataset.level = level || 'NONE';
  elm.textContent = level || '—';
}

// Age now = age the server reported + time since we received it.
function poseAgeS(r) {
  if (!r.pose) return null;
  const extra = (Date.now() - r.poseWallMs) / 1000;
  return (r.pose.ageS ?? 0) + extra;
}

function fmtAge(s) {
  if (s === null) return '—';
  if (s < 10) return s.toFixed(1) + ' s';
  if (s < 120) return Math.round(s) + ' s';
  return Math.round(s / 60) + ' min';
}

function robotLevel(r) {
  if (r.health && r.health.level) return r.health.level;
  return r.summary.health || r.summary.level || null;
}

// ---------------------------------------------------------------- fleet view
function renderFleet() {
  const tbody = $('fleet-table').querySelector('tbody');
  const ids = [...robots.keys()].sort();
  $('fleet-count').textContent = `(${ids.length})`;
  $('fleet-empty').hidden = ids.length > 0;
  const rows = ids.map((id) => {
    const r = robots.get(id);
    const p = r.pose;
    const tr = document.createElement('tr');
    tr.className = 'clickable';
    tr.dataset.robot = id;
    tr.tabIndex = 0;
    const age = poseAgeS(r);
    const cells = [
      id,
      (p && p.state) || r.summary.state || '—',
      p ? fmt(p.quality) : '—',
      p ? fmt(p.sigmaH, 2) : '—',
      fmtAge(age),
      null,
      p && p.lla ? `${p.lla[0].toFixed(7)}, ${p.lla[1].toFixed(7)}, ${p.lla[2].toFixed(1)}` : '—',
    ];
    cells.forEach((c, i) => {
      const td = document.createElement('td');
      if (i === 5) td.appendChild(levelBadge(robotLevel(r)));
      else td.textContent = c;
      if (i === 4) td.className = age !== null && age > 5 ? 'stale-age' : '';
      tr.appendChild(td);
    });
    return tr;
  });
  tbody.replaceChildren(...rows);
}

$('fleet-table').addEventListener('click', (e) => {
  const tr = e.target.closest('tr[data-robot]');
  if (tr) location.hash = '#/robot/' + enc(tr.dataset.robot);
});
$('fleet-table').addEventListener('keydown', (e) => {
  const tr = e.target.closest('tr[data-robot]');
  if (tr && e.key === 'Enter') location.hash = '#/robot/' + enc(tr.dataset.robot);
});

// ---------------------------------------------------------------- robot view
function openRobotView(id) {
  closeRobotView();
  $('robot-title').textContent = id;
  $('trajectory').replaceChildren();
  $('skyplot').replaceChildren();
  $('ts-sats').replaceChildren();
  $('ts-solve').replaceChildren();
  view = {
    id,
    traj: new TrajectoryPlot($('trajectory')),
    sky: new SkyPlot($('skyplot')),
    tsSats: new TimeSeries($('ts-sats'), [{ label: 'used', stroke: '#3ecf8e' }, { label: 'rejected', stroke: '#ff5d5d' }]),
    tsSolve: new TimeSeries($('ts-solve'), [{ label: 'solve time [ms]', stroke: '#f5b642' }]),
    satTNs: undefined,
    gtEcef: [], gtEnu: [], gtAnchorKey: '', gtSince: 0, gtMissing: false,
    throttle: {},
    t0Ns: null, lastSolveT: null, abort: new AbortController(),
  };
  const r = robot(id);
  if (r.pose) onRobotPose(r);
  if (r.health) onRobotHealth(r);
  // Fresh reads; after that the stream drives everything.
  api.getJson(`/v1/robots/${enc(id)}/pose`, view.abort.signal)
    .then((j) => { const p = parsePose(j); if (p) { r.pose = p; r.poseWallMs = Date.now(); onRobotPose(r); } })
    .catch(reportFetchError);
  api.getJson(`/v1/robots/${enc(id)}/health`, view.abort.signal)
    .then((j) => { r.health = parseHealth(j); onRobotHealth(r); })
    .catch(reportFetchError);
  const v = view;
  api.getJson(`/v1/robots/${enc(id)}/satellites`, v.abort.signal)
    .then((j) => {
      const sats = parseSatellites(j);
      // The stream may already have drawn a newer epoch: never go back to an older one.
      if (view === v && (v.satTNs === undefined || v.satTNs === null || (sats.tNs !== null && sats.tNs > v.satTNs))) drawSatellites(sats);
    })
    .catch(reportFetchError);
  refreshImage(true);
  refreshTruth(true);
}

function closeRobotView() {
  if (!view) return;
  view.abort.abort();
  for (const st of Object.values(view.throttle)) clearTimeout(st.timer);
  $('sky-image').removeAttribute('src');
  view = null;
}

function relS(tNs) {
  if (tNs === null) return null;
  if (view.t0Ns === null) view.t0Ns = tNs;
  return (tNs - view.t0Ns) / 1e9;
}

function onRobotPose(r) {
  if (!view || view.id !== r.id) return;
  const p = r.pose;
  $('r-state').textContent = p.state || '—';
  $('r-quality').textContent = fmt(p.quality) + (p.valid ? '' : ' (invalid)');
  $('r-enu').textContent = p.enu ? p.enu.map((x) => fmt(x, 2)).join(', ') : '—';
  $('r-lla').textContent = p.lla ? `${p.lla[0].toFixed(7)}, ${p.lla[1].toFixed(7)}, ${p.lla[2].toFixed(1)}` : '—';
  $('r-sigma').textContent = fmt(p.sigmaH, 2);
  if (p.tNs !== view.lastPoseT) {
    if (p.tNs !== null && view.lastPoseT != null && p.tNs < view.lastPoseT) {  // robot restarted: start over
      view.traj.clear();
      view.t0Ns = null;
      Object.assign(view, { gtEcef: [], gtEnu: [], gtAnchorKey: '', gtSince: 0 });
    }
    view.lastPoseT = p.tNs;
    if (p.valid) view.traj.add(p.enu, p.gtEnu);
  }
  updateTruthView(p);
  $('traj-frame').textContent = p.frame === 'local' ? 'local frame (not yet GNSS-anchored)' : p.frame === 'enu' ? 'ENU of the anchor' : '';
  refreshImage(false);
  refreshTruth(false);
}

// Ground truth (replayed datasets only) comes in ECEF; it is drawn in the estimate's ENU frame
// (the pose's anchor_lla), so it is shown only once the estimate is GNSS-anchored.
function updateTruthView(p) {
  const note = $('gt-note');
  const canvas = view.traj.canvas;
  if (view.gtMissing) { note.textContent = '(not published for this robot)'; return; }
  if (!view.gtEcef.length) { note.textContent = '(none yet)'; return; }
  if (!p || p.frame !== 'enu' || !p.anchorLla) { note.textContent = '(shown once the estimate is GNSS-anchored)'; return; }
  const key = p.anchorLla.join(',');
  if (key !== view.gtAnchorKey) { view.gtAnchorKey = key; view.gtEnu = []; }
  for (let i = view.gtEnu.length; i < view.gtEcef.length; i++) view.gtEnu.push(ecefToEnu(view.gtEcef[i].ecef, p.anchorLla));
  view.traj.setTruth(view.gtEnu);
  note.textContent = '';
  // Horizontal distance of the latest estimate from the truth at the nearest time (<= 150 ms away).
  if (p.valid && p.enu && p.tNs !== null) {
    let lo = 0, hi = view.gtEcef.length - 1;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (view.gtEcef[mid].tNs < p.tNs) lo = mid + 1; else hi = mid; }
    let best = lo;
    if (lo > 0 && Math.abs(view.gtEcef[lo - 1].tNs - p.tNs) < Math.abs(view.gtEcef[lo].tNs - p.tNs)) best = lo - 1;
    if (Math.abs(view.gtEcef[best].tNs - p.tNs) <= 150e6) {
      const g = view.gtEnu[best];
      const d = Math.hypot(p.enu[0] - g[0], p.enu[1] - g[1]);
      canvas.dataset.gtOffsetM = d.toFixed(2);
      $('r-gt-offset').textContent = fmt(d, 2) + ' m';
    }
  }
}

// Runs fetch(v) for the open view at most once per periodMs, never two at once; a call inside the
// period schedules one run at its end. State per kind in view.throttle[kind].
function throttled(kind, periodMs, now, fetch) {
  if (!view) return;
  const st = view.throttle[kind] || (view.throttle[kind] = { busy: false, last: 0, timer: null });
  if (st.busy) return;
  const wait = now ? 0 : st.last + periodMs - Date.now();
  if (wait > 0) {
    if (!st.timer) st.timer = setTimeout(() => { st.timer = null; if (view) throttled(kind, periodMs, true, fetch); }, wait);
    return;
  }
  const v = view;
  st.busy = true;
  st.last = Date.now();
  fetch(v).finally(() => { st.busy = false; });
}

function refreshTruth(now) {
  if (view && !view.gtMissing) throttled('truth', TRUTH_REFRESH_MS, now, fetchTruth);
}

function fetchTruth(v) {
  return api.getJson(`/v1/robots/${enc(v.id)}/groundtruth` + (v.gtSince ? `?since_ns=${BigInt(Math.floor(v.gtSince))}` : ''), v.abort.signal)
    .then((j) => {
      if (view !== v) return;
      const pts = parseGroundTruth(j).filter((q) => q.tNs > v.gtSince);
      for (const q of pts) v.gtEcef.push(q);
      if (v.gtEcef.length > 20000) { v.gtEcef.splice(0, v.gtEcef.length - 20000); v.gtEnu = []; v.gtAnchorKey = ''; }
      if (pts.length) v.gtSince = pts[pts.length - 1].tNs;
      const r = robots.get(v.id);
      updateTruthView(r && r.pose);
    })
    .catch((e) => {
      if (view !== v) return;
      if (e instanceof api.ApiError && e.status === 404 && e.code === 'NO_GROUND_TRUTH') { v.gtMissing = true; updateTruthView(null); return; }
      reportFetchError(e);
    });
}

function onRobotHealth(r) {
  if (!view || view.id !== r.id) return;
  const h = r.health;
  setLevel($('r-health'), h.level);
  $('r-waiting').textContent = h.waitingFor ? `waiting for: ${h.waitingFor}` : '';
  const rows = h.components.map((c) => {
    const tr = document.createElement('tr');
    tr.dataset.component = c.name;
    const vals = Array.isArray(c.values) ? c.values.map((v) => [v.key || v.name, v.value]) : Object.entries(c.values || {});
    const cells = [c.name, null, c.message || '', null];
    cells.forEach((t, i) => {
      const td = document.createElement('td');
      if (i === 1) td.appendChild(levelBadge(c.level));
      else if (i === 3) {
        td.className = 'values';
        for (const [k, v] of vals) {
          const kv = document.createElement('span');
          kv.className = 'kv';
          kv.textContent = `${k}=${typeof v === 'number' ? +v.toPrecision(4) : v === null ? '—' : v}`;
          td.appendChild(kv);
        }
      } else td.textContent = t;
      tr.appendChild(td);
    });
    return tr;
  });
  $('health-table').querySelector('tbody').replaceChildren(...rows);
  const solveMs = findValue(h, [/solve_time_ms/i, /solve.*ms/i, /solve/i]);
  const t = r.pose ? relS(r.pose.tNs) : null;
  if (solveMs !== null && t !== null && t !== view.lastSolveT) {
    view.lastSolveT = t;
    view.tsSolve.push(t, [solveMs]);
  }
}

function drawSatellites({ tNs, satellites, maskValid, maskReason }) {
  const counts = view.sky.update(satellites, tNs);
  const used = satellites.filter((s) => s.used).length;
  $('sky-counts').textContent = `${satellites.length} tracked · ${used} used · LOS ${counts.LOS} · NLOS ${counts.NLOS}` +
    ` · out of view ${counts.OUT_OF_VIEW} · unknown ${counts.UNKNOWN}`;
  $('sky-mask').textContent = maskValid === false ? `sky mask not used: ${maskReason || 'invalid'} (elevation mask fallback)` : '';
  if (tNs !== view.satTNs) {
    view.satTNs = tNs;
    const t = relS(tNs);
    if (t !== null) view.tsSats.push(t, [used, satellites.length - used]);
  }
  const rows = [...satellites].sort((a, b) => a.id.localeCompare(b.id)).map((s) => {
    const tr = document.createElement('tr');
    tr.className = 'v-' + s.verdict;
    [s.id, s.system, fmt(s.azDeg, 1), fmt(s.elDeg, 1), s.verdict, s.used ? 'yes' : 'no',
      [s.reason, s.detail].filter(Boolean).join(' — '), fmt(s.cn0, 1), fmt(s.residual, 2)]
      .forEach((t) => { const td = document.createElement('td'); td.textContent = t; tr.appendChild(td); });
    return tr;
  });
  $('sat-table').querySelector('tbody').replaceChildren(...rows);
}

function refreshImage(now) {
  throttled('image', IMAGE_REFRESH_MS, now, fetchImage);
}

function fetchImage(v) {
  return api.getImageDataUrl(`/v1/robots/${enc(v.id)}/sky.png`, v.abort.signal)
    .then((url) => {
      if (view !== v) return;
      if (!url) { $('sky-image-note').textContent = '(no sky image yet)'; return; }
      $('sky-image').src = url;
      $('sky-image-note').textContent = `updated ${new Date().toLocaleTimeString()}`;
    })
    .catch(reportFetchError);
}

// ---------------------------------------------------------------- stream
let eventCount = 0;
function handleEvent(ev) {
  $('stream-status').dataset.events = String(++eventCount);
  let d;
  try { d = JSON.parse(ev.data); } catch (_) { return; }  // keep-alives and non-JSON data
  const type = ev.type !== 'message' ? ev.type : (d.type || d.event || 'message');
  const id = d.robot_id ?? d.robot ?? d.id;
  if (id === undefined || id === null) {
    if (type === 'health' && d.level) setLevel($('server-health'), String(d.level).toUpperCase());
    return;
  }
  const isNew = !robots.has(String(id));
  const r = robot(String(id));
  if (type === 'pose') {
    const p = parsePose(d.pose || d);
    if (p) { r.pose = p; r.poseWallMs = Date.now(); onRobotPose(r); }
  } else if (type === 'health') {
    r.health = parseHealth(d.health || d);
    onRobotHealth(r);
    updateServerLevel();
  } else if (type === 'satellites') {
    if (view && view.id === r.id) drawSatellites(parseSatellites(d));
  }
  if (isNew) scheduleFleetRender();
}

function updateServerLevel() {
  const lv = worstLevel([...robots.values()].map(robotLevel));
  if (lv) setLevel($('server-health'), lv);
}

function setStreamState(state, detail) {
  const s = $('stream-status');
  s.dataset.state = state;
  s.textContent = 'stream: ' + state;
  s.title = detail ? String(detail.message || detail) : '';
  if (state === 'unauthorized') showLogin('The server refused the token (401).');
}

// ---------------------------------------------------------------- startup, routing, login
let fleetRenderPending = false;
function scheduleFleetRender() {
  if (fleetRenderPending) return;
  fleetRenderPending = true;
  requestAnimationFrame(() => { fleetRenderPending = false; if (route.view === 'fleet') renderFleet(); });
}

function reportFetchError(e) {
  if (e && e.name === 'AbortError') return;
  if (e instanceof api.ApiError && e.status === 401) { showLogin('The server refused the token (401).'); return; }
  if (e instanceof api.ApiError && e.status === 404) return;  // no such data yet for this robot
  showError('request failed: ' + (e && e.message ? e.message : e));
}

function parseRoute() {
  const m = /^#\/robot\/(.+)$/.exec(location.hash);
  return m ? { view: 'robot', id: decodeURIComponent(m[1]) } : { view: 'fleet' };
}

function applyRoute() {
  route = parseRoute();
  $('fleet-view').hidden = route.view !== 'fleet';
  $('robot-view').hidden = route.view !== 'robot';
  if (route.view === 'robot') {
    if (!view || view.id !== route.id) openRobotView(route.id);
    document.title = `${route.id} · Sky-GVINS`;
  } else {
    closeRobotView();
    renderFleet();
    document.title = 'Sky-GVINS fleet';
  }
}

function showLogin(msg) {
  if (stream) { stream.stop(); stream = null; }
  closeRobotView();
  robots.clear();
  const st = $('stream-status');
  if (st.dataset.state !== 'unauthorized') { st.dataset.state = 'idle'; st.textContent = 'stream: idle'; }
  setLevel($('server-health'), null);
  $('login').hidden = false;
  $('fleet-view').hidden = true;
  $('robot-view').hidden = true;
  $('login-error').textContent = msg || '';
  $('logout').hidden = true;
}

async function connect() {
  $('login').hidden = true;
  $('logout').hidden = false;
  showError('');
  try {
    const list = robotList(await api.getJson('/v1/robots'));
    for (const s of list) robot(s.id).summary = s;
    const sh = await api.getJson('/v1/health').catch(() => null);
    if (sh) setLevel($('server-health'), parseHealth(sh).level);
    // Initial pose and health of every robot, so the fleet table is full before the first event.
    await Promise.all(list.map(async (s) => {
      const r = robot(s.id);
      const [p, h] = await Promise.all([
        api.getJson(`/v1/robots/${enc(s.id)}/pose`).catch((e) => { reportFetchError(e); return null; }),
        api.getJson(`/v1/robots/${enc(s.id)}/health`).catch((e) => { reportFetchError(e); return null; }),
      ]);
      if (p) { r.pose = parsePose(p); r.poseWallMs = Date.now(); }
      if (h) r.health = parseHealth(h);
    }));
  } catch (e) {
    if (e instanceof api.ApiError && e.status === 401) { showLogin(''); return; }
    showError('cannot reach the server: ' + (e.message || e));
  }
  applyRoute();
  if (!stream) stream = new api.EventStream(STREAM_PATH, { onEvent: handleEvent, onState: setStreamState }).start();
}

async function loginWith(token) {
  try {
    await api.login(token);
    return true;
  } catch (e) {
    showLogin(e instanceof api.ApiError && e.status === 401 ? 'The server refused the token (401).' : 'login failed: ' + (e.message || e));
    return false;
  }
}

$('login-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const token = $('login-token').value.trim();
  $('login-token').value = '';
  if (await loginWith(token)) connect();
});
$('logout').addEventListener('click', async () => { await api.logout(); showLogin(''); });
window.addEventListener('hashchange', async () => {
  const token = api.takeTokenFromFragment();  // a link with #token=... opened in this tab
  if (token) {
    if (await loginWith(token)) connect();
    return;
  }
  if ($('login').hidden) applyRoute();
});
setInterval(() => {  // ages keep counting between events
  if (route.view === 'fleet' && $('login').hidden) renderFleet();
  if (view) { const r = robots.get(view.id); $('r-age').textContent = fmtAge(r ? poseAgeS(r) : null); }
}, 500);

(async () => {
  const token = api.takeTokenFromFragment();
  if (token && !(await loginWith(token))) return;
  connect();  // with the session cookie of this or an earlier login; a 401 shows the login form
})();
