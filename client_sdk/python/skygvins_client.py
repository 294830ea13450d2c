"""Dependency-free Python client of the skygvins-server JSON API (standard library only).

Same calls as the C++ SDK: robots(), pose(id), satellites(id), groundtruth(id), health(id=None), stream().
Errors are values: every call returns (value, None) or (None, ApiError); nothing raises on a down,
slow or garbage-speaking server. Idempotent GETs retry on network errors, timeouts, 429 and 5xx
with exponential backoff and full jitter, honouring Retry-After.

    from skygvins_client import Client
    c = Client("http://127.0.0.1:8080", token="...")
    pose, err = c.pose("robot1")
"""
import http.client
import json
import random
import socket
import time
import urllib.parse

__all__ = ["Client", "ApiError"]


class ApiError:
    """kind: NETWORK, TIMEOUT, HTTP, PARSE or INVALID_ARGUMENT."""

    def __init__(self, kind, message, http_status=0, code=""):
        self.kind = kind
        self.message = message
        self.http_status = http_status
        self.code = code

    def __repr__(self):
        s = self.kind
        if self.http_status:
            s += " %d" % self.http_status
        if self.code:
            s += " " + self.code
        return "ApiError(%s: %s)" % (s, self.message)

    __str__ = __repr__


def _require(obj, path, fields):
    """Checks that obj is a dict with the given fields of the given types; returns an error text or None."""
    if not isinstance(obj, dict):
        return "%s: expected an object" % path
    for name, types in fields:
        if name not in obj:
            return "%s.%s: missing" % (path, name)
        v = obj[name]
        if isinstance(v, bool) and bool not in types:
            return "%s.%s: unexpected boolean" % (path, name)
        if not isinstance(v, types):
            return "%s.%s: expected %s" % (path, name, "/".join(t.__name__ for t in types))
    return None


_NUM = (int, float, type(None))
_POSE = [("robot_id", (str,)), ("t_ns", (int,)), ("age_s", _NUM), ("state", (str,)), ("valid", (bool,)),
         ("global", (bool,)), ("frame", (str,)), ("lla", (dict,)), ("p_ecef_m", (list,)), ("p_enu_m", (list,)),
         ("anchor_lla", (list,)), ("q_enu_body", (list,)), ("v_enu_mps", (list,)), ("covariance", (list,))]
_SAT = [("sat", (str,)), ("system", (str,)), ("prn", (int,)), ("az_deg", _NUM), ("el_deg", _NUM),
        ("in_image", (bool,)), ("u_px", _NUM), ("v_px", _NUM), ("verdict", (str,)), ("reason", (str,)),
        ("detail", (str,)), ("used", (bool,)), ("cn0_dbhz", _NUM), ("residual_m", _NUM)]
_HEALTH = [("robot_id", (str,)), ("level", (str,)), ("state", (str,)), ("waiting_for", (str,)),
           ("components", (list,))]


def _check_pose(p):
    return _require(p, "pose", _POSE)


def _check_sats(s):
    err = _require(s, "satellites", [("robot_id", (str,)), ("t_ns", (int,)), ("mask_valid", (bool,)),
                                     ("mask_reason", (str,)), ("satellites", (list,))])
    if err:
        return err
    for i, sat in enumerate(s["satellites"]):
        err = _require(sat, "satellites[%d]" % i, _SAT)
        if err:
            return err
    return None


def _check_truth(g):
    err = _require(g, "groundtruth", [("robot_id", (str,)), ("points", (list,))])
    if err:
        return err
    for i, q in enumerate(g["points"]):
        err = _require(q, "groundtruth.points[%d]" % i, [("t_ns", (int,)), ("p_ecef_m", (list,))])
        if err:
            return err
        if len(q["p_ecef_m"]) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in q["p_ecef_m"]):
            return ApiError("PARSE", "groundtruth.points[%d].p_ecef_m: expected 3 numbers" % i)
    return None


def _check_health(h):
    return _require(h, "health", _HEALTH)


def _check_service_health(h):
    return _require(h, "health", [("level", (str,)), ("uptime_s", _NUM), ("components", (list,)), ("robots", (list,))])


def _check_robots(r):
    err = _require(r, "", [("robots", (list,))])
    if err:
        return err
    for i, x in enumerate(r["robots"]):
        err = _require(x, "robots[%d]" % i, [("robot_id", (str,)), ("state", (str,)), ("level", (str,)),
                                              ("t_ns", (int,)), ("last_seen_s", _NUM)])
        if err:
            return err
    return None


