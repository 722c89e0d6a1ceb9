#!/usr/bin/env python3
"""The solitary-wave study's tables (docs/reports/validation.md, "Solitary wave"): SPH gauges of
cases/solitary.toml against the solitary-wave relations.

For each resolution RUNS/wave_<ppd>/gauges.csv (eta = y_surface - D) and its still-water control
RUNS/still_<ppd>/gauges.csv (the same case with initial.wave = "none"), whose reading is
subtracted sample by sample (the detector's offset below the surface and the still level's
drift), and each gauge:
  crest      the net series' maximum (parabola through the three samples around it), over the
             initial amplitude A;
  t_crest    the time of that maximum;
  t_mid      the midpoint of the times the net series first rises through half its crest and
             then falls through it (linearly interpolated): the crest time of the wave's
             shape, steadier than the maximum of a broad, flat crest read through a detector
             that moves in steps of a particle.
Per resolution (RUNS/solitary.csv):
  kept_20    the crest 20 depths on (the last gauge) over A, and over the crest 2 depths on
             (the first gauge after the start, where the initial transient has passed);
  c_fit      the celerity from a least-squares line through the crest times t_crest of the
             gauges 2 to 20 depths on, over sqrt(g D); c_mid the same through t_mid (the gauges
             4 to 20 depths on: 2 depths ahead of the crest the surface is above half the
             crest at t = 0, so the series has no up-crossing); beside
             the relations at eps = A/D and at eps = the mean measured crest over D:
               linear       c/sqrt(gD) = 1
               Rayleigh     sqrt(1 + eps)                         (Boussinesq 1872, Rayleigh 1876)
               KdV          1 + eps/2
               Laitone      1 + eps/2 - 3 eps^2/20                (second order, Laitone 1960)
               Grimshaw     sqrt(1 + eps - eps^2/20 - 3 eps^3/70) (third order, Grimshaw 1971)
Plain Python, no packages.

  studies/solitary.py RUNS 10 20 40     (writes RUNS/solitary.csv, RUNS/solitary_gauges.csv)
"""
import csv
import math
import sys
from pathlib import Path

from propagation import interp, read  # the gauge-file reader and interpolation, shared

DEPTH, AMPLITUDE, X0, G = 0.1, 0.015, 0.6, 9.81


def crest(t, v):
    """(time, height) of the maximum, refined by the parabola through its neighbours."""
    k = max(range(len(v)), key=lambda i: v[i])
    if k == 0 or k + 1 >= len(v):
        return t[k], v[k]
    ym, y0, yp = v[k - 1], v[k], v[k + 1]
    den = ym - 2 * y0 + yp
    if den >= 0:
        return t[k], y0
    s = 0.5 * (ym - yp) / den
    dt = 0.5 * (t[k + 1] - t[k - 1])
    return t[k] + s * dt, y0 - 0.25 * (ym - yp) * s


def mid_time(t, v, c, tc):
    """Midpoint of the half-height up-crossing before tc and down-crossing after it."""
    k = min(range(len(t)), key=lambda i: abs(t[i] - tc))
    up = down = math.nan
    for i in range(k, 0, -1):
        if v[i - 1] < 0.5 * c <= v[i]:
            up = t[i - 1] + (0.5 * c - v[i - 1]) / (v[i] - v[i - 1]) * (t[i] - t[i - 1])
            break
    for i in range(k, len(t) - 1):
        if v[i] >= 0.5 * c > v[i + 1]:
            down = t[i] + (v[i] - 0.5 * c) / (v[i] - v[i + 1]) * (t[i + 1] - t[i])
            break
    return 0.5 * (up + down)


def relations(eps):
    return {
        "linear": 1.0,
        "rayleigh": math.sqrt(1 + eps),
        "kdv": 1 + eps / 2,
        "laitone": 1 + eps / 2 - 3 * eps**2 / 20,
        "grimshaw": math.sqrt(1 + eps - eps**2 / 20 - 3 * eps**3 / 70),
    }


def fit(xs, ts):
    """Slope dx/dt of the least-squares line t = a + x / c."""
    n = len(xs)
    mx, mt = sum(xs) / n, sum(ts) / n
    sxt = sum((x - mx) * (t - mt) for x, t in zip(xs, ts))
    sxx = sum((x - mx) ** 2 for x in xs)
    return sxx / sxt


def main():
    runs, ppds = Path(sys.argv[1]), sys.argv[2:]
    per_gauge = [["ppd", "gauge", "x_m", "depths_travelled", "crest_m", "crest_over_A",
                  "crest_raw_m", "drift_at_crest_m", "t_crest_s", "t_mid_s"]]
    summary = [["ppd", "crest_2D_over_A", "crest_20D_over_A", "kept_20_over_2", "crest_mean_over_A",
                "c_fit_over_sqrt_gD", "c_mid_over_sqrt_gD", "c_mid_m_s"]
               + [f"{r}_eps_A" for r in relations(0)] + [f"{r}_eps_mean" for r in relations(0)]]
    for ppd in ppds:
        head, wave = read(runs / f"wave_{ppd}" / "gauges.csv")
        _, still = read(runs / f"still_{ppd}" / "gauges.csv")
        t = wave[0]
        xs, tcs, tms, crests = [], [], [], []
        for k in range(1, len(head)):
            drift = [interp(still[0], still[k], s) for s in t]
            net = [a - b for a, b in zip(wave[k], drift)]
            tc, c = crest(t, net)
            x = X0 + 0.2 * (k - 1)
            kc = min(range(len(t)), key=lambda i: abs(t[i] - tc))
            tm = mid_time(t, net, c, tc)
            per_gauge.append([ppd, k, f"{x:.2f}", f"{(x - X0) / DEPTH:.0f}", f"{c:.6f}",
                              f"{c / AMPLITUDE:.3f}", f"{max(wave[k]):.6f}",
                              f"{drift[kc]:.6f}", f"{tc:.4f}", f"{tm:.4f}"])
            xs.append(x)
            tcs.append(tc)
            tms.append(tm)
            crests.append(c)
        c_fit = fit(xs[1:], tcs[1:])
        # The gauges the wave reaches after t = 0 (ahead of the crest by more than its half
        # width): t_mid is defined there.
        ok = [(x, tm) for x, tm in zip(xs, tms) if not math.isnan(tm)]
        c_mid = fit([x for x, _ in ok], [tm for _, tm in ok])
        mean = sum(crests[1:]) / len(crests[1:])
        root = math.sqrt(G * DEPTH)
        row = [ppd, f"{crests[1] / AMPLITUDE:.3f}", f"{crests[-1] / AMPLITUDE:.3f}",
               f"{crests[-1] / crests[1]:.3f}", f"{mean / AMPLITUDE:.3f}",
               f"{c_fit / root:.4f}", f"{c_mid / root:.4f}", f"{c_mid:.4f}"]
        row += [f"{v:.4f}" for v in relations(AMPLITUDE / DEPTH).values()]
        row += [f"{v:.4f}" for v in relations(mean / DEPTH).values()]
        summary.append(row)
    for name, rows in (("solitary_gauges.csv", per_gauge), ("solitary.csv", summary)):
        with open(runs / name, "w", newline="") as f:
            csv.writer(f).writerows(rows)
        print(f"== {name}")
        for r in rows:
            print(",".join(str(v) for v in r))


if __name__ == "__main__":
    main()
