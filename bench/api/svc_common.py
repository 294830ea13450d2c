"""Shared helpers of the service benchmarks: start skygvins-server and replays on 127.0.0.1 only."""
import http.client
import os
import random
import re
import secrets
import signal
import subprocess
import time


class Stack:
    def __init__(self, build, work, transport="shm", extra_config=""):
        self.build, self.work, self.transport = build, work, transport
        self.token = secrets.token_hex(16)
        self.domain = random.randint(1, 200)
        self.procs = []
        token_file = os.path.join(work, "token")
        with open(token_file, "w") as f:
            f.write(self.token + "\n")
        self.config = os.path.join(work, "server.yaml")
        with open(self.config, "w") as f:
            f.write("http: {host: 127.0.0.1, port: 0, threads: 8, max_sse_clients: 2, rate_limit_rps: 10000000,"
                    " rate_limit_burst: 10000000, keep_alive_max_requests: 1000000, web_root: '-'}\n"
                    "auth: {token_file: %s}\n"
                    "dds: {domain_id: %d, transport: %s, interfaces: [127.0.0.1]}\n%s"
                    % (token_file, self.domain, transport, extra_config))

    def start_server(self):
        self.server_log = open(os.path.join(self.work, "server.log"), "w")
        self.server = subprocess.Popen([os.path.join(self.build, "server", "skygvins-server"), "--config", self.config],
                                       stdout=subprocess.PIPE, stderr=self.server_log, text=True)
        self.procs.append(self.server)
        line = self.server.stdout.readline()
        if not line.startswith("listening on "):
            raise RuntimeError("server did not start: %r (log %s/server.log)" % (line, self.work))
        self.port = int(line.rsplit(":", 1)[1])
        return self.port

    def start_replay(self, robot, dataset, rate=1.0, duration=None, loop=False):
        log = open(os.path.join(self.work, "replay_%s.log" % robot), "w")
        cmd = [os.path.join(self.build, "tools", "skygvins", "skygvins"), "replay", "--dataset", dataset, "--robot-id", robot,
               "--rate", str(rate), "--domain", str(self.domain), "--transport", self.transport, "--interface", "127.0.0.1"]
        if duration is not None:
            cmd += ["--duration", str(duration)]
        if loop:
            cmd.append("--loop")
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        p.log_path = os.path.join(self.work, "replay_%s.log" % robot)
        self.procs.append(p)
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


def wait_for(fn, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = fn()
        if v:
            return v
        time.sleep(0.2)
    raise RuntimeError("timed out waiting for " + what)
