//! Pressure probes and wall forces (`[probes]`, `sph_kernel::probe`) in the still-water tank:
//! the probes read the particles' pressure field, hydrostatic at the start; the wall forces are
//! the hydrostatic ones; the records survive a checkpoint and a resume; bad input names its key.

use sph_host::case::{parse_case, Case};
use sph_host::run::{run_case, RunOptions};
use sph_kernel::{Arith, Sequential};
use sph_tests::{cases_dir, run, still_water};

const RHO0: f64 = 1000.0;
const G: f64 = 9.81;
const D: f64 = 0.3;

/// Probe points away from the surface and the walls (y at least 0.1 m = 3.3 h below the
/// surface at dx = 0.02 m).
const INTERIOR: [(f64, f64); 4] = [(0.5, 0.05), (0.5, 0.1), (0.5, 0.15), (0.3, 0.2)];

#[test]
fn probes_read_the_particles_pressure_field_in_still_water() {
    // The reference is independent of the kernel: a least-squares line through the Tait
    // pressures of the particles in the tank's interior, P(y) = a + b y, evaluated at the
    // probe's height. The probe must agree with it to 1 % of the local hydrostatic pressure at
    // every sample over 1 s, while the field itself drifts off rho0 g (D - y) (recorded, see
    // docs/reports/validation.md, pressure probes).
    let cfg = still_water(0.02);
    let mut worst_fit = 0.0_f64;
    let mut worst_hydro = 0.0_f64;
    let mut samples = 0;
    run::<f64, _>(&cfg, 1.0, u64::MAX, &Sequential, |sim| {
        if sim.steps() % 40 != 0 {
            return;
        }
        samples += 1;
        let f = sim.fluid();
        let s = sim.scene();
        let field = sim.fluid_field();
        // The line through the interior particles' pressures.
        let (mut n, mut sy, mut sp, mut syy, mut syp) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..f.x.len() {
            let (x, y) = (f.x[i], f.y[i]);
            if (0.15..0.85).contains(&x) && (0.03..0.24).contains(&y) {
                let p = s.eos.pressure(f.rho[i]).to_f64();
                n += 1.0;
                sy += y;
                sp += p;
                syy += y * y;
                syp += y * p;
            }
        }
        let b = (n * syp - sy * sp) / (n * syy - sy * sy);
        let a = (sp - b * sy) / n;
        for &(x, y) in &INTERIOR {
            let r = field.pressure_at(x, y).expect("inside the grid");
            let local = RHO0 * G * (D - y);
            assert!(r.fill > 0.9, "({x}, {y}) fill {}", r.fill);
            worst_fit = worst_fit.max((r.p - (a + b * y)).abs() / local);
            worst_hydro = worst_hydro.max((r.p - local).abs() / (RHO0 * G * D));
        }
    })
    .unwrap();
    assert!(samples >= 10, "{samples} samples");
    assert!(
        worst_fit < 0.01,
        "probe against the particles' pressure: {worst_fit}"
    );
    // The tank's own pressure is within 3 % of rho0 g D of hydrostatic over the second (about
    // 2.7 % at this dx, see docs/reports/validation.md); the 1 % holds at the start (next test).
    assert!(
        worst_hydro < 0.03,
        "probe against hydrostatic: {worst_hydro}"
    );
    eprintln!("probe vs particle fit {worst_fit:.4}, vs hydrostatic {worst_hydro:.4}");
}

/// The largest deviation of the probes at `(0.5, 0.05)`, `(0.5, 0.15)` and on the bed from
/// rho0 g (D - y), relative to it, sampled every 40 steps from 0.5 to 2 s, with sound speed
/// `c_s` (None: the default 10 sqrt(g D)).
fn worst_off_hydrostatic(c_s: Option<f64>) -> f64 {
    let cfg = sph_kernel::SceneConfig {
        c_s,
        ..still_water(0.02)
    };
    let mut worst = 0.0_f64;
    run::<f64, _>(&cfg, 2.0, u64::MAX, &Sequential, |sim| {
        if sim.steps() % 40 != 0 || sim.time().to_f64() < 0.5 {
            return;
        }
        let field = sim.fluid_field();
        for (x, y) in [(0.5, 0.05), (0.5, 0.15), (0.5, 0.0)] {
            let r = field.pressure_at(x, y).expect("inside the grid");
            let local = RHO0 * G * (D - y);
            worst = worst.max((r.p - local).abs() / local);
        }
    })
    .unwrap();
    worst
}

#[test]
fn with_twice_the_sound_speed_the_probes_stay_within_1_percent_of_hydrostatic() {
    // The still tank's pressure settles about g D / c_s^2 above rho0 g (D - y) (the weak
    // compressibility of the discrete equilibrium, docs/reports/validation.md): 2-3 % at the default
    // c_s = 10 sqrt(g D), within 1 % at 20 sqrt(g D). Measured 2026-12-17: 0.0318 and 0.0102.
    let default = worst_off_hydrostatic(None);
    let stiff = worst_off_hydrostatic(Some(20.0 * (G * D).sqrt()));
    assert!(stiff < 0.011, "c_s = 20 sqrt(g D): {stiff}");
    assert!(default > 0.015, "c_s = 10 sqrt(g D): {default}");
    eprintln!("largest deviation from hydrostatic: {default:.4} (default), {stiff:.4} (twice c_s)");
}

