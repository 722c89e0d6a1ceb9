"""The main job's gauge picture from Python alone: the eight gauges of the paper's scene at
the coarse default (`sph run` with no case: cases/fault_rupture.toml --dx 0.012 --set
tank.length=3.0), stacked on one time axis as gauges_stacked.svg shows them.

    pip install ./sph-py matplotlib
    python sph-py/examples/gauges.py [OUT.png]      # about 30 s on 2 cores

`gauge_data` is the data path (tested by sph-py/tests/test_sph.py on a small case); `plot`
draws it with matplotlib."""

import pathlib
import sys

import sph

ROOT = pathlib.Path(__file__).resolve().parents[2]
MAIN_JOB = (ROOT / "cases" / "fault_rupture.toml", ["dx=0.012", "tank.length=3.0"])


def gauge_data(case, overrides, threads=2):
    """Runs the case; returns (t [s], eta [m] per gauge, gauge x [m], state hash)."""
    result = sph.run(str(case), overrides, threads=threads)
    xs = [float(v) for v in _gauge_xs(case, overrides)]
    return result["t"], result["eta"], xs, result["state_hash"]


def _gauge_xs(case, overrides):
    """The gauges' positions, from the case (and an override of gauges.x)."""
    for o in overrides:
        if o.startswith("gauges.x="):
            return o.split("=", 1)[1].strip("[]").split(",")
    import tomllib

    with open(case, "rb") as f:
        return tomllib.load(f)["gauges"]["x"]


def plot(t, eta, xs, path, title):
    """The gauges stacked, each offset by its number, as gauges_stacked.svg draws them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 9))
    step = 1.2 * max(float(abs(eta).max()), 1e-6)
    for k, (e, x) in enumerate(zip(eta, xs)):
        off = -k * step
        ax.plot(t, e + off, lw=1.0, color="C0")
        ax.axhline(off, lw=0.5, color="0.8")
        ax.text(t[-1], off, f" WG{k + 1} (x = {x:g} m)", va="center", fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"eta [m], gauges {step:.3g} m apart")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "gauges_stacked.png"
    case, overrides = MAIN_JOB
    t, eta, xs, h = gauge_data(case, overrides)
    plot(t, eta, xs, out, "fault_rupture (the main job): the eight gauges")
    print(f"{out}: {eta.shape[0]} gauges, {eta.shape[1]} samples; state-hash: {h}")


if __name__ == "__main__":
    main()