class Client:
    def __init__(self, server_url, token="", timeout_s=5.0, max_attempts=3, backoff_initial_s=0.1,
                 backoff_max_s=2.0):
        self.server_url = server_url
        self.token = token
        self.timeout_s = timeout_s
        self.max_attempts = max(1, int(max_attempts))
        self.backoff_initial_s = backoff_initial_s
        self.backoff_max_s = backoff_max_s
        u = urllib.parse.urlsplit(server_url)
        self._host = u.hostname if u.scheme == "http" else None
        self._port = u.port or 80

    # ---- raw ------------------------------------------------------------------------------
    def _headers(self, accept="application/json"):
        h = {"Accept": accept}
        if self.token:
            h["Authorization"] = "Bearer " + self.token
        return h

    def _backoff(self, attempt):
        # Full jitter: uniform in [0, min(cap, base * 2^attempt)].
        return random.uniform(0, min(self.backoff_max_s, self.backoff_initial_s * (2 ** attempt)))

    def request(self, method, path, body=None, headers=None):
        """One request without retries: (status, headers dict, body bytes) or (None, None, ApiError)."""
        if not self._host:
            return None, None, ApiError("INVALID_ARGUMENT", "server_url must be http://host:port")
        conn = http.client.HTTPConnection(self._host, self._port, timeout=self.timeout_s)
        try:
            conn.request(method, path, body=body, headers=headers if headers is not None else self._headers())
            r = conn.getresponse()
            data = r.read()
            return r.status, {k.lower(): v for k, v in r.getheaders()}, data
        except socket.timeout as e:
            return None, None, ApiError("TIMEOUT", str(e) or "timed out")
        except (OSError, http.client.HTTPException) as e:
            return None, None, ApiError("NETWORK", "%s: %s" % (type(e).__name__, e))
        finally:
            conn.close()

    def get_raw(self, path):
        """GET with retries: (body bytes, None) or (None, ApiError)."""
        last = ApiError("NETWORK", "no attempt made")
        for attempt in range(self.max_attempts):
            if attempt > 0:
                time.sleep(self._backoff(attempt - 1))
            status, headers, data = self.request("GET", path)
            if status is None:
                last = data
            elif 200 <= status < 300:
                return data, None
            else:
                code, msg = "", "HTTP %d" % status
                try:
                    e = json.loads(data.decode("utf-8"))["error"]
                    code, msg = str(e["code"]), str(e.get("message", ""))
                except (ValueError, KeyError, TypeError, UnicodeDecodeError):
                    pass
                last = ApiError("HTTP", msg, status, code)
                if status == 429 and attempt + 1 < self.max_attempts:
                    try:
                        time.sleep(min(float(headers.get("retry-after", "0")), self.backoff_max_s))
                    except ValueError:
                        pass
            retry = last.kind in ("NETWORK", "TIMEOUT") or (last.kind == "HTTP" and (last.http_status == 429 or last.http_status >= 500))
            if not retry:
                break
        return None, last

    def _get_json(self, path, check):
        data, err = self.get_raw(path)
        if err:
            return None, err
        try:
            obj = json.loads(data.decode("utf-8"))
        except (ValueError, UnicodeDecodeError) as e:
            return None, ApiError("PARSE", "response is not valid JSON (%d bytes): %s" % (len(data), e))
        problem = check(obj)
        if problem:
            return None, ApiError("PARSE", problem)
        return obj, None

    # ---- API ------------------------------------------------------------------------------
    def robots(self):
        obj, err = self._get_json("/v1/robots", _check_robots)
        return (obj["robots"], None) if obj is not None else (None, err)

    def pose(self, robot_id):
        if not robot_id:
            return None, ApiError("INVALID_ARGUMENT", "robot id is empty")
        return self._get_json("/v1/robots/%s/pose" % urllib.parse.quote(robot_id, safe=""), _check_pose)

    def satellites(self, robot_id):
        if not robot_id:
            return None, ApiError("INVALID_ARGUMENT", "robot id is empty")
        return self._get_json("/v1/robots/%s/satellites" % urllib.parse.quote(robot_id, safe=""), _check_sats)

    def groundtruth(self, robot_id, since_ns=None):
        """Ground truth a replay published for the robot (ECEF points); 404 NO_GROUND_TRUTH if none."""
        if not robot_id:
            return None, ApiError("INVALID_ARGUMENT", "robot id is empty")
        q = "" if since_ns is None else "?since_ns=%d" % since_ns
        return self._get_json("/v1/robots/%s/groundtruth%s" % (urllib.parse.quote(robot_id, safe=""), q), _check_truth)

    def health(self, robot_id=None):
        if robot_id is None:
            return self._get_json("/v1/health", _check_service_health)
        return self._get_json("/v1/robots/%s/health" % urllib.parse.quote(robot_id, safe=""), _check_health)

    def stream(self, max_events=None, robot_id=None, timeout_s=None):
        """Yields (event_name, dict) from /v1/stream until max_events or timeout_s; errors as ('error', ApiError)."""
        if not self._host:
            yield "error", ApiError("INVALID_ARGUMENT", "server_url must be http://host:port")
            return
        path = "/v1/stream" + ("?robot=" + urllib.parse.quote(robot_id, safe="") if robot_id else "")
        deadline = time.monotonic() + timeout_s if timeout_s else None
        conn = http.client.HTTPConnection(self._host, self._port, timeout=max(2.0, self.timeout_s))
        try:
            conn.request("GET", path, headers=self._headers("text/event-stream"))
            r = conn.getresponse()
            if r.status != 200:
                yield "error", ApiError("HTTP", "stream refused", r.status)
                return
            event, data, n = "message", "", 0
            while True:
                if deadline and time.monotonic() > deadline:
                    return
                line = r.fp.readline(4 << 20)
                if not line:
                    yield "error", ApiError("NETWORK", "stream closed by server")
                    return
                line = line.decode("utf-8", "replace").rstrip("\r\n")
                if line == "":
                    if data:
                        try:
                            yield event, json.loads(data)
                        except ValueError as e:
                            yield "error", ApiError("PARSE", "bad event data: %s" % e)
                        n += 1
                        if max_events and n >= max_events:
                            return
                    event, data = "message", ""
                elif line.startswith("event:"):
                    event = line[6:].strip()
                elif line.startswith("data:"):
                    data += line[5:].lstrip(" ")
        except socket.timeout:
            yield "error", ApiError("TIMEOUT", "stream silent for too long")
        except (OSError, http.client.HTTPException) as e:
            yield "error", ApiError("NETWORK", str(e))
        finally:
            conn.close()
