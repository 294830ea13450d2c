#!/usr/bin/env python3
"""The paper's Table 3 (ATE RMSE, metres) on the four simulated scenarios, plus NLOS bookkeeping.

For every scenario: simulate (or reuse) a dataset, run `skygvins run` in every mode, evaluate with
`skygvins eval` (no alignment for GNSS modes, se3 for vio, as the paper), and compare the sky
verdicts with the simulator's labels (gnss_truth.csv: NLOS positive). Then check the claims of
issue 6 and say which hold.

Modes are the command's (vio, gvins, skygvins-otsu, skygvins-local, skygvins-ours) plus ablation
rows written MODE+TOKEN...: +fde / +nofde turn our chi-square fault exclusion on/off, +robust /
+norobust our Huber loss on GNSS factors (neither is in GVINS). `gvins+robust+fde` is GVINS with
our additions but without the sky mask, so skygvins-otsu against it is the sky mask's own gain;
`skygvins-otsu+norobust+nofde` is the paper's Sky-GVINS literally (GVINS + the sky mask only).
+truthmask runs a sky mode on the simulator's truth masks (sky_gt/ in place of sky/, through a view
of the dataset made of symlinks): `skygvins-otsu+truthmask` is the ceiling of any segmentation.
(A truth mask is 255 where sky: with over 80 % sky, in open areas, the degeneracy check calls it
SATURATED and those epochs fall back to the elevation mask: street01 seed 4 uses 168 of 5333
satellite epochs fewer in its open first 20 s. The ceiling is that much pessimistic.)
The issue's claims are checked on the command's modes; ablation rows are reported.

usage: table3.py --skygvins BUILD/tools/skygvins/skygvins [--seed 1] [--duration 360]
                 [--work DIR] [--scenarios street01,...] [--modes ...] [--reuse] [--no-check]
                 [--datasets DIR] [--jobs N]
                 [--outage T0]   # also the 60 s GNSS outage check (outage.py) on street01 from T0 s
"""
import argparse
import concurrent.futures
import csv
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import outage  # noqa: E402

SCENARIOS = ["street01", "street02", "street03", "bridge01"]
MODES = ["vio", "gvins", "gvins+robust+fde", "skygvins-local", "skygvins-otsu", "skygvins-ours"]
COMMAND_MODES = ["vio", "gvins", "skygvins-local", "skygvins-otsu", "skygvins-ours"]
LABEL = {"vio": "VIO (VINS-Mono role)", "gvins": "GVINS (elevation mask)", "skygvins-local": "Sky-GVINS(L)",
         "skygvins-otsu": "Sky-GVINS(O)", "skygvins-ours": "Sky-GVINS(ours)",
         "gvins+robust+fde": "  ablation: GVINS+Huber+FDE", "skygvins-otsu+norobust+nofde": "  ablation: (O) mask only",
         "skygvins-otsu+truthmask": "  ceiling: (O) truth mask"}
TOKENS = {"fde": "gnss.fault_exclusion=true", "nofde": "gnss.fault_exclusion=false",
          "robust": "gnss.robust_loss=true", "norobust": "gnss.robust_loss=false",
          "truthmask": None}  # not an option: the run reads a view of the dataset (truth_mask_view)


def mode_args(spec):
    """'gvins+robust+fde' -> ['--mode', 'gvins', '--set', 'gnss.robust_loss=true', ...]."""
    base, *tokens = spec.split("+")
    args = ["--mode", base]
    for t in tokens:
        if t not in TOKENS:
            raise SystemExit(f"mode '{spec}': unknown ablation token '+{t}' (known: {', '.join(TOKENS)})")
        if TOKENS[t] is not None:
            args += ["--set", TOKENS[t]]
    if "truthmask" in tokens and not base.startswith("skygvins"):
        raise SystemExit(f"mode '{spec}': +truthmask needs a sky mode (skygvins-*)")
    return args


def truth_mask_view(ds, view):
    """A view of dataset ds whose sky/ is its truth masks sky_gt/ (symlinks; ds is not touched)."""
    if not os.path.isdir(os.path.join(ds, "sky_gt")):
        raise SystemExit(f"{ds}: no sky_gt/ folder (truth masks), needed by +truthmask")
    os.makedirs(view, exist_ok=True)
    for name in os.listdir(ds):
        link = os.path.join(view, name)
        target = os.path.abspath(os.path.join(ds, "sky_gt" if name == "sky" else name))
        if os.path.islink(link):
            os.remove(link)
        os.symlink(target, link)
    return view


def file_tag(spec):
    return spec.replace("+", "_")


def run(cmd, log):
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout)
    return p.returncode, p.stdout, time.time() - t0


def ate_rmse(text):
    m = re.search(r"^ATE\s+rmse\s+([0-9.eE+-]+)", text, re.M)
    return float(m.group(1)) if m else None


