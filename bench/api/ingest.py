#!/usr/bin/env python3
"""Ingest: N robots (default 4) replayed at nominal rates (200 Hz IMU, 20 Hz camera, 10 Hz GNSS,
5 Hz 1280x1024 sky images) into one skygvins-server. Passes when no sample was dropped, lost or
refused for capacity; prints the publish -> API-visible pose latency (median, p99) per robot, from
the server's skygvins_pose_latency_seconds summary (publisher wall clock in each sample header vs the
moment the pose became readable; same host clock).

usage: ingest.py --build BUILD [--dataset DIR | --scenario street01] [--robots 4] [--duration S]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from svc_common import Stack, children_cpu_seconds  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--dataset", help="existing dataset (default: simulate one at nominal rates)")
    ap.add_argument("--scenario", default="street01")
    ap.add_argument("--robots", type=int, default=4)
    ap.add_argument("--duration", type=float, default=30)
    ap.add_argument("--transport", default="shm", choices=["shm", "udp"])
    ap.add_argument("--replay-per-robot", action="store_true",
                    help="one replay process per robot (default: one process publishes every robot, decoding each "
                         "sky image once, so the load generator takes less of this 2-core machine from the server)")
    ap.add_argument("--smoke", action="store_true", help="only check that the benchmark runs (ctest)")
    ap.add_argument("--ingest", default="", help="server ingest settings, YAML flow mapping, e.g. '{watermark: false}'")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="skygvins_bench_ingest_") as work:
        dataset = a.dataset
        if not dataset:
            dataset = os.path.join(work, "data")
            subprocess.run([os.path.join(a.build, "tools", "skygvins", "skygvins"), "sim", "--scenario", a.scenario, "--seed", "7",
                            "--duration", str(a.duration + 2), "--sky-rate", "5", "--camera-rate", "20", "--gnss-rate", "10",
                            "--out", dataset, "--quiet"], check=True, timeout=600)
        stack = Stack(a.build, work, a.transport,
                      "robots: {max_robots: %d, stale_after_s: 2.0}\nestimator: {rig_file: %s/dataset.yaml}\n" % (a.robots, dataset)
                      + ("ingest: %s\n" % a.ingest if a.ingest else ""))
        cpu0 = children_cpu_seconds()
        try:
            stack.start_server()
            names = ["robot%d" % i for i in range(1, a.robots + 1)]
            if a.replay_per_robot:
                reps = [stack.start_replay(n, dataset, rate=1.0, duration=a.duration) for n in names]
            else:
                reps = [stack.start_replay(names, dataset, rate=1.0, duration=a.duration)]
            t0 = time.monotonic()
            for p in reps:
                p.wait(timeout=a.duration + 60)
            wall = time.monotonic() - t0
            replay_cpu = children_cpu_seconds() - cpu0
            time.sleep(1.0)  # let the workers drain
            m = stack.metrics()
            server_cpu = stack.server_cpu_seconds()
            load = os.getloadavg()
        finally:
            stack.stop()
        published = {n: -1 for n in names}
        for p in reps:
            with open(p.log_path) as f:
                for mm in re.finditer(r"replay: (\S+): published (\d+) samples", f.read()):
                    published[mm.group(1)] = int(mm.group(2))
    ok = True
    print("%d robots, %.0f s of data at nominal rates (200 Hz IMU, 20 Hz camera, 10 Hz GNSS, 5 Hz sky 1280x1024), %.1f s wall"
          % (a.robots, a.duration, wall))
    print("%-8s %10s %10s %8s %6s %8s %10s %10s %12s %12s" % ("robot", "published", "received", "dropped", "lost", "refused", "lat p50",
                                                           "lat p99", "sky transit", "sky lag"))
    print("CPU: server %.1f s, replay (%d process%s) %.1f s over %.1f s wall on %d cores (load average %.1f)"
          % (server_cpu or float("nan"), len(reps), "es" if len(reps) > 1 else "", replay_cpu, wall, os.cpu_count(), load[0]))
    for n in names:
        lab = '{robot="%s",stream="%s"}'
        # The replay's "published N samples" counts its timeline (sensor streams and ground truth);
        # broadcast ephemerides and ionosphere are written once before it and not counted there.
        streams = ("imu", "image", "features", "sky_image", "gnss_obs", "groundtruth")
        rec = sum(m.get(("skygvins_samples_received_total", lab % (n, s)), 0) for s in streams)
        streams += ("eph_kepler", "eph_glonass", "iono")
        drop = sum(m.get(("skygvins_samples_dropped_total", lab % (n, s)), 0) for s in streams)
        lost = sum(m.get(("skygvins_samples_lost_total", lab % (n, s)), 0) for s in streams)
        refused = sum(v for (k, l), v in m.items() if k == "skygvins_samples_rejected_total" and 'robot="%s"' % n in l
                      and ('reason="QUEUE_FULL"' in l or 'reason="LATE"' in l or 'reason="BUFFER_FULL"' in l))
        p50 = m.get(("skygvins_pose_latency_seconds", '{robot="%s",quantile="0.5"}' % n), float("nan"))
        p99 = m.get(("skygvins_pose_latency_seconds", '{robot="%s",quantile="0.99"}' % n), float("nan"))
        # Where lateness comes from: DDS delivery (publish -> reader) vs how far a sky image trailed
        # the robot's newest stamp when the worker took it (> reorder window: LATE).
        transit = m.get(("skygvins_stream_transit_max_seconds", lab % (n, "sky_image")), float("nan"))
        lag = m.get(("skygvins_stream_lag_max_seconds", lab % (n, "sky_image")), float("nan"))
        print("%-8s %10d %10d %8d %6d %8d %8.1f ms %8.1f ms %9.0f ms %9.0f ms" % (n, published[n], rec, drop, lost, refused, p50 * 1e3,
                                                                              p99 * 1e3, transit * 1e3, lag * 1e3))
        for (k, l), v in sorted(m.items()):
            if k == "skygvins_samples_rejected_total" and 'robot="%s"' % n in l and v:
                print("         rejected %s: %d" % (l, v))
            if k in ("skygvins_samples_lost_total", "skygvins_samples_dropped_total") and 'robot="%s"' % n in l and v:
                print("         %s %s: %d" % (k[len("skygvins_samples_"):-len("_total")], l, v))
        if drop or lost or refused or rec != published[n]:
            ok = False
    # Where the latency goes (server/robot.h PoseTrace): per stage the median, and the mean over the
    # slowest 1 % of poses, i.e. what the p99 is made of.
    stages = ("transit", "queue", "reorder", "feed", "visible")
    print("latency by stage, median | mean of the slowest 1 %% (ms):  %s" % "  ".join("%15s" % s for s in stages))
    for n in names:
        med = [m.get(("skygvins_pose_latency_stage_seconds", '{robot="%s",stage="%s"}' % (n, s)), float("nan")) for s in stages]
        slow = [m.get(("skygvins_pose_latency_slowest_stage_seconds", '{robot="%s",stage="%s"}' % (n, s)), float("nan"))
                for s in stages]
        print("%-50s %s" % (n, "  ".join("%6.1f | %6.1f" % (a * 1e3, b * 1e3) for a, b in zip(med, slow))))
    print("worker time per robot (s): estimator per stream, snapshots")
    for n in names:
        feed = {s: m.get(("skygvins_stream_feed_seconds_total", lab % (n, s)), 0.0) for s in ("imu", "features", "sky_image", "gnss_obs")}
        mx = {s: m.get(("skygvins_stream_feed_max_seconds", lab % (n, s)), 0.0) for s in feed}
        pub = m.get(("skygvins_worker_publish_seconds_total", '{robot="%s"}' % n), 0.0)
        print("%-8s %s  snapshots %.1f" % (n, "  ".join("%s %.1f (max %.0f ms)" % (s, feed[s], mx[s] * 1e3) for s in feed), pub))
    print("PASS: zero drops" if ok else "FAIL: samples dropped, lost or refused")
    return 0 if ok or a.smoke else 1


if __name__ == "__main__":
    sys.exit(main())
