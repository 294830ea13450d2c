#!/usr/bin/env python3
"""VIO scale and accelerometer bias over time (Python stdlib only).

    bench/vio/scale_over_time.py DATASET_DIR STATES_CSV [BIN_S=10]

STATES_CSV is `vio_run --states`. Per bin: sum |v_est| / sum |v_true| (v_true by central
differences of groundtruth.tum), the mean true speed and the mean estimated b_a, to be read
against DATASET_DIR/imu_bias_truth.csv. A scale that drifts while b_a is still wrong, as opposed
to one that is wrong from the first bin, tells a start-up problem from a tracking one.
"""
import bisect
import math
import sys

if len(sys.argv) < 3:
    sys.exit(__doc__)
d = sys.argv[1]; st = sys.argv[2]; binw = float(sys.argv[3]) if len(sys.argv) > 3 else 10.0
T = []; P = []
for line in open(d + '/groundtruth.tum'):
    f = line.split()
    if not f or f[0].startswith('#'): continue
    T.append(float(f[0])); P.append([float(x) for x in f[1:4]])
def vtrue(t):
    i = bisect.bisect_left(T, t); i = min(max(i, 1), len(T) - 2)
    dt = T[i + 1] - T[i - 1]
    return [(P[i + 1][k] - P[i - 1][k]) / dt for k in range(3)]
rows = []
lines = open(st).read().split('\n')[1:]
for l in lines:
    if not l: continue
    f = [float(x) for x in l.split(',')]
    rows.append((f[0] * 1e-9, f[1:4], f[4:7]))
t0 = T[0]
print('first state at %.2f s' % (rows[0][0] - t0))
b = rows[0][0]; acc = []
def flush(b, acc):
    se = sum(math.sqrt(sum(x * x for x in v)) for _, v, _, _ in acc)
    sg = sum(math.sqrt(sum(x * x for x in g)) for _, _, g, _ in acc)
    ba = [sum(a[k] for _, _, _, a in acc) / len(acc) for k in range(3)]
    print('%6.1f s  scale %.4f  |v| %.2f  ba %6.3f %6.3f %6.3f' % (b - t0, se / sg, sg / len(acc), *ba))
for t, v, ba in rows:
    if t >= b + binw:
        if acc: flush(b, acc)
        acc = []; b += binw * math.floor((t - b) / binw)
    acc.append((t, v, vtrue(t), ba))
if acc: flush(b, acc)