def nlos_stats(sats_csv, truth_csv):
    truth = {}
    with open(truth_csv) as f:
        r = csv.reader(f)
        next(r)
        for row in r:
            truth[(int(row[0]), row[1])] = row[2]
    tp = fp = fn = tn = unknown = 0
    with open(sats_csv) as f:
        r = csv.reader(f)
        next(r)
        for row in r:
            lab = truth.get((int(row[0]), row[1]))
            if lab not in ("LOS", "NLOS"):
                continue
            v = row[2]
            if v == "UNKNOWN":
                unknown += 1
            elif v == "NLOS":
                tp += lab == "NLOS"
                fp += lab == "LOS"
            else:
                fn += lab == "NLOS"
                tn += lab == "LOS"
    prec = tp / (tp + fp) if tp + fp else float("nan")
    rec = tp / (tp + fn) if tp + fn else float("nan")
    return prec, rec, unknown, tp + fp + fn + tn


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skygvins", required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=360.0)
    ap.add_argument("--work", default="table3_work")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--modes", default=",".join(MODES))
    ap.add_argument("--datasets", default="", help="folder holding <scenario>/ datasets to use as they are")
    ap.add_argument("--reuse", action="store_true", help="reuse datasets already in --work")
    ap.add_argument("--no-check", action="store_true", help="print the table only (smoke runs)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (each run is single-threaded)")
    ap.add_argument("--outage", type=float, default=-1.0,
                    help="also run the 60 s GNSS outage check on street01 starting T0 s in (GNSS modes)")
    a = ap.parse_args()
    scenarios = [s for s in a.scenarios.split(",") if s]
    modes = [m for m in a.modes.split(",") if m]
    for m in modes:
        mode_args(m)  # fail early on a bad spec
    os.makedirs(a.work, exist_ok=True)
    ate, nlos, speed = {}, {}, {}

    def dataset_of(sc):
        return os.path.join(a.datasets, sc) if a.datasets else os.path.join(a.work, f"{sc}_seed{a.seed}")

    def simulate(sc):
        ds = dataset_of(sc)
        if a.datasets or (a.reuse and os.path.exists(os.path.join(ds, "dataset.yaml"))):
            return sc, 0, ""
        rc, out, _ = run([a.skygvins, "sim", "--scenario", sc, "--seed", str(a.seed), "--duration",
                          str(a.duration), "--out", ds, "--quiet"], os.path.join(a.work, f"{sc}_sim.log"))
        return sc, rc, out

    def run_one(sc, mode):
        ds = dataset_of(sc)
        tag = file_tag(mode)
        est = os.path.join(a.work, f"{sc}_{tag}.tum")
        sats = os.path.join(a.work, f"{sc}_{tag}_sats.csv")
        run_ds = ds
        if "truthmask" in mode.split("+")[1:]:
            run_ds = truth_mask_view(ds, os.path.join(a.work, f"{sc}_{tag}_view"))  # one per run: jobs in parallel
        cmd = [a.skygvins, "run", "--dataset", run_ds] + mode_args(mode) + ["--out", est, "--quiet"]
        if mode != "vio":
            cmd += ["--sats", sats]
        rc, out, wall = run(cmd, os.path.join(a.work, f"{sc}_{tag}_run.log"))
        # Speed on one core: process CPU time (the machine is shared, wall time is not the
        # estimator's); the wall-clock figure is in the run log.
        m = re.search(r"([0-9.]+)x real time on one core", out) or re.search(r"([0-9.]+)x real time", out)
        sp = float(m.group(1)) if m else None
        if rc != 0:
            print(f"{sc} {mode}: run failed (see {a.work}/{sc}_{tag}_run.log): {out.strip()[-300:]}", file=sys.stderr)
            return sc, mode, None, sp, None
        align = "se3" if mode == "vio" else "none"
        rc, out, _ = run([a.skygvins, "eval", "--gt", os.path.join(ds, "groundtruth.tum"), "--est", est,
                          "--align", align], os.path.join(a.work, f"{sc}_{tag}_eval.log"))
        st = None
        truth = os.path.join(ds, "gnss_truth.csv")
        if mode.startswith("skygvins") and os.path.exists(truth) and os.path.exists(sats):
            st = nlos_stats(sats, truth)
        return sc, mode, ate_rmse(out) if rc == 0 else None, sp, st

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        for sc, rc, out in pool.map(simulate, scenarios):
            if rc != 0:
                print(f"{sc}: simulation failed:\n{out}", file=sys.stderr)
                return 1
        # Mode-major, in the order given: the first modes of every scenario finish first.
        jobs = [pool.submit(run_one, sc, mode) for mode in modes for sc in scenarios]
        for j in concurrent.futures.as_completed(jobs):
            sc, mode, v, sp, st = j.result()
            ate[(sc, mode)] = v
            speed[(sc, mode)] = sp
            if st is not None:
                nlos[(sc, mode)] = st
            # Progress (long runs): one line per finished run.
            print(f"done {sc} {mode}: ATE {v if v is None else round(v, 3)} m, {sp}x real time"
                  + (f", NLOS precision {st[0]:.2f} recall {st[1]:.2f}" if st else ""), flush=True)

    def fmt(v):
        return "   -   " if v is None else f"{v:7.2f}"

    print(f"\nTable 3: ATE RMSE (m), seed {a.seed}, {a.duration:.0f} s; GNSS modes unaligned, vio se3")
    print(f"{'method':26s}" + "".join(f"{s:>10s}" for s in scenarios))
    for mode in modes:
        print(f"{LABEL.get(mode, mode):26s}" + "".join(f"{fmt(ate.get((s, mode))):>10s}" for s in scenarios))
    if nlos:
        print("\nNLOS verdicts vs simulator labels (NLOS positive): precision / recall (UNKNOWN, n)")
        for mode in modes:
            if not mode.startswith("skygvins"):
                continue
            cells = []
            for s in scenarios:
                st = nlos.get((s, mode))
                cells.append("      -      " if st is None else f"{st[0]:.2f}/{st[1]:.2f} ({st[2]},{st[3]})")
            print(f"{LABEL.get(mode, mode):26s}" + "  ".join(f"{c:>20s}" for c in cells))
    print("\nspeed (x real time on one core, CPU time):")
    for mode in modes:
        print(f"{LABEL.get(mode, mode):26s}" + "".join(
            f"{(f'{speed[(s, mode)]:.1f}x' if speed.get((s, mode)) is not None else '-'):>10s}" for s in scenarios))
    # The sky mask's own contribution: skygvins-otsu against GVINS with the same additions.
    for s in scenarios:
        g, r, o = ate.get((s, "gvins")), ate.get((s, "gvins+robust+fde")), ate.get((s, "skygvins-otsu"))
        if g and o:
            line = f"  {s}: skygvins-otsu vs gvins {100 * (o - g) / g:+.0f} %"
            if r:
                line += f"; vs gvins+robust+fde (sky mask alone) {100 * (o - r) / r:+.0f} %; " \
                        f"robust+fde alone vs gvins {100 * (r - g) / g:+.0f} %"
            c = ate.get((s, "skygvins-otsu+truthmask"))
            if c:
                line += f"; vs its truth-mask ceiling {100 * (o - c) / c:+.0f} %"
            print(line)
    fails = []
    if a.outage >= 0 and "street01" in scenarios:
        ds = os.path.join(a.datasets, "street01") if a.datasets else os.path.join(a.work, f"street01_seed{a.seed}")
        print(f"\nGNSS outage {a.outage:.0f}-{a.outage + 60:.0f} s on street01 (DEGRADED on VIO, re-anchor <= 10 epochs, "
              "no jump >= 3 sigma):")
        for mode in modes:
            if mode == "vio" or "+" in mode:
                continue
            f, info = outage.check(a.skygvins, ds, mode, a.outage, 60.0, a.work)
            print(f"  {mode:16s} " + ("ok  " if not f else "FAIL") + "  " + ", ".join(
                f"{k} {v:.2f}" if isinstance(v, float) else f"{k} {v}" for k, v in info.items()))
            fails += f
    if a.no_check:
        for f in fails:
            print("  FAIL " + f)
        return 0

    def get(s, m):
        return ate.get((s, m))

    for s in ("street01", "street02"):
        g, o = get(s, "gvins"), get(s, "skygvins-otsu")
        if s in scenarios and (g is None or o is None or not o <= 0.7 * g):
            fails.append(f"{s}: skygvins-otsu {fmt(o).strip()} not >= 30 % better than gvins {fmt(g).strip()}")
    for s in ("street03", "bridge01"):
        g, o = get(s, "gvins"), get(s, "skygvins-otsu")
        if s in scenarios and (g is None or o is None or not o <= 1.05 * g):
            fails.append(f"{s}: skygvins-otsu {fmt(o).strip()} not within 5 % of gvins {fmt(g).strip()}")
    if a.duration > 300:
        for s in scenarios:
            v = get(s, "vio")
            for m in modes:
                if m in COMMAND_MODES and m != "vio" and (get(s, m) is None or v is None or not get(s, m) < v):
                    fails.append(f"{s}: {m} {fmt(get(s, m)).strip()} does not beat vio {fmt(v).strip()}")
    for (s, m), x in speed.items():
        if s == "street01" and m in COMMAND_MODES and (x is None or x < 5.0):
            fails.append(f"street01/{m}: {x} x real time < 5x")
    print("\nclaims: " + ("all hold" if not fails else f"{len(fails)} fail"))
    for f in fails:
        print("  FAIL " + f)
    return 0 if not fails else 3


if __name__ == "__main__":
    sys.exit(main())
