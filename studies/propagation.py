#!/usr/bin/env python3
"""The propagation study's table (docs/reports/validation.md, propagation): SPH gauges against linear
theory for cases/propagation.toml.

For each resolution RUNS/wave_<ppd>/gauges.csv (and its still-water control
RUNS/still_<ppd>/gauges.csv, the same case with the plate off) and each gauge:
  crest      the series' maximum over the record (no reflection reaches a gauge before t_end),
             raw and with the control's drift subtracted, over linear theory's crest;
  rms        RMS over the record of SPH minus linear theory (drift subtracted), over the linear
             crest;
  t50        the first time the series reaches half its own crest (linearly interpolated),
             SPH minus linear theory [ms].
Linear theory: docs/refdata/uplift/propagation_linear.csv. Plain Python, no packages.

  studies/propagation.py RUNS 10 20 40 > table.csv
"""
import csv
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LINEAR = ROOT / "docs/refdata/uplift/propagation_linear.csv"
EDGE, DEPTH = 0.2, 0.1


def read(path):
    rows = [r for r in csv.reader(open(path)) if r and not r[0].startswith("#")]
    head, body = rows[0], [[float(v) for v in r] for r in rows[1:]]
    return head, [list(c) for c in zip(*body)]


def interp(t, v, at):
    if at <= t[0]:
        return v[0]
    for k in range(1, len(t)):
        if t[k] >= at:
            w = (at - t[k - 1]) / (t[k] - t[k - 1])
            return v[k - 1] + w * (v[k] - v[k - 1])
    return v[-1]


def half_time(t, v):
    crest = max(v)
    for k in range(1, len(t)):
        if v[k] >= 0.5 * crest:
            w = (0.5 * crest - v[k - 1]) / (v[k] - v[k - 1])
            return t[k - 1] + w * (t[k] - t[k - 1])
    return math.nan


def main():
    runs, ppds = Path(sys.argv[1]), sys.argv[2:]
    head, lin = read(LINEAR)
    t_lin, gauges = lin[0], lin[2:]
    xs = [float(h[len("eta_x"):-2]) for h in head[2:]]
    out = csv.writer(sys.stdout)
    out.writerow(["ppd", "gauge", "x_m", "depths_from_edge", "crest_linear_m", "crest_raw_rel",
                  "crest_rel", "drift_at_crest_m", "rms_rel", "t50_linear_s", "t50_diff_ms"])
    for ppd in ppds:
        _, wave = read(runs / f"wave_{ppd}" / "gauges.csv")
        _, still = read(runs / f"still_{ppd}" / "gauges.csv")
        t = wave[0]
        for k, x in enumerate(xs):
            lin_k = [interp(t_lin, gauges[k], s) for s in t]
            drift = [interp(still[0], still[k + 1], s) for s in t]
            raw = wave[k + 1]
            net = [a - b for a, b in zip(raw, drift)]
            c_lin = max(lin_k)
            k_crest = max(range(len(net)), key=lambda i: net[i])
            rms = math.sqrt(sum((a - b) ** 2 for a, b in zip(net, lin_k)) / len(t))
            t50_lin = half_time(t, lin_k)
            out.writerow([ppd, k + 1, f"{x:.3f}", f"{(x - EDGE) / DEPTH:.0f}", f"{c_lin:.6f}",
                          f"{max(raw) / c_lin:.3f}", f"{max(net) / c_lin:.3f}",
                          f"{drift[k_crest]:.6f}", f"{rms / c_lin:.3f}", f"{t50_lin:.4f}",
                          f"{1000 * (half_time(t, net) - t50_lin):.1f}"])


if __name__ == "__main__":
    main()
