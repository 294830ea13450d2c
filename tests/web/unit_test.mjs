// Unit tests of the dashboard's pure modules (node's test runner; no browser, no server):
// the text/event-stream parser, the JSON readers and the sky-plot projection.
// Run: node --experimental-detect-module --test tests/web/unit_test.mjs
import test from 'node:test';
import assert from 'node:assert/strict';
import { SseParser } from '../../web/js/api.js';
import { parsePose, parseSatellites, parseHealth, robotList, worstLevel, findValue, parseGroundTruth, llaToEcef, ecefToEnu } from '../../web/js/model.js';
import { project } from '../../web/js/skyplot.js';

function parseAll(chunks) {
  const out = [];
  const p = new SseParser((e) => out.push(e));
  for (const c of chunks) p.push(c);
  return out;
}

test('SSE: events split across chunks, CRLF and comments', () => {
  const ev = parseAll([': heartbeat\n\nevent: po', 'se\r\ndata: {"a":1}\r', '\n\r\nevent: health\ndata: x\ndata: y\n\n']);
  assert.deepEqual(ev.map((e) => [e.type, e.data]), [['pose', '{"a":1}'], ['health', 'x\ny']]);
});

test('SSE: an event without a blank line is not dispatched yet; default type is message', () => {
  const ev = parseAll(['data: 1\n', 'data:2']);
  assert.equal(ev.length, 0);
  assert.deepEqual(parseAll(['data:2\n\n']).map((e) => [e.type, e.data]), [['message', '2']]);
});

test('SSE: field without colon and id are handled, empty data is not an event', () => {
  const ev = parseAll(['id: 7\nevent: pose\n\ndata\n\n']);
  assert.deepEqual(ev.map((e) => [e.type, e.data, e.id]), [['message', '', null]]);
});

const apiPose = {
  robot_id: 'r1', t_ns: 1000, age_s: 0.2, state: 'GNSS_VIO', valid: true, global: true, frame: 'enu',
  lla: { lat_deg: 22.3, lon_deg: 114.1, height_m: 5 }, p_ecef_m: [1, 2, 3], p_enu_m: [1.5, -2, 0.25],
  anchor_lla: [22.3, 114.1, 0], q_enu_body: [0, 0, 0, 1], v_enu_mps: [0, 0, 0],
  covariance: [4, 0, 0, 0, 0, 0, /* */ 0, 9, 0, 0, 0, 0, ...new Array(24).fill(0)],
};

test('pose: ENU, LLA, horizontal sigma from the 6x6 covariance, quality', () => {
  const p = parsePose(apiPose);
  assert.deepEqual(p.enu, [1.5, -2, 0.25]);
  assert.deepEqual(p.lla, [22.3, 114.1, 5]);
  assert.equal(p.sigmaH, Math.sqrt(13));
  assert.equal(p.quality, 'global');
  assert.equal(parsePose({ ...apiPose, global: false }).quality, 'local only');
  assert.equal(parsePose({ ...apiPose, valid: false }).quality, 'invalid');
});

test('pose: null (non-finite) numbers become null, never NaN', () => {
  const p = parsePose({ ...apiPose, p_enu_m: [null, 1, 2], lla: { lat_deg: null, lon_deg: 1, height_m: 2 }, covariance: [null] });
  assert.deepEqual(p.enu, [null, 1, 2]);
  assert.equal(p.lla, null);
  assert.equal(p.sigmaH, null);
});

test('satellites: verdicts kept, unknown strings become UNKNOWN, UNKNOWN outside the image (in_image false or detail OUT_OF_VIEW) is OUT_OF_VIEW', () => {
  const s = parseSatellites({
    robot_id: 'r1', t_ns: 5, mask_valid: true, mask_reason: '', satellites: [
      { sat: 'G05', system: 'GPS', prn: 5, az_deg: 10, el_deg: 45, verdict: 'NLOS', used: false, reason: 'NLOS', detail: 'non-sky pixel', cn0_dbhz: 30, residual_m: null },
      { sat: 'E11', system: 'GALILEO', prn: 11, az_deg: 200, el_deg: 70, verdict: 'LOS', used: true, reason: 'USED', cn0_dbhz: 45, residual_m: 0.5 },
      { sat: 'C01', system: 'BEIDOU', prn: 1, az_deg: 100, el_deg: 5, verdict: 'OUT_OF_VIEW', used: false },
      { sat: 'R02', system: 'GLONASS', prn: 2, az_deg: 1, el_deg: 1, verdict: 'weird', used: false },
      { sat: 'J03', system: 'QZSS', prn: 3, az_deg: 1, el_deg: 1, verdict: 'UNKNOWN', in_image: false, used: false },
      { sat: 'J04', system: 'QZSS', prn: 4, az_deg: 1, el_deg: 1, verdict: 'UNKNOWN', in_image: true, used: false },
      { sat: 'J05', system: 'QZSS', prn: 5, az_deg: 1, el_deg: 1, verdict: 'NLOS', in_image: false, used: false },
      // Projected (in_image true) but outside the image: the sky module's verdict in `detail`.
      { sat: 'G13', system: 'GPS', prn: 13, az_deg: 257, el_deg: 25, verdict: 'UNKNOWN', in_image: true, used: true,
        reason: 'USED', detail: 'OUT_OF_VIEW (OUTSIDE_IMAGE)' },
      { sat: 'G14', system: 'GPS', prn: 14, az_deg: 257, el_deg: 25, verdict: 'UNKNOWN', in_image: true, used: false,
        detail: 'UNKNOWN (NOT_OUT_OF_VIEW)' },
    ],
  });
  assert.equal(s.tNs, 5);
  assert.equal(s.maskValid, true);
  // Without a sky mask nothing is judged: UNKNOWN stays UNKNOWN even outside the image.
  const noMask = parseSatellites({ t_ns: 6, mask_valid: false, mask_reason: 'NO_SKY_IMAGE', satellites: [
    { sat: 'J03', az_deg: 1, el_deg: 1, verdict: 'UNKNOWN', in_image: false, used: true },
    { sat: 'G13', az_deg: 1, el_deg: 1, verdict: 'UNKNOWN', in_image: true, detail: 'OUT_OF_VIEW (OUTSIDE_IMAGE)' }] });
  assert.equal(noMask.maskValid, false);
  assert.equal(noMask.maskReason, 'NO_SKY_IMAGE');
  assert.deepEqual(noMask.satellites.map((x) => x.verdict), ['UNKNOWN', 'UNKNOWN']);
  assert.deepEqual(s.satellites.map((x) => [x.id, x.verdict, x.used]),
    [['G05', 'NLOS', false], ['E11', 'LOS', true], ['C01', 'OUT_OF_VIEW', false], ['R02', 'UNKNOWN', false],
     ['J03', 'OUT_OF_VIEW', false], ['J04', 'UNKNOWN', false], ['J05', 'NLOS', false],
     ['G13', 'OUT_OF_VIEW', true], ['G14', 'UNKNOWN', false]]);
  assert.equal(s.satellites[0].residual, null);
});

