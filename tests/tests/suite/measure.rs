//! `sph measure`: gauges and probes measured after a run from its snapshots equal what the run
//! recorded at those times (the kernel's `Simulation::prepare` rebuilds the cell table and the
//! boundary points of a state put back without stepping); bad arguments name themselves (exit
//! 2) and write nothing.

use sph_host::case::load_case;
use sph_host::run::measure::{self, MeasureArgs};
use sph_host::run::{run_case, RunOptions};
use sph_kernel::{Scene, Sequential, Simulation};
use sph_tests::{workspace_root, Heap};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Gauge positions of the test case: over the rising plate (its top is the gauge's floor),
/// at its edge, and over the bed.
const GAUGES: [f64; 4] = [0.3, 0.6, 0.9, 1.2];
/// Probe points of the test case.
const PROBES: [(f64, f64); 3] = [(0.9, 0.1), (1.2, 0.02), (0.45, 0.25)];

/// The paper's scene, small (dx = 0.02 m, a 1.5 m tank, to 0.25 s, a few seconds), with a
/// plate that rises from the first step, gauges, probes and snapshots at multiples of the
/// gauge interval (0.01 s) and one that is not; written into `dir`.
fn small_case(dir: &Path) -> PathBuf {
    let mut text = fs::read_to_string(workspace_root().join("cases/fault_rupture.toml")).unwrap();
    for (from, to) in [
        ("kind = \"fault_rupture\"", "kind = \"generic\""),
        ("dx = 0.006 ", "dx = 0.02 "),
        ("length = 5.5 ", "length = 1.5 "),
        ("motion = \"plate_displacement.csv\"", "motion = \"rise.csv\""),
        (
            "x = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3]",
            "x = [0.3, 0.6, 0.9, 1.2]",
        ),
        ("t_end = 3.5 ", "t_end = 0.25 "),
        (
            "snapshots = [1.0, 1.09, 1.19, 1.29, 1.6, 2.0]",
            "snapshots = [0.0, 0.08, 0.123, 0.2]\n\n[probes]\npoints = [[0.9, 0.1], [1.2, 0.02], [0.45, 0.25]]\nforces = false",
        ),
    ] {
        assert!(text.contains(from), "fault_rupture.toml has {from:?}");
        text = text.replace(from, to);
    }
    fs::write(dir.join("case.toml"), text).unwrap();
    fs::write(
        dir.join("rise.csv"),
        "t,displacement\n0,0\n0.25,0.05\n1,0.05\n",
    )
    .unwrap();
    dir.join("case.toml")
}

/// Runs the small case into `dir/run` (through the library, which returns the gauges at full
/// precision).
fn small_run(dir: &Path) -> (PathBuf, sph_host::run::Outcome) {
    let case = load_case(&small_case(dir), &[]).unwrap();
    let out = dir.join("run");
    let o = run_case(&case, &RunOptions::quiet(out.clone())).unwrap();
    (out, o)
}

/// The rows of a CSV whose first cell (the time, as printed) is in `times`, by that cell.
fn rows_at(path: &Path, times: &[String]) -> Vec<(String, String)> {
    let text = fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let (t, rest) = l.split_once(',')?;
            times
                .contains(&t.to_string())
                .then(|| (t.to_string(), rest.to_string()))
        })
        .collect()
}

