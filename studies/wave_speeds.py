#!/usr/bin/env python3
"""Wave speeds WG4 to WG8 of run folders, four ways (sph-host/src/analysis/metrics.rs defines them;
`summary.csv` reports them for runs made since they were added): from the crests' times, the
zero down-crossings after the crests, the half-height up-crossings (each gauge's own crest),
and the lag that best overlays WG4's leading wave on WG8.

Usage: studies/wave_speeds.py RUN_DIR [RUN_DIR ...]   (each with a gauges.csv of WG1-WG8)
"""
import csv
import sys

DIST = 0.4  # WG4 to WG8 [m]


def load(path):
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    r = csv.reader(rows)
    next(r)
    t, e4, e8 = [], [], []
    for row in r:
        t.append(float(row[0]))
        e4.append(float(row[4]))
        e8.append(float(row[8]))
    return t, e4, e8


def crest(t, e):
    k = max(range(len(e)), key=lambda i: e[i])
    if 0 < k < len(e) - 1:
        m, c, p = e[k - 1], e[k], e[k + 1]
        den = m - 2 * c + p
        if den < 0:
            return t[k] + max(-1, min(1, 0.5 * (m - p) / den)) * 0.5 * (t[k + 1] - t[k - 1]), c, k
    return t[k], e[k], k


def up(t, e, level):
    for k in range(1, len(e)):
        if e[k - 1] < level <= e[k]:
            return t[k - 1] + (t[k] - t[k - 1]) * (level - e[k - 1]) / (e[k] - e[k - 1])
    return None


def down_after(t, e, k0):
    for k in range(k0 + 1, len(e)):
        if e[k - 1] > 0 >= e[k]:
            return t[k - 1] + (t[k] - t[k - 1]) * e[k - 1] / (e[k - 1] - e[k])
    return None


def at(t, e, x):
    lo, hi = 0, len(t) - 1
    if x <= t[0] or x >= t[-1]:
        return 0.0
    while hi - lo > 1:
        m = (lo + hi) // 2
        if t[m] <= x:
            lo = m
        else:
            hi = m
    return e[lo] + (e[hi] - e[lo]) * (x - t[lo]) / (t[hi] - t[lo])


def best_lag(t, a, b, t0, t1, max_lag=1.0, step=1e-4):
    idx = [i for i in range(len(t)) if t0 <= t[i] <= t1]
    n = int(max_lag / step)
    s = [sum(a[i] * at(t, b, t[i] + j * step) for i in idx) for j in range(n + 1)]
    j = max(range(n + 1), key=lambda i: s[i])
    lag = j * step
    if 0 < j < n:
        den = s[j - 1] - 2 * s[j] + s[j + 1]
        if den < 0:
            lag += max(-1, min(1, 0.5 * (s[j - 1] - s[j + 1]) / den)) * step
    return lag


print("run,crests,zero_down_crossings,half_height,xcorr")
for run in sys.argv[1:]:
    t, e4, e8 = load(f"{run}/gauges.csv")
    c4, c8 = crest(t, e4), crest(t, e8)
    z4, z8 = down_after(t, e4, c4[2]), down_after(t, e8, c8[2])
    h4, h8 = up(t, e4, 0.5 * c4[1]), up(t, e8, 0.5 * c8[1])
    lag = best_lag(t, e4, e8, h4 - 0.1, z4)
    sp = lambda a, b: f"{DIST / (b - a):.3f}" if a is not None and b is not None and b > a else "nan"
    print(f"{run},{sp(c4[0], c8[0])},{sp(z4, z8)},{sp(h4, h8)},{DIST / lag:.3f}")
