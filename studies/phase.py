#!/usr/bin/env python3
"""The phase study (docs/reports/validation.md, "Phase of travelling waves"): why the propagation
case's wave (cases/propagation.toml) arrives early against linear potential theory.

Each candidate is varied alone on the propagation scene (10 particles per depth unless a row
says otherwise, the gauges at 1, 2, 4, 6, 8, 10, 12 and 15 depths beyond the plate's edge), and
every run is compared with linear theory for its own plate record (docs/refdata/linear_uplift.py,
the calculator of refdata README section 2.2, at the run's gauges):

  amplitude  the plate's rise x -1, -0.5, 0.25, 0.5, 1, 2 (theory scales with it, a quadratic
             nonlinearity does not: negative sinks the plate into a pit, the arrival is then the
             leading trough's)
  depth      theory at D and at D -/+ dx/2, the depth that fits best, and the particle
             detector's still surface against D
  c_s        10 and 20 sqrt(g D)
  detector   gauges.detector = "density" and "particles"
  kernel     a plate oscillating (zero mean, a 1 - cos envelope) at k D = 0.5, 1, 2, 2.5
             (omega^2 = g k tanh(k D)) in a 3 m tank for 4 s: the lag of the train against
             theory's at 1 to 8 depths (cross-correlation), its slope in ms per metre and the
             phase speed it means

Every wave run has a still-water control (the plate off, the same settings) whose gauge reading
is subtracted sample by sample. Arrival: t50, the first time the series reaches half its own
crest, and the leading crest's time, SPH minus linear theory [ms]. "accurate" is the MLS filter
at h/dx 2 (set as keys: the case file's h_over_dx would win over method = "accurate").

  studies/phase.py [OUT_DIR]        (default out/phase; about 35 min here, two runs at a time;
                                     runs already in OUT_DIR are not run again)

Needs python3 with numpy (for the calculator) and target/release/sph.
"""
import csv
import math
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "docs/refdata"))
import linear_uplift  # noqa: E402

SPH = ROOT / "target/release/sph"
CASE = ROOT / "cases/propagation.toml"
D, G, EDGE = 0.1, 9.81, 0.2
GAUGES = [0.3, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.7]
T_END = 2.5
T_OSC = 4.0  # the oscillation runs' end [s], in a 3 m tank (no reflection back by then)
OSC_GAUGES = [0.3, 0.4, 0.6, 0.8, 1.0]  # where the oscillation's train is compared
BASE_RECORD = ROOT / "cases/plate_displacement_propagation.csv"


def read_record(path):
    rows = []
    for r in csv.reader(open(path)):
        if not r or r[0].startswith("#"):
            continue
        try:
            rows.append((float(r[0]), float(r[1])))
        except ValueError:
            continue
    return rows


def write_record(path, rows, note):
    with open(path, "w") as fh:
        fh.write(f"# {note}\nt,displacement\n")
        for t, z in rows:
            fh.write(f"{t:.6f},{z:.9e}\n")


def oscillation(kd, t0=0.1, duration=3.0, n=40):
    """Plate record zeta = a e(t) sin(omega (t - t0)) over whole periods filling `duration`,
    omega from omega^2 = g k tanh(k D) at k D = kd, e(t) a (1 - cos) ramp over the first and
    the last period; the amplitude a makes the far wave about 1 mm (at most 8 mm); `n` rows a
    period. Returns the rows and the period."""
    k = kd / D
    omega = math.sqrt(G * k * math.tanh(kd))
    period = 2.0 * math.pi / omega
    amp = min(0.008, 0.002 * math.cosh(kd) / abs(math.sin(k * EDGE)))
    cycles = max(3, int(duration / period))
    rows = [(0.0, 0.0)]
    for i in range(cycles * n + 1):
        s = i / n  # periods since t0
        env = 0.5 * (1.0 - math.cos(math.pi * min(1.0, s, cycles - s)))
        rows.append((t0 + period * s, amp * env * math.sin(2.0 * math.pi * s)))
    return rows, period


def theory(record, gauges, t, depth=D):
    tau = np.array([r[0] for r in record])
    zeta = np.array([r[1] for r in record])
    eta, _ = linear_uplift.solve(depth, 0.0, EDGE, tau, zeta - zeta[0], gauges, t, g=G)
    return eta


def control_of(name):
    """The still control of a run: the same settings with the plate off, shared by the runs
    that differ only in the plate's record (`NAME_x<scale>`, `NAME_kd<kD>` use `NAME_still`)."""
    return re.sub(r"_(x-?[0-9.]+|kd[0-9.]+)$", "", name) + "_still"