#[test]
fn gauges_and_probes_measured_from_snapshots_equal_the_runs_records() {
    let dir = tempfile::tempdir().unwrap();
    let (run, outcome) = small_run(dir.path());
    let (case, index) = measure::open(&run).unwrap();
    let stems: Vec<&str> = index.iter().map(|r| r.stem.as_str()).collect();
    assert_eq!(
        stems,
        [
            "snapshot_t0.000",
            "snapshot_t0.080",
            "snapshot_t0.123",
            "snapshot_t0.200"
        ]
    );

    // Bit for bit, through the library: the gauges at every snapshot the run also sampled
    // (the first state at or after a multiple of 0.01 s: all but the one at 0.123 s).
    let args = MeasureArgs {
        dir: run.clone(),
        fields: "p".into(),
        ..MeasureArgs::default()
    };
    let spec = measure::spec(&args, &case, &index).unwrap();
    assert_eq!(spec.gauges, GAUGES);
    assert_eq!(spec.probes, PROBES);
    let m = measure::measure(&run, &case, &index, &spec).unwrap();
    let mut compared = 0;
    for (s, &t) in m.t.iter().enumerate() {
        let Some(i) = outcome.gauge_t.iter().position(|&tg| tg == t) else {
            assert_eq!(
                index[s].stem, "snapshot_t0.123",
                "t = {t} has no gauge sample"
            );
            continue;
        };
        for (k, eta) in m.eta.iter().enumerate() {
            assert_eq!(
                eta[s].to_bits(),
                outcome.gauge_eta[k][i].to_bits(),
                "WG{} at t = {t}: measured {} against the run's {}",
                k + 1,
                eta[s],
                outcome.gauge_eta[k][i]
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 3);
    // The plate rose under WG1 (its floor moved) and the surface moved at every gauge, so the
    // comparison is not of still water at t = 0.
    let last = m.t.len() - 1;
    assert!(m.eta.iter().all(|e| e[last] != 0.0), "{:?}", m.eta);

    // As printed, through the command line: the measure's gauges.csv and probes.csv rows are
    // the run's rows at those times, character for character.
    let out = dir.path().join("m");
    let o = Command::new(sph_tests::sph_binary())
        .arg("measure")
        .arg(&run)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("sph runs");
    assert!(
        o.status.success(),
        "sph measure: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let times: Vec<String> = m.t.iter().map(|t| format!("{t:.6}")).collect();
    let run_g = rows_at(&run.join("gauges.csv"), &times);
    let ours_g = rows_at(&out.join("gauges.csv"), &times);
    assert_eq!(run_g.len(), 3, "{run_g:?}");
    assert_eq!(ours_g.len(), 4, "{ours_g:?}");
    for r in &run_g {
        assert!(ours_g.contains(r), "gauges.csv row {r:?} not in {ours_g:?}");
    }
    let header = |p: &Path| {
        fs::read_to_string(p)
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        header(&out.join("gauges.csv")),
        header(&run.join("gauges.csv"))
    );
    assert_eq!(header(&out.join("probes.csv")), "t,P1_p,P2_p,P3_p");
    // The probes: sampled after each step at the first state at or after each multiple of
    // 0.01 s, and once at t = 0, like the snapshots.
    let run_p = rows_at(&run.join("probes.csv"), &times);
    let ours_p = rows_at(&out.join("probes.csv"), &times);
    assert_eq!(run_p.len(), 3, "{run_p:?}");
    for r in &run_p {
        assert!(ours_p.contains(r), "probes.csv row {r:?} not in {ours_p:?}");
    }
    for f in ["gauges.svg", "probes.svg"] {
        let svg = fs::read_to_string(out.join(f)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("measured") | svg.contains("P1"),
            "{f}"
        );
    }
}

#[test]
fn a_restored_state_is_measured_as_the_next_step_measures_it_only_after_prepare() {
    // The kernel alone: the state after some steps goes through a checkpoint into a fresh
    // simulation. Before `prepare` its cell table is the initial lattice's; after it the gauges
    // and probes read what the step from that state reads, and the boundary points are that
    // step's. A step after `prepare` gives the same state as a step without it.
    let dir = tempfile::tempdir().unwrap();
    let case = load_case(&small_case(dir.path()), &[]).unwrap();
    let cfg = case.scene_config().unwrap();
    let cfg = sph_kernel::SceneConfig {
        gauge_interval: 1e-6,
        ..cfg
    };
    let scene = Scene::<f64>::new(&cfg).unwrap();
    let (mut heap_a, mut heap_b) = (Heap::for_scene(&scene), Heap::for_scene(&scene));
    let mut a = heap_a.simulation(scene.clone());
    for _ in 0..300 {
        a.step(&Sequential).unwrap();
    }
    let mut ckpt = Vec::new();
    a.write_checkpoint(|b| ckpt.extend_from_slice(b));
    let mut b = heap_b.simulation(scene);
    b.restore_checkpoint(&ckpt).unwrap();
    let gauges = |s: &Simulation<'_, f64>| -> Vec<f64> {
        s.scene()
            .gauges
            .iter()
            .map(|&x| s.surface_height_at(x))
            .collect()
    };
    let probes = |s: &Simulation<'_, f64>| -> Vec<f64> {
        let f = s.fluid_field();
        PROBES
            .iter()
            .map(|&(x, y)| f.pressure_at(x, y).map_or(f64::NAN, |r| r.p))
            .collect()
    };
    let stale = (gauges(&b), probes(&b));
    b.prepare(&Sequential).unwrap();
    let prepared = (gauges(&b), probes(&b));
    let a_probes = probes(&a);
    let a_state = a.state_hash_fnv();
    a.step(&Sequential).unwrap();
    let sample = a.gauge_sample().expect("a sample every step").y.to_vec();
    assert_eq!(prepared.0, sample, "gauges after prepare");
    assert_eq!(prepared.1, a_probes, "probes after prepare");
    assert_ne!(stale.0, sample, "gauges on the stale cell table");
    assert_ne!(stale.1, a_probes, "probes on the stale cell table");
    // The boundary points of the step from that state (ghosts and dummies, cell order).
    let (ba, bb) = (a.boundary(), b.boundary());
    assert!(!ba.x.is_empty());
    assert_eq!(
        (ba.id, ba.x, ba.y, ba.vx, ba.vy),
        (bb.id, bb.x, bb.y, bb.vx, bb.vy)
    );
    assert_eq!(b.state_hash_fnv(), a_state, "prepare changes no state");
    b.step(&Sequential).unwrap();
    assert_eq!(
        b.state_hash_fnv(),
        a.state_hash_fnv(),
        "a step after prepare"
    );
}

#[test]
fn bad_arguments_name_themselves_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (run, _) = small_run(dir.path());
    let out = dir.path().join("m");
    let cases: [(&[&str], &str); 6] = [
        (&["--probe", "0.9"], "--probe"),
        (&["--gauge", "7.5"], "--gauge"),
        (&["--gauge", "x=abc"], "--gauge"),
        (&["--profile", "0,0.1,1,0.1,1"], "--profile"),
        (&["--probe", "0.9,0.1", "--fields", "p,speed"], "--fields"),
        (&["--at", "0.15"], "--at"),
    ];
    for (args, key) in cases {
        let o = Command::new(sph_tests::sph_binary())
            .arg("measure")
            .arg(&run)
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("sph runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(key) && err.contains("expected"),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // A folder without a run, and a snapshot that does not read: the file is named.
    let empty = dir.path().join("empty");
    fs::create_dir(&empty).unwrap();
    let o = Command::new(sph_tests::sph_binary())
        .arg("measure")
        .arg(&empty)
        .output()
        .expect("sph runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("case.resolved.toml"), "{err}");
    let snap = run.join("snapshot_t0.080.csv");
    let text = fs::read_to_string(&snap).unwrap();
    fs::write(&snap, text.replacen("\n1,", "\n1,x", 1)).unwrap();
    let o = Command::new(sph_tests::sph_binary())
        .arg("measure")
        .arg(&run)
        .output()
        .expect("sph runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("snapshot_t0.080.csv: line 3"), "{err}");
    assert!(!run.join("measure").exists());
}
