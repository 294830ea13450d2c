#!/usr/bin/env python3
"""API throughput: wrk on GET /v1/robots/{id}/pose of skygvins-server vs nginx serving a static
JSON file of the same size, same machine, same run, 10 connections. Prints both rates and the
ratio; exits 1 if the ratio is below --min-ratio (0.5).

usage: pose_throughput.py --build BUILD --dataset DIR [--duration S] [--connections N] [--min-ratio R]
"""
import argparse
import os
import re
import socket
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from svc_common import Stack, wait_for  # noqa: E402


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def wrk(url, token, duration, connections, threads):
    out = subprocess.run(["wrk", "-t%d" % threads, "-c%d" % connections, "-d%ds" % duration, "--latency",
                          "-H", "Authorization: Bearer " + token, url], capture_output=True, text=True, timeout=duration + 30)
    m = re.search(r"Requests/sec:\s+([\d.]+)", out.stdout)
    if out.returncode != 0 or not m:
        raise RuntimeError("wrk failed: " + out.stdout + out.stderr)
    non2xx = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", out.stdout)
    # "Latency Distribution" rows ("     50%    1.23ms"); the stats table also has "NN.50%" cells.
    p50 = re.search(r"^\s+50%\s+(\S+)", out.stdout, re.M)
    p99 = re.search(r"^\s+99%\s+(\S+)", out.stdout, re.M)
    return float(m.group(1)), int(non2xx.group(1)) if non2xx else 0, p50.group(1) if p50 else "?", p99.group(1) if p99 else "?"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--duration", type=int, default=10)
    ap.add_argument("--connections", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--min-ratio", type=float, default=0.5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="skygvins_bench_api_") as work:
        stack = Stack(a.build, work)
        nginx = None
        try:
            stack.start_server()
            stack.start_replay("bench1", a.dataset, rate=1.0, loop=True)
            wait_for(lambda: stack.get("/v1/robots/bench1/pose")[0] == 200, 30, "robot bench1")
            _, body = stack.get("/v1/robots/bench1/pose")
            # The peer: nginx serving the same bytes as a static file, on loopback.
            root = os.path.join(work, "www")
            os.makedirs(root)
            os.chmod(work, 0o755)  # nginx workers started by root run as an unprivileged user
            os.chmod(root, 0o755)
            with open(os.path.join(root, "pose.json"), "wb") as f:
                f.write(body)
            port = free_port()
            conf = os.path.join(work, "nginx.conf")
            with open(conf, "w") as f:
                f.write("worker_processes 2;\npid %s/nginx.pid;\nerror_log %s/nginx_error.log;\n"
                        "events { worker_connections 256; }\n"
                        "http { access_log off; keepalive_requests 1000000; default_type application/json;\n"
                        "  client_body_temp_path %s/tmp; proxy_temp_path %s/tmp; fastcgi_temp_path %s/tmp;"
                        " uwsgi_temp_path %s/tmp; scgi_temp_path %s/tmp;\n"
                        "  server { listen 127.0.0.1:%d; root %s; } }\n" % ((work,) * 7 + (port, root)))
            os.makedirs(os.path.join(work, "tmp"))
            nginx = subprocess.Popen(["nginx", "-c", conf, "-p", work + "/", "-g", "daemon off;"],
                                     stderr=open(os.path.join(work, "nginx.log"), "w"))
            wait_for(lambda: subprocess.run(["curl", "-sf", "-o", "/dev/null", "http://127.0.0.1:%d/pose.json" % port]).returncode == 0
                     if os.path.exists("/usr/bin/curl") else True, 10,
                     "nginx (log: %s)" % open(os.path.join(work, "nginx.log")).read()[-300:])
            srv = wrk("http://127.0.0.1:%d/v1/robots/bench1/pose" % stack.port, stack.token, a.duration, a.connections, a.threads)
            ngx = wrk("http://127.0.0.1:%d/pose.json" % port, stack.token, a.duration, a.connections, a.threads)
        finally:
            if nginx:
                nginx.terminate()
                nginx.wait(timeout=10)
            stack.stop()
    ratio = srv[0] / ngx[0]
    print("pose body: %d bytes, %d connections, %d s each" % (len(body), a.connections, a.duration))
    print("skygvins-server  %10.0f req/s  non-2xx %d  p50 %s  p99 %s" % srv)
    print("nginx (static)   %10.0f req/s  non-2xx %d  p50 %s  p99 %s" % ngx)
    print("ratio server/nginx = %.2f (required >= %.2f)" % (ratio, a.min_ratio))
    if srv[1] or ngx[1]:
        print("FAIL: non-2xx responses")
        return 1
    return 0 if ratio >= a.min_ratio else 1


if __name__ == "__main__":
    sys.exit(main())