def run(out, name, sets, dx=None):
    """The command lines of one wave run and its control (the plate's record left out)."""
    base = [str(SPH), "run", str(CASE), "--threads", "1", "--quiet", "--force"]
    if dx:
        base += ["--dx", str(dx)]
    line = lambda kvs: [a for kv in kvs for a in ("--set", kv)]  # noqa: E731
    still = [kv for kv in sets if not kv.startswith("plate.motion=")] + ["plate.enabled=false"]
    return [base + line(sets) + ["--out", str(out / name)],
            base + line(still) + ["--out", str(out / control_of(name))]]


def read_gauges(path):
    rows = [r for r in csv.reader(open(path)) if r and not r[0].startswith("#")]
    body = np.array([[float(v) for v in r] for r in rows[1:]])
    return body[:, 0], body[:, 1:].T


def half_time(t, v):
    crest = v.max()
    k = int(np.argmax(v >= 0.5 * crest))
    w = (0.5 * crest - v[k - 1]) / (v[k] - v[k - 1])
    return t[k - 1] + w * (t[k] - t[k - 1])


def crest_time(t, v):
    """The leading crest: the first local maximum above half the record's maximum
    (parabolic), as linear_uplift.wave_metrics."""
    top = v.max()
    for i in range(1, len(v) - 1):
        if v[i] >= 0.5 * top and v[i] >= v[i - 1] and v[i] >= v[i + 1]:
            return linear_uplift._parabolic_peak(t, v, i)
    return t[int(np.argmax(v))], top


def lag(t, sph, record, x, t_max):
    """The shift s [s] (positive: SPH late) that best aligns sph(t) with theory's lin(t - s),
    over the times before t_max where theory's envelope exceeds 30 % of its maximum: theory on
    a 0.5 ms grid, the SPH series interpolated onto it, s in 0.5 ms steps and a parabola through
    the best three."""
    step = 5e-4
    tf = np.arange(0.0, t_max + 0.1, step)
    lin = theory(record, [x], tf)[0]
    win = (np.abs(lin) > 0.3 * np.abs(lin).max()) & (tf < t_max)
    idx = np.flatnonzero(win)
    idx = idx[idx > 200]
    sph_f = np.interp(tf[idx], t, sph)
    shifts = np.arange(-160, 161)
    corr = np.array([np.dot(sph_f, lin[idx - j]) for j in shifts])
    b = int(np.argmax(corr[1:-1])) + 1
    y0, y1, y2 = corr[b - 1], corr[b], corr[b + 1]
    d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2)
    return (shifts[b] + d) * step


def net(out, name, control=True):
    t, wave = read_gauges(out / name / "gauges.csv")
    if control:
        ts, still = read_gauges(out / control_of(name) / "gauges.csv")
        wave = wave - np.array([np.interp(t, ts, s) for s in still])
    return t, wave


def arrival_row(out, name, record, depth=D, control=True, gauges=GAUGES):
    t, wave = net(out, name, control)
    lin = theory(record, gauges, t, depth)
    if record[-1][1] < 0.0:  # a sinking plate: the leading trough's arrival and depth
        wave, lin = -wave, -lin
    row = []
    for k in range(len(gauges)):
        tc_s, c_s = crest_time(t, wave[k])
        tc_l, c_l = crest_time(t, lin[k])
        row.append(dict(t50=1000 * (half_time(t, wave[k]) - half_time(t, lin[k])),
                        crest=1000 * (tc_s - tc_l), ratio=c_s / c_l))
    return row