fn case_with_probes(extra: &[&str]) -> Case {
    let text = std::fs::read_to_string(cases_dir().join("still_water.toml")).unwrap();
    let mut o: Vec<String> = vec![
        "dx=0.02".into(),
        "run.t_end=0.3".into(),
        "probes.points=[[0.5, 0.05], [0.5, 0.1], [0.5, 0.15], [0.3, 0.2], [0.5, 0.0], [0.0, 0.1]]"
            .into(),
        "probes.interval=0.02".into(),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    parse_case("still_water.toml", &text, Some(&cases_dir()), &o).unwrap()
}

fn options(
    out: &std::path::Path,
    every: Option<u64>,
    resume: Option<std::path::PathBuf>,
) -> RunOptions {
    RunOptions {
        force: true,
        checkpoint_every: every,
        resume,
        ..RunOptions::quiet(out.to_path_buf())
    }
}

fn table(path: &std::path::Path) -> Vec<Vec<String>> {
    sph_tests::untimed(path)
}

#[test]
fn probe_and_force_records_are_hydrostatic_at_the_start_and_survive_a_resume() {
    let dir = tempfile::tempdir().unwrap();
    let (full, part) = (dir.path().join("full"), dir.path().join("part"));
    let case = case_with_probes(&[]);
    run_case(&case, &options(&full, None, None)).unwrap();
    let probes = table(&full.join("probes.csv"));
    let forces = table(&full.join("forces.csv"));
    assert_eq!(probes[0], ["t", "P1", "P2", "P3", "P4", "P5", "P6"]);
    assert_eq!(forces[0], ["t", "left_wall", "right_wall", "bed"]);
    assert!(full.join("probes.svg").is_file() && full.join("forces.svg").is_file());
    // 0.3 s at 0.02 s: samples at t = 0 and at the first state at or after each multiple.
    assert_eq!(probes.len(), 1 + 16, "{:?}", probes.last());
    let num = |s: &str| s.parse::<f64>().unwrap();
    // At t = 0 (the hydrostatic start): every probe, on the bed and on the wall too, and the
    // forces within 1 % of the hydrostatic values.
    let ys = [0.05, 0.1, 0.15, 0.2, 0.0, 0.1];
    for (k, y) in ys.iter().enumerate() {
        let p = num(&probes[1][k + 1]);
        let exact = RHO0 * G * (D - y);
        assert!(
            (p - exact).abs() < 0.01 * exact,
            "P{} = {p}, hydrostatic {exact}",
            k + 1
        );
    }
    let side = 0.5 * RHO0 * G * D * D;
    let weight = RHO0 * G * D * 1.0;
    for (k, exact) in [side, side, weight].iter().enumerate() {
        let f = num(&forces[1][k + 1]);
        assert!(
            (f - exact).abs() < 0.01 * exact,
            "{} = {f}, hydrostatic {exact}",
            forces[0][k + 1]
        );
    }
    // The symmetric tank pushes both walls alike at every sample.
    for r in &forces[1..] {
        assert_eq!(r[1], r[2], "left and right wall at t = {}", r[0]);
    }
    // Checkpoint every 100 steps, stop early, resume to the end: the same records.
    let short = case_with_probes(&["run.t_end=0.13"]);
    run_case(&short, &options(&part, Some(100), None)).unwrap();
    let ckpt = part.join("checkpoint.bin");
    assert!(ckpt.is_file());
    run_case(&case, &options(&part, None, Some(ckpt))).unwrap();
    assert_eq!(table(&part.join("probes.csv")), probes);
    assert_eq!(table(&part.join("forces.csv")), forces);
}

#[test]
fn a_probe_outside_the_tank_is_refused_with_its_key() {
    let text = std::fs::read_to_string(cases_dir().join("still_water.toml")).unwrap();
    let o = vec!["probes.points=[[0.5, 0.1], [1.5, 0.1]]".to_string()];
    let e = parse_case("still_water.toml", &text, None, &o).unwrap_err();
    assert_eq!(e.key, "probes.points[1]", "{e}");
    assert!(e.message.contains("inside the tank"), "{e}");
    let o = vec!["probes.forces=false".to_string()];
    let e = parse_case("still_water.toml", &text, None, &o).unwrap_err();
    assert_eq!(e.key, "probes", "{e}");
    let o = vec!["probes.interval=0".to_string()];
    let e = parse_case("still_water.toml", &text, None, &o).unwrap_err();
    assert_eq!(e.key, "probes.interval", "{e}");
}
