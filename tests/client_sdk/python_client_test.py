#!/usr/bin/env python3
"""The dependency-free Python client against a real local HTTP server (127.0.0.1, free port)."""
import http.server
import json
import socket
import threading
import time
import unittest

from skygvins_client import Client

POSE = {"robot_id": "r1", "t_ns": 1400000000123456789, "age_s": 0.1, "state": "GNSS_VIO", "valid": True,
        "global": True, "frame": "enu", "lla": {"lat_deg": 31.0, "lon_deg": 121.4, "height_m": 10.0},
        "p_ecef_m": [1, 2, 3], "p_enu_m": [0, 0, 0], "anchor_lla": [31.0, 121.4, 10.0], "q_enu_body": [0, 0, 0, 1],
        "v_enu_mps": [0, 0, 0], "covariance": [0] * 36}

STATE = {"flaky": 0}


class Handler(http.server.BaseHTTPRequestHandler):
    def log_message(self, *args):
        pass

    def send(self, status, body, ctype="application/json", headers=None):
        data = body.encode() if isinstance(body, str) else body
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(data)))
        for k, v in (headers or {}).items():
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(data)

    def do_GET(self):
        if self.headers.get("Authorization") != "Bearer secret-token-0123":
            return self.send(401, json.dumps({"error": {"code": "UNAUTHORIZED", "message": "no"}}))
        if self.path == "/v1/robots/r1/pose":
            return self.send(200, json.dumps(POSE))
        if self.path == "/v1/robots/garbage/pose":
            return self.send(200, "\x00\xffnot json", "application/octet-stream")
        if self.path == "/v1/robots/trunc/pose":
            return self.send(200, json.dumps(POSE)[:40])
        if self.path == "/v1/robots/wrongtype/pose":
            return self.send(200, json.dumps(dict(POSE, valid="yes")))
        if self.path == "/v1/robots/flaky/pose":
            STATE["flaky"] += 1
            if STATE["flaky"] < 3:
                return self.send(503, json.dumps({"error": {"code": "NOT_READY", "message": "later"}}))
            return self.send(200, json.dumps(POSE))
        if self.path == "/v1/robots/slow/pose":
            time.sleep(1.5)
            return self.send(200, json.dumps(POSE))
        return self.send(404, json.dumps({"error": {"code": "ROBOT_NOT_FOUND", "message": "none"}}))


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        cls.url = "http://127.0.0.1:%d" % cls.httpd.server_address[1]
        cls.thread = threading.Thread(target=cls.httpd.serve_forever, daemon=True)
        cls.thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.httpd.shutdown()
        cls.httpd.server_close()

    def client(self, **kw):
        kw.setdefault("backoff_initial_s", 0.01)
        kw.setdefault("backoff_max_s", 0.05)
        return Client(self.url, token=kw.pop("token", "secret-token-0123"), **kw)

    def test_good_pose(self):
        pose, err = self.client().pose("r1")
        self.assertIsNone(err)
        self.assertEqual(pose["t_ns"], POSE["t_ns"])

    def test_unauthorized_is_an_error_value(self):
        pose, err = self.client(token="wrong").pose("r1")
        self.assertIsNone(pose)
        self.assertEqual((err.kind, err.http_status, err.code), ("HTTP", 401, "UNAUTHORIZED"))

    def test_garbage_truncated_wrong_types(self):
        for rid in ("garbage", "trunc", "wrongtype"):
            pose, err = self.client().pose(rid)
            self.assertIsNone(pose, rid)
            self.assertEqual(err.kind, "PARSE", rid)
        _, err = self.client().pose("wrongtype")
        self.assertIn("pose.valid", err.message)

    def test_not_found_not_retried(self):
        _, err = self.client().pose("nobody")
        self.assertEqual((err.http_status, err.code), (404, "ROBOT_NOT_FOUND"))

    def test_retries_503(self):
        STATE["flaky"] = 0
        pose, err = self.client(max_attempts=3).pose("flaky")
        self.assertIsNone(err)
        self.assertEqual(STATE["flaky"], 3)

    def test_timeout(self):
        t0 = time.monotonic()
        _, err = self.client(timeout_s=0.2, max_attempts=1).pose("slow")
        self.assertEqual(err.kind, "TIMEOUT")
        self.assertLess(time.monotonic() - t0, 1.0)

    def test_down_server(self):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        t0 = time.monotonic()
        _, err = Client("http://127.0.0.1:%d" % port, max_attempts=2, backoff_initial_s=0.01).robots()
        self.assertEqual(err.kind, "NETWORK")
        self.assertLess(time.monotonic() - t0, 2.0)

    def test_bad_arguments(self):
        _, err = Client("ftp://x").robots()
        self.assertEqual(err.kind, "INVALID_ARGUMENT")
        _, err = self.client().pose("")
        self.assertEqual(err.kind, "INVALID_ARGUMENT")


if __name__ == "__main__":
    unittest.main(verbosity=2)
