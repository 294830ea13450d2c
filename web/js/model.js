// Turns the server's JSON (proto/openapi.yaml) into the small records the views draw.
// Every reader tolerates a missing optional field (shown as "—"), never throws on one.

export const LEVELS = ['OK', 'WARN', 'ERROR', 'STALE'];
export const VERDICTS = ['LOS', 'NLOS', 'OUT_OF_VIEW', 'UNKNOWN'];

// Severity order for "worst level": STALE counts as worse than ERROR, as ROS diagnostic_aggregator does.
const SEVERITY = { OK: 0, WARN: 1, ERROR: 2, STALE: 3 };

export function worstLevel(levels) {
  let worst = null;
  for (const l of levels) {
    const s = SEVERITY[l];
    if (s === undefined) continue;
    if (worst === null || s > SEVERITY[worst]) worst = l;
  }
  return worst;
}

export function num(v) {
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

function first(obj, names) {
  if (!obj || typeof obj !== 'object') return undefined;
  for (const n of names) if (obj[n] !== undefined && obj[n] !== null) return obj[n];
  return undefined;
}

// [x, y, z] from either an array or an object with named axes.
export function vec3(v, names) {
  if (Array.isArray(v) && v.length >= 3) return v.slice(0, 3).map(num);
  if (v && typeof v === 'object' && names.every((n) => n in v)) return names.map((n) => num(v[n]));
  return null;
}

export function robotList(json) {
  const list = Array.isArray(json) ? json : first(json, ['robots', 'items']) || [];
  return list.map((r) => (typeof r === 'string' ? { id: r } : Object.assign({}, r, { id: String(first(r, ['id', 'robot_id'])) })));
}

export function parsePose(p) {
  if (!p || typeof p !== 'object') return null;
  const enu = vec3(first(p, ['p_enu_m', 'enu', 'p_enu', 'position_enu']), ['e', 'n', 'u']) ||
              vec3(first(p, ['enu', 'p_enu']), ['east', 'north', 'up']) ||
              vec3(first(p, ['enu', 'p_enu']), ['x', 'y', 'z']);
  const llaRaw = first(p, ['lla', 'llh', 'geodetic']);
  const lla = vec3(llaRaw, ['lat_deg', 'lon_deg', 'alt_m']) || vec3(llaRaw, ['lat_deg', 'lon_deg', 'height_m']) ||
              vec3(llaRaw, ['lat', 'lon', 'alt']) || vec3(llaRaw, ['lat', 'lon', 'h']);
  const gt = first(p, ['ground_truth', 'truth']);
  return {
    robotId: first(p, ['robot_id', 'id']),
    tNs: num(first(p, ['t_ns', 'time_ns', 'stamp_ns'])),
    state: first(p, ['state', 'estimator_state']) || null,
    valid: p.valid === undefined ? true : Boolean(p.valid),
    frame: first(p, ['frame']) || null,
    global: p.global === undefined ? null : Boolean(p.global),
    quality: first(p, ['quality', 'fix_quality']) ?? poseQuality(p),
    ageS: num(first(p, ['age_s', 'age'])),
    enu,
    lla: lla && lla.every((x) => x !== null) ? lla : null,
    sigmaH: horizontalSigma(p),
    gtEnu: gt ? (vec3(first(gt, ['enu', 'p_enu']) || gt, ['e', 'n', 'u']) || vec3(gt, ['x', 'y', 'z'])) : null,
    anchorLla: (() => { const a = vec3(first(p, ['anchor_lla']), ['lat_deg', 'lon_deg', 'height_m']); return a && a.every((x) => x !== null) ? a : null; })(),
  };
}

// /v1/robots/{id}/groundtruth: [{tNs, ecef: [x, y, z]}], oldest first; malformed points skipped.
export function parseGroundTruth(json) {
  const pts = (json && Array.isArray(json.points)) ? json.points : [];
  const out = [];
  for (const q of pts) {
    const ecef = vec3(q && q.p_ecef_m, ['x', 'y', 'z']);
    const tNs = num(q && q.t_ns);
    if (ecef && ecef.every((x) => x !== null) && tNs !== null) out.push({ tNs, ecef });
  }
  return out;
}

// WGS-84 (NIMA TR8350.2): a = 6378137 m, f = 1/298.257223563.
const WGS84_A = 6378137.0;
const WGS84_E2 = (1 / 298.257223563) * (2 - 1 / 298.257223563);
const RAD = Math.PI / 180;

export function llaToEcef([latDeg, lonDeg, h]) {
  const lat = latDeg * RAD, lon = lonDeg * RAD;
  const n = WGS84_A / Math.sqrt(1 - WGS84_E2 * Math.sin(lat) ** 2);
  return [(n + h) * Math.cos(lat) * Math.cos(lon), (n + h) * Math.cos(lat) * Math.sin(lon), (n * (1 - WGS84_E2) + h) * Math.sin(lat)];
}

// ECEF point -> ENU at the anchor [lat_deg, lon_deg, height_m] (the pose's anchor_lla).
export function ecefToEnu(p, anchorLla) {
  const o = llaToEcef(anchorLla);
  const d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
  const lat = anchorLla[0] * RAD, lon = anchorLla[1] * RAD;
  const sl = Math.sin(lat), cl = Math.cos(lat), so = Math.sin(lon), co = Math.cos(lon);
  return [-so * d[0] + co * d[1],
    -sl * co * d[0] - sl * so * d[1] + cl * d[2],
    cl * co * d[0] + cl * so * d[1] + sl * d[2]];
}

// What the pose is good for: GNSS-anchored (global) or only in the estimator's local frame.
function poseQuality(p) {
  if (p.valid === false) return 'invalid';
  if (p.global === true) return 'global';
  if (p.global === false) return 'local only';
  return null;
}

// Horizontal 1-sigma from the ENU position covariance (row-major 3x3 or 6x6, or named terms).
function horizontalSigma(p) {
  const explicit = num(first(p, ['sigma_h_m', 'horizontal_std_m', 'std_h_m']));
  if (explicit !== null) return explicit;
  const c = first(p, ['covariance_enu', 'cov_enu', 'covariance', 'position_covariance']);
  let cee = null, cnn = null;
  if (Array.isArray(c)) {
    const flat = c.flat();
    const n = Math.round(Math.sqrt(flat.length));
    if (n >= 2 && n * n === flat.length) { cee = num(flat[0]); cnn = num(flat[n + 1]); }
  } else if (c && typeof c === 'object') {
    const pos = first(c, ['position_enu', 'position', 'p']);
    if (Array.isArray(pos)) return horizontalSigma({ covariance: pos });
    cee = num(first(c, ['ee', 'xx'])); cnn = num(first(c, ['nn', 'yy']));
  }
  return cee !== null && cnn !== null && cee >= 0 && cnn >= 0 ? Math.sqrt(cee + cnn) : null;
}

// The sky module's out-of-view verdict as the estimator reports it in a satellite's `detail`.
export function isOutOfViewDetail(detail) {
  return typeof detail === 'string' && /^OUT_OF_VIEW\b/.test(detail);
}

export function parseSatellites(json) {
  const list = Array.isArray(json) ? json : first(json, ['satellites', 'items']) || [];
  const maskValid = !Array.isArray(json) && json.mask_valid === true;
  const sats = list.map((s) => {
    const system = first(s, ['system', 'constellation', 'sys']) || '';
    const prn = first(s, ['prn', 'svid', 'sv']);
    let id = first(s, ['sat', 'sat_id', 'id', 'name']);
    if (id === undefined) id = `${String(system).slice(0, 1) || '?'}${prn !== undefined ? String(prn).padStart(2, '0') : ''}`;
    let verdict = String(first(s, ['verdict', 'visibility']) || 'UNKNOWN').toUpperCase();
    if (!VERDICTS.includes(verdict)) verdict = 'UNKNOWN';
    // The API's verdicts are LOS/NLOS/UNKNOWN (the estimator folds the sky module's OUT_OF_VIEW
    // into UNKNOWN). With a valid sky mask, a satellite left UNKNOWN because it is not in the sky
    // image is shown as out of view: in_image false (not projected at all), or the sky module's
    // own verdict in `detail`, "OUT_OF_VIEW (OUTSIDE_IMAGE | BEYOND_LENS | OUTSIDE_VALID_REGION)"
    // (projected, so in_image is true, but outside the image or the lens circle). Without a mask
    // every verdict is UNKNOWN for want of an image, whatever in_image or detail say.
    if (verdict === 'UNKNOWN' && maskValid && (s.in_image === false || isOutOfViewDetail(s.detail))) verdict = 'OUT_OF_VIEW';
    return {
      id: String(id),
      system: String(system),
      prn,
      azDeg: num(first(s, ['az_deg', 'azimuth_deg', 'az'])),
      elDeg: num(first(s, ['el_deg', 'elevation_deg', 'el'])),
      verdict,
      reason: first(s, ['reason', 'rejection', 'why']) || '',
      detail: first(s, ['detail']) || '',
      inImage: s.in_image === undefined ? null : Boolean(s.in_image),
      used: Boolean(first(s, ['used', 'in_solution'])),
      cn0: num(first(s, ['cn0_dbhz', 'cn0', 'cn0_db_hz'])),
      residual: num(first(s, ['residual_m', 'residual'])),
    };
  });
  return {
    tNs: Array.isArray(json) ? null : num(first(json, ['t_ns', 'time_ns', 'epoch_t_ns'])),
    maskValid: Array.isArray(json) || json.mask_valid === undefined ? null : Boolean(json.mask_valid),
    maskReason: Array.isArray(json) ? '' : first(json, ['mask_reason']) || '',
    satellites: sats,
  };
}

// Health as [{name, level, message, values}], plus the overall level.
export function parseHealth(json) {
  if (!json || typeof json !== 'object') return { level: null, components: [] };
  let comps = first(json, ['components', 'items']) || [];
  if (!Array.isArray(comps)) comps = Object.entries(comps).map(([name, c]) => Object.assign({ name }, c));
  const components = comps.map((c) => ({
    name: String(first(c, ['name', 'component', 'id']) || '?'),
    level: String(first(c, ['level', 'status']) || '').toUpperCase() || null,
    message: first(c, ['message', 'reason', 'msg']) || '',
    values: first(c, ['values', 'metrics', 'kv']) || {},
  }));
  const overall = first(json, ['level', 'status', 'overall']);
  return {
    robotId: first(json, ['robot_id', 'id']),
    level: overall ? String(overall).toUpperCase() : worstLevel(components.map((c) => c.level)),
    state: first(json, ['state']) || null,
    waitingFor: first(json, ['waiting_for']) || '',
    components,
  };
}

// First numeric value whose key matches one of the patterns, across every component.
export function findValue(health, patterns) {
  for (const re of patterns) {
    for (const c of health.components) {
      const vals = c.values;
      const entries = Array.isArray(vals) ? vals.map((v) => [v.key || v.name, v.value]) : Object.entries(vals || {});
      for (const [k, v] of entries) {
        const n = typeof v === 'string' ? Number(v) : v;
        if (re.test(String(k)) && Number.isFinite(n)) return n;
      }
    }
  }
  return null;
}

export function fmt(v, digits) {
  if (v === null || v === undefined || (typeof v === 'number' && !Number.isFinite(v))) return '—';
  return typeof v === 'number' ? v.toFixed(digits) : String(v);
}
