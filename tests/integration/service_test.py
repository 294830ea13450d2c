#!/usr/bin/env python3
"""End-to-end: the real skygvins-server on 127.0.0.1 (free port, random DDS domain, SHM or loopback
UDP only), two simulated robots replayed over DDS with `skygvins replay`, read back through the
C++ SDK (skygvins-cli --json) and the Python client; every response checked against openapi.yaml.

usage: service_test.py --bin BUILD_DIR --data TESTDATA_DIR --spec openapi.json [--transport shm|udp]
"""
import argparse
import http.client
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "client_sdk", "python"))
sys.path.insert(0, os.path.dirname(__file__))
# The one server/replay launcher, shared with the service benchmarks.
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench", "api"))
from skygvins_client import Client  # noqa: E402
from openapi_check import OpenApi  # noqa: E402
from svc_common import Stack  # noqa: E402

ARGS = None
WGS84_A = 6378137.0           # WGS-84 semi-major axis (NIMA TR8350.2)
WGS84_F = 1 / 298.257223563


def lla_to_ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    e2 = WGS84_F * (2 - WGS84_F)
    n = WGS84_A / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
            (n * (1 - e2) + h) * math.sin(lat))


def ecef_to_enu(p, anchor_lla):
    lat, lon = math.radians(anchor_lla[0]), math.radians(anchor_lla[1])
    a = lla_to_ecef(*anchor_lla)
    d = [p[i] - a[i] for i in range(3)]
    e = -math.sin(lon) * d[0] + math.cos(lon) * d[1]
    n = -math.sin(lat) * math.cos(lon) * d[0] - math.sin(lat) * math.sin(lon) * d[1] + math.cos(lat) * d[2]
    u = math.cos(lat) * math.cos(lon) * d[0] + math.cos(lat) * math.sin(lon) * d[1] + math.sin(lat) * d[2]
    return (e, n, u)


def read_anchor(dataset_dir):
    """anchor: {lat_deg, lon_deg, height_m} of dataset.yaml (flow or block style)."""
    vals, in_anchor = {}, False
    with open(os.path.join(dataset_dir, "dataset.yaml")) as f:
        for line in f:
            code = line.split("#", 1)[0].rstrip()
            if code.startswith("anchor:"):
                in_anchor = True
                rest = code[len("anchor:"):].strip()
                if rest.startswith("{"):
                    for kv in rest.strip("{}").split(","):
                        k, v = kv.split(":")
                        vals[k.strip()] = float(v)
                    break
                continue
            if in_anchor:
                if code.startswith("  ") and ":" in code:
                    k, v = code.split(":", 1)
                    vals[k.strip()] = float(v)
                elif code.strip():
                    break
    return (vals["lat_deg"], vals["lon_deg"], vals["height_m"])


def read_truth(dataset_dir):
    rows = []
    with open(os.path.join(dataset_dir, "groundtruth.tum")) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            sec, frac = v[0].split(".")
            rows.append((int(sec) * 10 ** 9 + int(frac.ljust(9, "0")), float(v[1]), float(v[2]), float(v[3])))
    return rows


def truth_at(rows, t_ns):
    lo, hi = 0, len(rows) - 1
    if t_ns <= rows[0][0] or t_ns >= rows[-1][0]:
        return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if rows[mid][0] <= t_ns:
            lo = mid
        else:
            hi = mid
    a, b = rows[lo], rows[hi]
    w = (t_ns - a[0]) / (b[0] - a[0])
    return tuple(a[i] + w * (b[i] - a[i]) for i in (1, 2, 3))


def read_los_truth(dataset_dir):
    """(t_ns, sat) -> label."""
    out = {}
    with open(os.path.join(dataset_dir, "gnss_truth.csv")) as f:
        next(f)
        for line in f:
            v = line.strip().split(",")
            out[(int(v[0]), v[1])] = v[2]
    return out


class ServiceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.api = OpenApi(ARGS.spec)
        cls.tmp = tempfile.TemporaryDirectory(prefix="skygvins_it_")
        cls.alpha_dir = os.path.join(ARGS.data, "street01")
        cls.bravo_dir = os.path.join(ARGS.data, "street02")
        for d in (cls.alpha_dir, cls.bravo_dir):
            if not os.path.isfile(os.path.join(d, "dataset.yaml")):
                raise unittest.SkipTest("simulated dataset missing: %s (CTest fixture SIM_DATA)" % d)
            if not os.path.isfile(os.path.join(d, "gnss", "obs.rnx")) or not os.path.isdir(os.path.join(d, "sky")):
                raise unittest.SkipTest("dataset %s has no GNSS or sky images (simulator built without them)" % d)
        cls.svc = Stack(ARGS.bin, cls.tmp.name, ARGS.transport,
                        http={"rate_limit_rps": 500, "rate_limit_burst": 1000, "keep_alive_max_requests": 1000},
                        extra_config="robots: {max_robots: 4, stale_after_s: 1.0}\n"
                                     "estimator: {mode: skygvins, rig_file: %s}\n" % os.path.join(cls.alpha_dir, "dataset.yaml"))
        cls.svc.start_server()
        cls.py = Client(cls.svc.url, token=cls.svc.token, timeout_s=5)
        # alpha runs longer than bravo, so that bravo can go STALE while alpha stays fresh.
        cls.svc.start_replay("alpha", cls.alpha_dir, ARGS.rate, 600, loop=True)
        cls.svc.start_replay("bravo", cls.bravo_dir, ARGS.rate, 600, loop=True)

    @classmethod
    def tearDownClass(cls):
        cls.svc.stop()
        cls.tmp.cleanup()

    # -- helpers --------------------------------------------------------------------------------
    def raw(self, method, path, headers=None, body=None, auth=True):
        h = dict(headers or {})
        if auth:
            h["Authorization"] = "Bearer " + self.svc.token
        c = http.client.HTTPConnection("127.0.0.1", self.svc.port, timeout=10)
        try:
            c.request(method, path, body=body, headers=h)
            r = c.getresponse()
            data = r.read()
            hdrs = {k.lower(): v for k, v in r.getheaders()}
        finally:
            c.close()
        self.api.check(method, path, r.status, hdrs.get("content-type"), data)
        return r.status, hdrs, data

    def get_json(self, path):
        status, _, data = self.raw("GET", path)
        self.assertEqual(status, 200, data[:300])
        return json.loads(data)

    def cli(self, *args):
        out = subprocess.run([os.path.join(ARGS.bin, "client_sdk", "skygvins-cli"), *args, "--server", self.svc.url,
                              "--token", self.svc.token, "--json"], capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 0, out.stderr)
        return json.loads(out.stdout)

    def wait_for(self, what, fn, timeout):
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            last = fn()
            if last:
                return last
            time.sleep(0.2)
        self.fail("timed out after %.0f s waiting for %s (server log: %s)" % (timeout, what, self.svc.work))

    def valid_global_pose(self, robot):
        pose, err = self.py.pose(robot)
        if err or not pose["valid"] or not pose["global"]:
            return None
        return pose

    # -- the tests (named so unittest runs them in this order) ----------------------------------
    def test_1_robots_appear_when_they_publish(self):
        ids = self.wait_for("both robots", lambda: {r["robot_id"] for r in (self.py.robots()[0] or [])} >= {"alpha", "bravo"} or None, 30)
        self.assertTrue(ids)
        robots = self.cli("robots")["robots"]
        self.assertEqual({r["robot_id"] for r in robots}, {"alpha", "bravo"})
        self.get_json("/v1/robots")

    def test_2_poses_match_ground_truth(self):
        for robot, d in (("alpha", self.alpha_dir), ("bravo", self.bravo_dir)):
            self.wait_for("a valid global pose of " + robot, lambda: self.valid_global_pose(robot), 60)
            anchor, truth = read_anchor(d), read_truth(d)
            errors = []
            for _ in range(5):  # several poses along the way, through both clients
                time.sleep(0.6)
                for pose in (self.py.pose(robot)[0], self.cli("pose", robot)):
                    self.assertIsNotNone(pose)
                    self.api.validate({"$ref": "#/components/schemas/Pose"}, pose)
                    if not (pose["valid"] and pose["global"]):
                        continue
                    gt = truth_at(truth, pose["t_ns"])
                    if gt is None:
                        continue
                    enu = ecef_to_enu(pose["p_ecef_m"], anchor)
                    err = math.sqrt(sum((enu[i] - gt[i]) ** 2 for i in range(3)))
                    cov = pose["covariance"]
                    sigma = math.sqrt(max(0.0, cov[0] + cov[7] + cov[14]))
                    errors.append((err, sigma))
            self.assertGreaterEqual(len(errors), 5, robot)
            # Within the estimator's own 3-sigma claim (plus 1 m for truth interpolation),
            for err, sigma in errors:
                self.assertLess(err, 3 * sigma + 1.0, "%s: error %.2f m vs 3 sigma %.2f m" % (robot, err, 3 * sigma))
            # ...and GNSS-level accuracy in the median, whatever the claimed sigma.
            self.assertLess(sorted(e for e, _ in errors)[len(errors) // 2], 10.0, robot)
            print("%s: %d poses, max error %.2f m, median sigma %.2f m" % (
                robot, len(errors), max(e for e, _ in errors), sorted(s for _, s in errors)[len(errors) // 2]))

    def test_2b_ground_truth_endpoint(self):
        # The replay publishes groundtruth.tum at 10 Hz in ECEF; the server serves it unchanged.
        anchor, truth = read_anchor(self.alpha_dir), read_truth(self.alpha_dir)
        by_t = {r[0]: r[1:] for r in truth}
        g = self.wait_for("ground truth of alpha", lambda: (lambda r: r[0] if r[0] and len(r[0]["points"]) >= 20 else None)(
            self.py.groundtruth("alpha")), 30)
        self.get_json("/v1/robots/alpha/groundtruth")  # checked against openapi.yaml
        ts = [q["t_ns"] for q in g["points"]]
        self.assertEqual(ts, sorted(set(ts)))
        self.assertTrue(all(b - a >= 100_000_000 for a, b in zip(ts, ts[1:])), "at most 10 Hz")
        compared = 0
        for q in g["points"]:
            if q["t_ns"] in by_t:  # first pass of the looping replay: the dataset's own times
                enu = ecef_to_enu(q["p_ecef_m"], anchor)
                self.assertLess(max(abs(enu[i] - by_t[q["t_ns"]][i]) for i in range(3)), 1e-3, q)
                compared += 1
        self.assertGreaterEqual(compared, 20)
        since = ts[len(ts) // 2]
        later, err = self.py.groundtruth("alpha", since_ns=since)
        self.assertIsNone(err)
        self.assertTrue(later["points"] and all(q["t_ns"] > since for q in later["points"]))
        for bad in ("/v1/robots/alpha/groundtruth?since_ns=-1", "/v1/robots/alpha/groundtruth?since_ns=abc",
                    "/v1/robots/alpha/groundtruth?x=1"):
            status, _, _ = self.raw("GET", bad)
            self.assertEqual(status, 400, bad)

    def test_3_satellite_verdicts(self):
        truth = read_los_truth(self.alpha_dir)
        sats = self.wait_for("satellites", lambda: (lambda r: r[0] if r[0] and r[0]["satellites"] else None)(self.py.satellites("alpha")), 30)
        self.get_json("/v1/robots/alpha/satellites")
        cpp = self.cli("satellites", "alpha")
        self.assertEqual(cpp["robot_id"], "alpha")
        self.assertTrue(any(s["used"] for s in sats["satellites"]))
        for s in sats["satellites"]:
            self.assertIn(s["verdict"], ("LOS", "NLOS", "UNKNOWN"))
            self.assertTrue(s["reason"])
        # Verdicts from the sky mask, compared with the simulator's LOS/NLOS truth, once the
        # estimator classifies (a verdict-less estimator says why in `detail`).
        deadline = time.monotonic() + 20
        agree = total = 0
        detail = ""
        while time.monotonic() < deadline and total < 20:
            sats, err = self.py.satellites("alpha")
            if err:
                continue
            for s in sats["satellites"]:
                detail = s["detail"] or detail
                label = truth.get((sats["t_ns"], s["sat"]))
                if label in ("LOS", "NLOS") and s["verdict"] != "UNKNOWN":
                    total += 1
                    agree += (label == s["verdict"])
            time.sleep(0.3)
        status, hdrs, png = self.raw("GET", "/v1/robots/alpha/sky.png")
        self.assertEqual(status, 200)
        self.assertEqual(png[:8], b"\x89PNG\r\n\x1a\n")
        if total == 0:
            self.skipTest("the estimator gives no LOS/NLOS verdicts yet: " + detail)
        self.assertGreaterEqual(agree / total, 0.7, "verdict agreement %d/%d" % (agree, total))

    def test_4_health_and_stream(self):
        h = self.cli("health", "alpha")
        self.assertEqual(h["robot_id"], "alpha")
        self.get_json("/v1/health")
        self.get_json("/v1/robots/alpha/health")
        events = [e for e, _ in self.py.stream(max_events=3, timeout_s=10) if e != "error"]
        self.assertGreaterEqual(len(events), 1)
        watch = subprocess.run([os.path.join(ARGS.bin, "client_sdk", "skygvins-cli"), "watch", "--count", "2", "--json",
                                "--server", self.svc.url, "--token", self.svc.token], capture_output=True, text=True, timeout=20)
        self.assertEqual(watch.returncode, 0, watch.stderr)
        self.assertGreaterEqual(len(watch.stdout.strip().splitlines()), 2)

    def test_5_health_turns_stale_when_a_replay_stops(self):
        p = self.svc.replays["bravo"]
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=5)
        # Overall STALE comes first from the estimator's own per-sensor deadlines; the ingest
        # component follows at robots.stale_after_s (2 s) without any sample: wait for both.
        def bravo_stale():
            h = self.py.health("bravo")[0] or {}
            comps = {c["name"]: c["level"] for c in h.get("components", [])}
            return h.get("level") == "STALE" and comps.get("ingest") == "STALE"
        self.wait_for("bravo STALE (overall and ingest)", bravo_stale, 10)
        # The live robot's streams stay fresh (one sky image lost to the reorder window may make its
        # 1 Hz sky component STALE for a moment, so the check is on the continuous streams).
        alpha = self.py.health("alpha")[0]
        comps = {c["name"]: c["level"] for c in alpha["components"]}
        self.assertNotEqual(comps.get("ingest"), "STALE", json.dumps(alpha)[:800])
        self.assertNotEqual(comps.get("imu"), "STALE", json.dumps(alpha)[:800])
        bravo = {c["name"]: c["level"] for c in self.py.health("bravo")[0]["components"]}
        self.assertEqual(bravo.get("ingest"), "STALE")
        self.get_json("/v1/robots/bravo/health")

    def test_6_auth_and_malformed_requests(self):
        for path in ("/v1/robots", "/v1/robots/alpha/pose", "/v1/health", "/metrics"):
            status, hdrs, _ = self.raw("GET", path, auth=False)
            self.assertEqual(status, 401, path)
            self.assertTrue(hdrs["www-authenticate"].startswith("Bearer"))
        status, _, _ = self.raw("GET", "/v1/robots", headers={"Authorization": "Bearer wrong"}, auth=False)
        self.assertEqual(status, 401)
        self.assertEqual(self.py.__class__(self.svc.url, token="nope").robots()[1].http_status, 401)
        for path in ("/v1/robots/bad%20id/pose", "/v1/stream?robot=..%2F", "/v1/stream?x=1"):
            status, _, body = self.raw("GET", path)
            self.assertEqual(status, 400, path)
        status, _, _ = self.raw("POST", "/v1/session", headers={"Content-Type": "application/json"}, body="{not json", auth=False)
        self.assertEqual(status, 400)
        status, _, _ = self.raw("POST", "/v1/session", headers={"Content-Type": "text/plain"}, body="x", auth=False)
        self.assertEqual(status, 415)
        status, hdrs, _ = self.raw("PUT", "/v1/robots")
        self.assertEqual(status, 405)
        status, _, _ = self.raw("GET", "/v1/robots/nobody/pose")
        self.assertEqual(status, 404)
        status, hdrs, _ = self.raw("GET", "/livez", auth=False)
        self.assertEqual(status, 200)
        self.assertEqual(hdrs["cache-control"], "no-store")
        self.assertEqual(hdrs["x-content-type-options"], "nosniff")
        status, _, _ = self.raw("GET", "/readyz", auth=False)
        self.assertEqual(status, 200)
        status, hdrs, metrics = self.raw("GET", "/metrics")
        self.assertIn(b'skygvins_samples_received_total{robot="alpha",stream="imu"}', metrics)
        # The latency breakdown by stage: every stage present, and the stages of a pose add up to
        # at most its whole latency (medians of parts <= median of the sum does not hold in general,
        # so compare each stage's median with the total's p99).
        vals = {}
        for line in metrics.decode().splitlines():
            if line.startswith('skygvins_pose_latency_stage_seconds{robot="alpha"') or \
                    line.startswith('skygvins_pose_latency_seconds{robot="alpha",quantile="0.99"}'):
                k, v = line.rsplit(" ", 1)
                vals[k] = float(v)
        for stage in ("transit", "queue", "reorder", "feed", "visible"):
            k = 'skygvins_pose_latency_stage_seconds{robot="alpha",stage="%s"}' % stage
            self.assertIn(k, vals)
            self.assertGreaterEqual(vals[k], 0.0)
            self.assertLessEqual(vals[k], vals['skygvins_pose_latency_seconds{robot="alpha",quantile="0.99"}'] + 1e-3, stage)
        print("openapi: %d responses checked" % self.api.checked)

    def test_7_sigterm_stops_within_2s(self):
        t0 = time.monotonic()
        self.svc.server.send_signal(signal.SIGTERM)
        rc = self.svc.server.wait(timeout=10)
        dt = time.monotonic() - t0
        self.assertEqual(rc, 0)
        self.assertLess(dt, 2.0, "SIGTERM took %.2f s" % dt)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--spec", required=True)
    ap.add_argument("--transport", default="shm", choices=["shm", "udp"])
    ap.add_argument("--rate", type=float, default=1.0)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