def fmt(row, key, f="{:+.0f}"):
    return " | ".join(f.format(r[key]) for r in row)


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else ROOT / "out/phase").resolve()
    out.mkdir(parents=True, exist_ok=True)
    base = read_record(BASE_RECORD)
    records = {}
    for scale in (0.25, 0.5, 2.0, -1.0, -0.5):
        p = out / f"record_x{scale}.csv"
        rows = [(t, scale * z) for t, z in base]
        write_record(p, rows, f"the propagation record x {scale}")
        records[f"x{scale}"] = (p, rows)
    periods = {}
    for kd in (0.5, 1.0, 2.0, 2.5):
        rows, period = oscillation(kd)
        p = out / f"record_kd{kd}.csv"
        write_record(p, rows, f"plate oscillation, k D = {kd}, period {period:.4f} s")
        records[f"kd{kd}"] = (p, rows)
        periods[kd] = period

    acc = ["shepard.method=\"mls\"", "h_over_dx=2.0"]
    mot = lambda key: f"plate.motion=\"{records[key][0]}\""  # noqa: E731
    specs = {
        # name: (sets, dx)
        "wana": ([], None),
        "acc": (acc, None),
        "acc20": (acc, 0.005),
        "acc_x0.25": (acc + [mot("x0.25")], None),
        "acc_x0.5": (acc + [mot("x0.5")], None),
        "acc_x2.0": (acc + [mot("x2.0")], None),
        "acc_x-1.0": (acc + [mot("x-1.0")], None),
        "acc_x-0.5": (acc + [mot("x-0.5")], None),
        "wana_x-1.0": ([mot("x-1.0")], None),
        "wana_x0.5": ([mot("x0.5")], None),
        "acc20_x0.5": (acc + [mot("x0.5")], 0.005),
        "acc20_x2.0": (acc + [mot("x2.0")], 0.005),
        "acc20_x-1.0": (acc + [mot("x-1.0")], 0.005),
        "acc20_x-0.5": (acc + [mot("x-0.5")], 0.005),
        "acc_cs20": (acc + [f"c_s={20 * math.sqrt(G * D)}"], None),
        "acc_part": (acc + ["gauges.detector=\"particles\""], None),
        "wana_part": (["gauges.detector=\"particles\""], None),
        "wana_part_depth": (["gauges.detector=\"particles\"", "gauges.level=\"depth\""], None),
        "acc_part_depth": (acc + ["gauges.detector=\"particles\"", "gauges.level=\"depth\""],
                           None),
    }
    for kd in periods:
        long = [f"run.t_end={T_OSC}", "tank.length=3.0"]
        specs[f"osc_kd{kd}"] = (acc + long + [mot(f"kd{kd}")], None)
        specs[f"osc20_kd{kd}"] = (acc + long + [mot(f"kd{kd}")], 0.005)
    jobs, seen = [], set()
    for name, (sets, dx) in specs.items():
        for job in run(out, name, sets, dx):
            folder = job[-1]
            if folder not in seen and not (Path(folder) / "gauges.csv").exists():
                jobs.append(job)
            seen.add(folder)
    quiet = dict(stdout=subprocess.DEVNULL)
    with ThreadPoolExecutor(2) as pool:
        for rc in pool.map(lambda j: subprocess.run(["nice", "-n", "10"] + j, **quiet).returncode,
                           jobs):
            if rc != 0:
                sys.exit(f"a run failed (exit {rc})")

    heads = " | ".join(f"{(x - EDGE) / D:.0f}" for x in GAUGES)
    print(f"depths from the edge: {heads}")

    def show(label, name, record=base, depth=D, control=True):
        row = arrival_row(out, name, record, depth, control)
        print(f"{label}\n  t50 [ms]   {fmt(row, 't50')}\n  crest [ms] {fmt(row, 'crest')}"
              f"\n  crest/lin  {fmt(row, 'ratio', '{:.3f}')}")

    print("== baseline and resolution")
    show("wana2019, 10 per depth", "wana")
    show("accurate, 10 per depth", "acc")
    show("accurate, 20 per depth", "acc20")
    print("== amplitude (accurate, 10 per depth)")
    for s in ("x0.25", "x0.5"):
        show(f"rise {s}", f"acc_{s}", records[s][1])
    show("rise x1", "acc")
    show("rise x2.0", "acc_x2.0", records["x2.0"][1])
    show("rise x-0.5 (sinking: the trough)", "acc_x-0.5", records["x-0.5"][1])
    show("rise x-1 (sinking: the trough)", "acc_x-1.0", records["x-1.0"][1])
    print("== amplitude (accurate, 20 per depth)")
    show("rise x-1 (the trough)", "acc20_x-1.0", records["x-1.0"][1])
    show("rise x-0.5 (the trough)", "acc20_x-0.5", records["x-0.5"][1])
    show("rise x0.5", "acc20_x0.5", records["x0.5"][1])
    show("rise x1", "acc20")
    show("rise x2", "acc20_x2.0", records["x2.0"][1])
    print("== the arrival at 10 depths against the signed rise: a + b s (a: at zero amplitude)")
    i10 = GAUGES.index(1.2)
    for tag, prefix, scales in (("10, wana2019", "wana", (-1.0, 0.5, 1.0)),
                                ("10", "acc", (-1.0, -0.5, 0.25, 0.5, 1.0, 2.0)),
                                ("20", "acc20", (-1.0, -0.5, 0.5, 1.0, 2.0))):
        fits = {}
        for key in ("t50", "crest"):
            pts = []
            for sc in scales:
                name = prefix if sc == 1.0 else f"{prefix}_x{sc}"
                rec = base if sc == 1.0 else records[f"x{sc}"][1]
                pts.append((sc, arrival_row(out, name, rec)[i10][key]))
            b, a = np.polyfit([p[0] for p in pts], [p[1] for p in pts], 1)
            fits[key] = (a, b, pts)
        for key, (a, b, pts) in fits.items():
            print(f"{tag} per depth, {key}: " + ", ".join(f"s={p[0]:+g}: {p[1]:+.0f}" for p in pts)
                  + f" -> a = {a:+.1f} ms, b = {b:+.1f} ms per unit rise")
    print("== depth: the SPH run against theory at D - dx/2, D, D + dx/2 (accurate, 10)")
    for dd in (-0.005, 0.0, 0.005):
        show(f"theory at D {dd:+.3f}", "acc", base, D + dd)
    print("the depth whose theory best fits t50 at 4 to 15 depths (RMS of SPH - theory):")
    for name, sc in (("acc_x0.25", 0.25), ("acc_x0.5", 0.5), ("acc", 1.0), ("acc_x2.0", 2.0),
                     ("acc20_x0.5", 0.5), ("acc20", 1.0), ("acc20_x2.0", 2.0),
                     ("acc_cs20", 1.0), ("wana_x0.5", 0.5), ("wana", 1.0)):
        rec = [(t, sc * z) for t, z in base]
        t, wave = net(out, name)
        fits = []
        for depth in np.arange(0.098, 0.1105, 0.0005):
            lin = theory(rec, GAUGES, t, depth)
            e = [1000 * (half_time(t, wave[k]) - half_time(t, lin[k])) for k in range(2, 8)]
            fits.append((math.sqrt(sum(v * v for v in e) / len(e)), depth))
        rms, depth = min(fits)
        print(f"  {name}: {1000 * depth:.1f} mm (RMS {rms:.1f} ms)")
    for name in ("wana_part_depth", "acc_part_depth"):
        t, y = read_gauges(out / control_of(name) / "gauges.csv")
        print(f"{name}: still surface by the particle detector against D [mm]: t=0 "
              f"{1000 * y[:, 0].mean():+.2f}, t=0.5 {1000 * np.interp(0.5, t, y.mean(0)):+.2f},"
              f" t=1.0 {1000 * np.interp(1.0, t, y.mean(0)):+.2f}, t=2.5 "
              f"{1000 * y[:, -1].mean():+.2f}")
    print("== c_s (accurate, 10)")
    show("c_s = 10 sqrt(g D)", "acc")
    show("c_s = 20 sqrt(g D)", "acc_cs20")
    print("== detector")
    show("density, accurate", "acc")
    show("particles, accurate", "acc_part")
    show("density, wana2019", "wana")
    show("particles, wana2019", "wana_part")
    print("== kernel dispersion: plate oscillation (accurate), lag of SPH against theory [ms]")
    for kd, period in periods.items():
        for tag, prefix in (("10", "osc_"), ("20", "osc20_")):
            t, wave = net(out, f"{prefix}kd{kd}")
            rec = records[f"kd{kd}"][1]
            lags = [1000 * lag(t, wave[GAUGES.index(x)], rec, x, T_OSC) for x in OSC_GAUGES]
            per_m = np.polyfit(OSC_GAUGES, lags, 1)[0]  # ms per metre
            c = 2 * math.pi / period / (kd / D)
            ratio = 1.0 / (1.0 + per_m / 1000 * c)  # c_sph / c_lin from the lag per metre
            tf = np.arange(0.0, T_OSC, 0.005)
            lin = theory(rec, OSC_GAUGES, tf)
            amp = [np.abs(wave[GAUGES.index(x)]).max() / np.abs(lin[i]).max()
                   for i, x in enumerate(OSC_GAUGES)]
            print(f"kD={kd} T={period:.3f} s, {tag} per depth: lag at 1, 2, 4, 6, 8 depths "
                  f"{' | '.join(f'{v:+.1f}' for v in lags)} | per metre {per_m:+.1f} ms/m, phase"
                  f" speed / theory {ratio:.4f} | max |eta| / theory "
                  f"{' '.join(f'{a:.2f}' for a in amp)}")


if __name__ == "__main__":
    main()
