"""The Python module against `sph run`: the same state hash on the same case, the gauges of
gauges.csv, fields as copies, checkpoints, coupling, and errors as exceptions with the CLI's
message. SPH_BIN names the `sph` binary (default: target/release/sph of the repository)."""

import importlib.util
import os
import pathlib
import subprocess

import numpy as np
import pytest

import sph

ROOT = pathlib.Path(__file__).resolve().parents[2]
CASE = ROOT / "sph-capi" / "tests" / "data" / "small_plate.toml"
SPH = os.environ.get("SPH_BIN", str(ROOT / "target" / "release" / "sph"))


def cli_hash(tmp_path, *sets):
    args = [SPH, "run", str(CASE), "--quiet", "--threads", "1", "--out", str(tmp_path / "cli")]
    for s in sets:
        args += ["--set", s]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return out.split("state-hash: ")[1].strip()


def test_run_and_simulation_give_the_hash_of_sph_run(tmp_path):
    want = cli_hash(tmp_path)
    r = sph.run(str(CASE))
    assert r["state_hash"] == want
    assert r["summary"]["state_hash"] == want
    s = sph.Simulation(str(CASE), threads=2)
    s.run_to_end()
    assert s.state_hash == want
    assert str(s.steps) == r["summary"]["steps"]


def test_an_override_changes_both_alike(tmp_path):
    want = cli_hash(tmp_path, "run.t_end=0.2")
    assert sph.run(str(CASE), ["run.t_end=0.2"])["state_hash"] == want


def test_gauges_are_those_of_gauges_csv(tmp_path):
    r = sph.run(str(CASE), out=str(tmp_path / "py"))
    # One header line (t,WG1,...); comment lines, if any, start with #.
    csv = np.loadtxt(tmp_path / "py" / "gauges.csv", delimiter=",", skiprows=1, comments="#")
    assert r["eta"].shape == (3, csv.shape[0])
    np.testing.assert_allclose(r["t"], csv[:, 0], atol=5e-7)
    np.testing.assert_allclose(r["eta"].T, csv[:, 1:], rtol=1e-6, atol=1e-9)
    assert r["summary"]["case"] == "small_plate"


def test_fields_are_copies_in_storage_order():
    s = sph.Simulation(str(CASE))
    n = len(s)
    assert sorted(s.ids.tolist()) == list(range(n))
    y = s.y
    y[:] = -1.0
    assert (s.y > 0).all()
    s.step()
    t, heights = s.gauge_sample()
    assert t == 0.0 and heights.shape == (3,)
    assert s.gauge_sample() is not None
    p, fill = s.probe(0.9, 0.15)
    assert abs(p / (1000 * 9.81 * 0.15) - 1) < 0.1 and fill > 0.9


def test_a_checkpoint_resumes_bit_for_bit():
    a = sph.Simulation(str(CASE))
    a.advance_to(0.2)
    ck = a.checkpoint()
    a.run_to_end()
    b = sph.Simulation(str(CASE))
    b.restore(ck)
    b.run_to_end()
    assert a.state_hash == b.state_hash
    with pytest.raises(sph.CheckpointError):
        b.restore(ck[:-1])


def test_a_driven_plate_and_its_force():
    s = sph.Simulation(str(CASE))
    f0 = s.plate_force()
    assert abs(f0 / (1000 * 9.81 * 0.3 * 0.6) - 1) < 0.15
    s.drive_plate(0.0, 0.05)
    for _ in range(20):
        s.step()
    top, v = s.plate_state()
    assert v == 0.05 and abs(top - 0.05 * s.time) < 1e-15
    with pytest.raises(ValueError, match="range"):
        s.drive_plate(0.5, 0.0)


def test_errors_are_exceptions_with_the_clis_message(tmp_path):
    with pytest.raises(sph.InputError, match="dx"):
        sph.run(str(CASE), ["dx=-1"])
    # The CLI prints the same message (exit status 2).
    cli = subprocess.run([SPH, "run", str(CASE), "--set", "dx=-1", "--out", str(tmp_path / "x")],
                         capture_output=True, text=True)
    assert cli.returncode == 2
    try:
        sph.run(str(CASE), ["dx=-1"])
    except sph.InputError as e:
        assert str(e) in cli.stderr
    with pytest.raises(sph.InputError, match="no/such"):
        sph.Simulation("no/such/case.toml")
    s = sph.Simulation(str(CASE), ["c_s=0.3"])
    with pytest.raises(sph.NumericalError):
        for _ in range(200):
            s.step()
    with pytest.raises(sph.NumericalError, match="earlier failure"):
        s.step()
    assert issubclass(sph.NumericalError, sph.SphError)


def test_the_gauge_example_s_data_path():
    spec = importlib.util.spec_from_file_location(
        "gauges_example", ROOT / "sph-py" / "examples" / "gauges.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    t, eta, xs, h = ex.gauge_data(CASE, [], threads=1)
    assert xs == [0.7, 0.9, 1.1]
    assert eta.shape == (3, t.shape[0]) and t[0] == 0.0
    assert h == sph.run(str(CASE))["state_hash"]
    assert ex.MAIN_JOB[0].exists()
