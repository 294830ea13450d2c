#!/usr/bin/env python3
"""VIO roll/pitch error over time (Python stdlib only).

    bench/vio/tilt_over_time.py DATASET_DIR EST_TUM [BIN_S=10] [STATES_CSV]

Per bin: mean and max of the tilt error, the angle between the estimated and the true gravity
direction in the body frame (acos of R_est^T z . R_true^T z). It is independent of yaw and of any
trajectory alignment: a VIO's roll/pitch is absolute. Truth from DATASET_DIR/groundtruth.tum
(nearest stamp). Issue 6 reads it against the sky mask: 1 deg is about 9 px at the sky camera.
With STATES_CSV (`vio_run --states`, column tilt_sigma_deg) it also prints the mean roll/pitch
1-sigma the window claims in each bin: an honest estimator has error/sigma around 1, not 5.
"""
import bisect
import math
import sys

if len(sys.argv) < 3:
    sys.exit(__doc__)
d = sys.argv[1]; est = sys.argv[2]; binw = float(sys.argv[3]) if len(sys.argv) > 3 else 10.0
sigma = {}  # ms stamp -> claimed tilt sigma (deg)
if len(sys.argv) > 4:
    lines = open(sys.argv[4]).read().split('\n')
    col = lines[0].split(',').index('tilt_sigma_deg')
    for l in lines[1:]:
        if l: f = l.split(','); sigma[round(int(f[0]) / 1e6)] = float(f[col])

def read_tum(path):
    out = []
    for line in open(path):
        f = line.split()
        if not f or f[0].startswith('#'): continue
        out.append((float(f[0]), [float(x) for x in f[4:8]]))
    return out

def body_up(q):  # R^T z for q = (x, y, z, w), R body to world: third row of R
    x, y, z, w = q
    return (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))

gt = read_tum(d + '/groundtruth.tum'); gt_t = [t for t, _ in gt]
rows = []
for t, q in read_tum(est):
    i = bisect.bisect_left(gt_t, t)
    if i >= len(gt_t): i = len(gt_t) - 1
    if i > 0 and abs(gt_t[i - 1] - t) < abs(gt_t[i] - t): i -= 1
    a, b = body_up(q), body_up(gt[i][1])
    c = max(-1.0, min(1.0, sum(a[k] * b[k] for k in range(3))))
    rows.append((t, math.degrees(math.acos(c)), sigma.get(round(t * 1e3))))
if not rows: sys.exit('no poses in ' + est)
t0 = gt_t[0]; b0 = rows[0][0]; acc = []; sig = []
print('bin start (s)  tilt error mean / max (deg)' + ('   claimed sigma mean (deg)' if sigma else ''))
for t, e, s in rows + [(float('inf'), 0.0, None)]:
    if t >= b0 + binw:
        if acc:
            extra = '   %.3f' % (sum(sig) / len(sig)) if sig else ''
            print('%8.1f       %.3f / %.3f%s' % (b0 - t0, sum(acc) / len(acc), max(acc), extra))
        if t == float('inf'): break
        acc = []; sig = []; b0 += binw * math.floor((t - b0) / binw)
    acc.append(e)
    if s is not None: sig.append(s)