test('health: worst level STALE > ERROR > WARN > OK; values found by key', () => {
  assert.equal(worstLevel(['OK', 'WARN', 'OK']), 'WARN');
  assert.equal(worstLevel(['ERROR', 'STALE']), 'STALE');
  assert.equal(worstLevel([null, 'OK']), 'OK');
  assert.equal(worstLevel([]), null);
  const h = parseHealth({ robot_id: 'r1', level: 'WARN', state: 'VIO', waiting_for: 'gnss', components: [
    { name: 'imu', level: 'OK', message: '', values: { rate_hz: 200 } },
    { name: 'estimator', level: 'WARN', message: 'slow', values: { solve_ms: 12.5 } }] });
  assert.equal(h.level, 'WARN');
  assert.equal(h.waitingFor, 'gnss');
  assert.equal(findValue(h, [/solve/]), 12.5);
  assert.equal(findValue(h, [/nothing/]), null);
});

test('robots: the API list shape', () => {
  assert.deepEqual(robotList({ robots: [{ robot_id: 'a', state: 'VIO', level: 'OK' }] }).map((r) => r.id), ['a']);
});

test('sky plot projection: zenith at the centre, north up, east right, horizon at radius 100', () => {
  const close = (a, b) => a.forEach((v, i) => assert.ok(Math.abs(v - b[i]) < 1e-9, `${a} vs ${b}`));
  close(project(123, 90), [0, 0]);
  close(project(0, 0), [0, -100]);
  close(project(90, 0), [100, 0]);
  close(project(180, 45), [0, 50]);
  close(project(270, -10), [-100, 0]);  // below the horizon: drawn on the rim
});

test('ground truth: points parsed, malformed ones skipped; ECEF -> ENU at the anchor', () => {
  const g = parseGroundTruth({ robot_id: 'r1', points: [{ t_ns: 1, p_ecef_m: [1, 2, 3] }, { t_ns: 2, p_ecef_m: [1, 'x', 3] }, { p_ecef_m: [1, 2, 3] }] });
  assert.deepEqual(g, [{ tNs: 1, ecef: [1, 2, 3] }]);
  assert.deepEqual(parseGroundTruth(null), []);
  // WGS-84 equator/prime meridian and pole (exact by definition of the ellipsoid).
  assert.deepEqual(llaToEcef([0, 0, 0]).map((x) => Math.round(x)), [6378137, 0, 0]);
  assert.ok(Math.abs(llaToEcef([90, 0, 0])[2] - 6356752.314) < 1e-3);
  const anchor = [31.03, 121.44, 10];
  const zero = ecefToEnu(llaToEcef(anchor), anchor);
  assert.ok(zero.every((x) => Math.abs(x) < 1e-6), String(zero));
  // 100 m up along the local vertical, and a point north of the anchor: positive north, ~no east.
  const up = ecefToEnu(llaToEcef([31.03, 121.44, 110]), anchor);
  assert.ok(Math.abs(up[2] - 100) < 1e-6 && Math.hypot(up[0], up[1]) < 1e-6, String(up));
  const north = ecefToEnu(llaToEcef([31.031, 121.44, 10]), anchor);
  assert.ok(Math.abs(north[0]) < 1e-6 && Math.abs(north[1] - 110.86) < 0.1, String(north));  // ~110.86 m per 0.001 deg at 31 deg
});

test('pose: anchor_lla is read for drawing ground truth in the estimate frame', () => {
  assert.deepEqual(parsePose(apiPose).anchorLla, [22.3, 114.1, 0]);
});
