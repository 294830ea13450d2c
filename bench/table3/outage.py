#!/usr/bin/env python3
"""GNSS outage check (issue 6): drop GNSS for 60 s in the middle of a run and check that

  1. the estimator keeps publishing global poses on VIO during the outage (>= 90 % of the camera
     frames), and its state is DEGRADED once GNSS is stale (never GNSS_VIO while it is absent);
  2. it re-anchors (state GNSS_VIO) within 10 GNSS epochs after GNSS returns;
  3. no pose jumps by more than 3 sigma around the return: the step between consecutive poses minus
     the velocity-predicted motion, against the claimed standard deviation (before the step).

Exit code 0 when all hold, 3 when one fails. Used by table3.py --outage and on its own:

usage: outage.py --skygvins BIN --dataset DIR [--mode gvins] [--t0 150] [--length 60] --work DIR
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys


def gnss_rate_hz(dataset):
    text = open(os.path.join(dataset, "dataset.yaml")).read()
    m = re.search(r"^gnss:\s*\n(?:\s+.*\n)*?\s+rate_hz:\s*([0-9.]+)", text, re.M)
    return float(m.group(1)) if m else 1.0


def check(skygvins, dataset, mode, t0, length, work, stale_s=3.0):
    os.makedirs(work, exist_ok=True)
    t1 = t0 + length
    states = os.path.join(work, f"outage_{mode}_states.csv")
    est = os.path.join(work, f"outage_{mode}.tum")
    cmd = [skygvins, "run", "--dataset", dataset, "--mode", mode, "--out", est, "--quiet", "--gnss-outage", str(t0),
           str(t1), "--states", states]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    with open(os.path.join(work, f"outage_{mode}_run.log"), "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout)
    if p.returncode != 0:
        return [f"{mode}: run failed: {p.stdout.strip()[-300:]}"], {}
    rows = []
    with open(states) as f:
        r = csv.reader(f)
        next(r)
        for row in r:
            rows.append((int(row[0]), row[1], row[2] == "1", [float(x) for x in row[3:6]], [float(x) for x in row[6:9]],
                         [float(x) for x in row[9:12]]))
    if not rows:
        return [f"{mode}: no poses"], {}
    start = rows[0][0]
    # The run's clock starts at the first IMU sample; poses start later (initialization). Use the
    # dataset's start for the outage window as cmd_run does (first IMU sample ~ dataset start).
    with open(os.path.join(dataset, "imu.csv")) as f:
        next(f)
        start = int(f.readline().split(",")[0])
    rel = lambda t: (t - start) * 1e-9
    fails = []
    during = [r for r in rows if t0 + stale_s + 0.5 <= rel(r[0]) < t1]
    span = [r for r in rows if t0 <= rel(r[0]) < t1]
    glob = sum(1 for r in span if r[2])
    expected = length * 10.0 * 0.9  # 10 Hz camera
    if glob < expected:
        fails.append(f"{mode}: only {glob} global poses during the {length:.0f} s outage (< {expected:.0f})")
    bad = [r for r in during if r[1] != "DEGRADED"]
    if not during or bad:
        fails.append(f"{mode}: state not DEGRADED during the outage ({len(bad)} of {len(during)} poses, first "
                     f"{bad[0][1] if bad else '-'})")
    if any(r[1] == "GNSS_VIO" for r in during):
        fails.append(f"{mode}: GNSS_VIO claimed while GNSS is absent")
    back = next((rel(r[0]) for r in rows if rel(r[0]) >= t1 and r[1] == "GNSS_VIO"), None)
    epochs = None if back is None else (back - t1) * gnss_rate_hz(dataset)
    if back is None or epochs > 10.0 + 1e-6:
        fails.append(f"{mode}: re-anchored {'never' if back is None else f'after {epochs:.1f} epochs'} (> 10)")
    worst, worst_t, worst_jump = 0.0, None, 0.0
    prev = None
    for r in rows:
        if not r[2]:
            prev = None
            continue
        if prev is not None and t1 - 1.0 <= rel(r[0]) <= t1 + 10.0:
            dt = (r[0] - prev[0]) * 1e-9
            jump = [r[3][k] - prev[3][k] - prev[4][k] * dt for k in range(3)]
            sigma = math.sqrt(sum(s * s for s in prev[5]))
            ratio = math.sqrt(sum(j * j for j in jump)) / sigma if sigma > 0 else float("inf")
            if ratio > worst:
                worst, worst_t, worst_jump = ratio, rel(r[0]), math.sqrt(sum(j * j for j in jump))
        prev = r
    if worst >= 3.0:
        fails.append(f"{mode}: jump of {worst_jump:.2f} m = {worst:.1f} sigma at {worst_t:.1f} s (>= 3)")
    info = {"reanchor_epochs": epochs, "worst_sigma": worst, "worst_jump_m": worst_jump,
            "sigma_at_return_m": next((math.sqrt(sum(s * s for s in r[5])) for r in rows if rel(r[0]) >= t1), None)}
    return fails, info


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skygvins", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--mode", default="gvins")
    ap.add_argument("--t0", type=float, default=150.0)
    ap.add_argument("--length", type=float, default=60.0)
    ap.add_argument("--work", default="outage_work")
    a = ap.parse_args()
    fails, info = check(a.skygvins, a.dataset, a.mode, a.t0, a.length, a.work)
    print(f"outage {a.t0:.0f}-{a.t0 + a.length:.0f} s, {a.mode}: " + ", ".join(
        f"{k} {v:.2f}" if isinstance(v, float) else f"{k} {v}" for k, v in info.items()))
    for f in fails:
        print("  FAIL " + f)
    return 0 if not fails else 3


if __name__ == "__main__":
    sys.exit(main())
