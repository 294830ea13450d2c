"""The one place that starts skygvins-server and `skygvins replay` as child processes, on 127.0.0.1
only (HTTP on a free port, Fast DDS on shared memory or loopback UDP in a random domain).
Used by the service benchmarks (bench/api) and the integration test (tests/integration).
"""
import http.client
import os
import random
import re
import resource
import secrets
import signal
import subprocess
import time

# Fast DDS maps domain d to UDP ports 7400 + 250 d + {0, 1} (multicast) and + {10, 11} + 2 p for
# participant id p (RTPS 2.2 section 9.6.1.1); shared-memory ports use the same numbers. Domains
# 1..100 keep every such port (p < 32) below 32768, out of the kernel's ephemeral range
# (net.ipv4.ip_local_port_range 32768-60999): there any process's outgoing UDP socket, e.g. another
# DDS participant's sender, may already hold the port a new participant needs, which pushes it to
# a participant id discovery may not reach. pick_domain() also skips a domain whose first
# participant ports are in use here (another run on this host uses it).
DOMAIN_MIN, DOMAIN_MAX = 1, 100


def _udp_port_free(port):
    import socket
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.bind(("127.0.0.1", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


def pick_domain(rng=random):
    """A random domain id in 1..100 whose first participants' unicast ports (UDP or shared memory)
    are not in use on this host (a domain another process uses right now)."""
    for _ in range(50):
        d = rng.randint(DOMAIN_MIN, DOMAIN_MAX)
        ports = [7400 + 250 * d + 10 + 2 * p + k for p in range(4) for k in (0, 1)]
        # Shared-memory ports are files named after the same numbers.
        if all(_udp_port_free(port) and not os.path.exists("/dev/shm/fastrtps_port%d" % port) for port in ports):
            return d
    return rng.randint(DOMAIN_MIN, DOMAIN_MAX)


def proc_cpu_seconds(pid):
    """user + system CPU seconds of a running process (all its threads), None once it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def children_cpu_seconds():
    """user + system CPU seconds of every child process waited for so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


class Stack:
    """skygvins-server plus replays; everything is stopped in stop().

    http: overrides of the http config keys (defaults suit benchmarks: no rate limit);
    extra_config: more YAML sections (robots, estimator, ingest)."""

    def __init__(self, build, work, transport="shm", extra_config="", http=None, domain=None):
        self.build, self.work, self.transport = build, work, transport
        self.token = secrets.token_hex(16)
        self.domain = domain if domain is not None else pick_domain()
        self.procs = []
        self.logs = []
        self.replays = {}
        self.server = None
        token_file = os.path.join(work, "token")
        with open(token_file, "w") as f:
            f.write(self.token + "\n")
        os.chmod(token_file, 0o600)
        h = {"host": "127.0.0.1", "port": 0, "threads": 8, "max_sse_clients": 2, "rate_limit_rps": 10000000,
             "rate_limit_burst": 10000000, "keep_alive_max_requests": 1000000, "web_root": "'-'"}
        h.update(http or {})
        self.config = os.path.join(work, "server.yaml")
        with open(self.config, "w") as f:
            f.write("http: {%s}\n" % ", ".join("%s: %s" % kv for kv in h.items()))
            f.write("auth: {token_file: %s}\n" % token_file)
            f.write("dds: {domain_id: %d, transport: %s, interfaces: [127.0.0.1]}\n" % (self.domain, transport))
            f.write(extra_config)

    def start_server(self):
        self.server_log = open(os.path.join(self.work, "server.log"), "w")
        self.logs.append(self.server_log)
        self.server = subprocess.Popen([os.path.join(self.build, "server", "skygvins-server"), "--config", self.config],
                                       stdout=subprocess.PIPE, stderr=self.server_log, text=True)
        self.procs.append(self.server)
        line = self.server.stdout.readline()
        if not line.startswith("listening on "):
            raise RuntimeError("server did not start: %r (log %s/server.log)" % (line, self.work))
        self.url = line.split()[-1]
        self.port = int(self.url.rsplit(":", 1)[1])
        return self.port

    def start_replay(self, robot, dataset, rate=1.0, duration=None, loop=False, wait_subscriber=10):
        """robot: one id, or a list of ids published by one process (same data, own writers)."""
        robots = [robot] if isinstance(robot, str) else list(robot)
        log_path = os.path.join(self.work, "replay_%s.log" % robots[0])
        log = open(log_path, "w")
        self.logs.append(log)
        cmd = [os.path.join(self.build, "tools", "skygvins", "skygvins"), "replay", "--dataset", dataset]
        for r in robots:
            cmd += ["--robot-id", r]
        cmd += ["--rate", str(rate), "--domain", str(self.domain), "--transport", self.transport, "--interface", "127.0.0.1",
                "--wait-subscriber", str(wait_subscriber)]
        if duration is not None:
            cmd += ["--duration", str(duration)]
        if loop:
            cmd.append("--loop")
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        p.log_path = log_path
        self.procs.append(p)
        for r in robots:
            self.replays[r] = p
        return p

    def get(self, path):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        try:
            c.request("GET", path, headers={"Authorization": "Bearer " + self.token})
            r = c.getresponse()
            return r.status, r.read()
        finally:
            c.close()

    def metrics(self):
        status, body = self.get("/metrics")
        if status != 200:
            raise RuntimeError("/metrics: HTTP %d" % status)
        out = {}
        for line in body.decode().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            m = re.match(r"^(\w+)(\{[^}]*\})?\s+(\S+)$", line)
            if m:
                out[(m.group(1), m.group(2) or "")] = float(m.group(3))
        return out

    def server_cpu_seconds(self):
        return proc_cpu_seconds(self.server.pid) if self.server else None

    def stop(self):
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for f in self.logs:
            f.close()
        if self.server is not None and self.server.stdout is not None:
            self.server.stdout.close()


def wait_for(fn, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = fn()
        if v:
            return v
        time.sleep(0.2)
    raise RuntimeError("timed out waiting for " + what)
