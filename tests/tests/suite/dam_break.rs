//! The dam break (SPEC 4) of `cases/dam_break.toml`, coarse (dx = 0.04 m, 1,250 particles,
//! about 4,600 steps, ~3 s in release), run through the kernel and measured with
//! `sph_host::instruments::dambreak::DamBreakProbe` against Martin & Moyce (1952), n^2 = 2.

use sph_host::case::load_case;
use sph_host::instruments::dambreak::DamBreakProbe;
use sph_kernel::{Arith, Integrator, SceneConfig, Sequential, Viscosity, WallMethod};
use sph_tests::{cases_dir, run};

/// Coarse spacing of this test \[m\].
const DX: f64 = 0.04;
/// End time \[s\]: T = t sqrt(2 g/a) = 3.96 for a = 1 m.
const T_END: f64 = 0.8;
/// Front and height sampling interval \[s\] (`gauges.interval` of the case file).
const INTERVAL: f64 = 0.005;

/// `cases/dam_break.toml` at spacing `dx`: a column 1 m wide and 2 m high against the left wall
/// of a 4 m x 3 m tank, ghost walls, artificial viscosity alpha = 0.02, no XSPH, Shepard every
/// 30 steps, Verlet, h/dx = 1.5, c_s = 10 sqrt(2 g 2 m).
fn dam_break(dx: f64) -> SceneConfig<'static> {
    SceneConfig {
        tank_length: 4.0,
        tank_height: 3.0,
        fluid_x0: 0.0,
        fluid_x1: 1.0,
        depth: 2.0,
        dx,
        h_over_dx: 1.5,
        rho0: 1000.0,
        g: 9.81,
        c_s: Some(62.64),
        viscosity: Viscosity::Artificial { alpha: 0.02 },
        xsph_eps: None,
        shepard_period: Some(30),
        density_filter: Default::default(),
        density_diffusion: Default::default(),
        cfl: 0.2,
        integrator: Integrator::Verlet { euler_every: 40 },
        hydrostatic_ghosts: true,
        edge_bed_regions: false,
        edge_image: Default::default(),
        walls: WallMethod::Ghost,
        plate: None,
        ramp: None,
        ramp_walls: Default::default(),
        gauges: &[],
        gauge_interval: INTERVAL,
        density_bounds: (0.8, 1.25),
    }
}

#[test]
fn the_scene_of_this_test_is_the_case_file() {
    // `kind = generic` so that this check does not depend on the host knowing `dam_break`.
    let case = load_case(
        &cases_dir().join("dam_break.toml"),
        &[format!("dx={DX}"), "kind=generic".into()],
    )
    .expect("cases/dam_break.toml parses");
    let from_file = case.scene_config().expect("a valid scene");
    assert_eq!(format!("{from_file:?}"), format!("{:?}", dam_break(DX)));
    assert_eq!(case.t_end, T_END);
}

#[test]
fn the_coarse_dam_break_follows_martin_and_moyce() {
    let cfg = dam_break(DX);
    let (length, height) = (cfg.tank_length, cfg.tank_height);
    let mut probe = DamBreakProbe::for_scene(&cfg);
    let mut next = 0u64;
    let mut sample = |t: f64, x: &[f64], y: &[f64], probe: &mut DamBreakProbe| {
        if t >= next as f64 * INTERVAL {
            while next as f64 * INTERVAL <= t {
                next += 1;
            }
            probe.sample(t, x, y);
        }
    };
    let mut reflections = 0;
    let (steps, _) = run::<f64, _>(&cfg, T_END, u64::MAX, &Sequential, |sim| {
        let f = sim.fluid();
        let x: Vec<f64> = f.x.iter().map(|v| v.to_f64()).collect();
        let y: Vec<f64> = f.y.iter().map(|v| v.to_f64()).collect();
        // No particle leaves the tank (the kernel would also stop with LeftDomain).
        for (i, (&xi, &yi)) in x.iter().zip(&y).enumerate() {
            assert!(
                (0.0..=length).contains(&xi) && (0.0..=height).contains(&yi),
                "step {}: particle {i} left the tank at ({xi}, {yi})",
                sim.steps()
            );
        }
        sample(sim.time().to_f64(), &x, &y, &mut probe);
        reflections = sim.wall_reflections();
    })
    .expect("the dam break runs to its end without a numerical failure");
    let (t, z, h) = (probe.times(), probe.big_z(), probe.big_h());
    assert!(t.len() > 150, "{} samples in {steps} steps", t.len());
    assert!(z.iter().chain(&h).all(|v| v.is_finite()));
    eprintln!("{steps} steps, {reflections} wall reflections");

    // The front advances monotonically (within one spacing) until it reaches the far wall.
    let tol = DX / probe.a;
    let wall = (length - 2.0 * DX) / probe.a;
    let mut furthest = z[0];
    for k in 1..z.len() {
        if furthest >= wall {
            break;
        }
        assert!(
            z[k] >= furthest - tol,
            "front went back from Z = {furthest} to {} at t = {}",
            z[k],
            t[k]
        );
        furthest = furthest.max(z[k]);
    }
    assert!(
        furthest >= wall,
        "the front never reached the far wall (Z = {furthest})"
    );

    // The column on the left wall falls, monotonically within a spacing, to about MM's 0.39
    // at tau = 2.5.
    let tol_h = DX / (probe.n2 * probe.a);
    for k in 1..h.len() {
        assert!(
            h[k] <= h[..k].iter().cloned().fold(f64::MAX, f64::min) + tol_h,
            "wall height rose to H = {} at t = {}",
            h[k],
            t[k]
        );
    }
    let h_end = *h.last().unwrap();
    assert!((0.3..0.5).contains(&h_end), "H at the end = {h_end}");

    let m = probe.metrics();
    let get = |key: &str| -> f64 {
        m.iter()
            .find(|(k, _)| k == key)
            .unwrap_or_else(|| panic!("no {key}"))
            .1
            .parse()
            .unwrap()
    };
    eprintln!("{m:?}");
    // Measured at dx = 0.04 (f64, any thread count): front_rms_error = 0.323 over the 13 MM
    // Table 2 points with T <= 3 (0.329 at dx = 0.02). It is dominated by MM's release delay:
    // the simulated front leads from the start and the best time shift, 0.27 in T, brings the
    // RMS to 0.035. Bound: the measured value plus about 25 %, so a change that slows or
    // speeds the front by ~2 spacings fails, while the delay itself is not held against the code.
    assert_eq!(get("front_points"), 13.0);
    let front = get("front_rms_error");
    assert!(front < 0.40, "front_rms_error = {front}");
    // The shape of the curve once MM's start-up delay is taken out: measured 0.035.
    let shifted = get("front_rms_error_shifted");
    assert!(shifted < 0.07, "front_rms_error_shifted = {shifted}");
    // Back-wall height: measured 0.011 over the 11 Table 6 points with tau <= 2.5 (H is in
    // units of the column height; 0.011 is a fifth of a spacing at this resolution).
    let height_err = get("height_rms_error");
    assert!(height_err < 0.03, "height_rms_error = {height_err}");
}

#[test]
fn the_square_column_is_measured_against_the_square_columns_data() {
    // `cases/dam_break_square.toml` (n^2 = 1) at dx = 0.04 m (625 particles, ~6,000 steps),
    // through the host as `sph run` drives it.
    use sph_host::run::{run_case, RunOptions};
    let case = load_case(
        &cases_dir().join("dam_break_square.toml"),
        &[format!("dx={DX}"), "run.snapshots=[]".into()],
    )
    .expect("cases/dam_break_square.toml parses");
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        write_files: false,
        ..RunOptions::quiet(dir.path().to_path_buf())
    };
    let out = run_case(&case, &opts).expect("the square column runs to its end");
    let get = |key: &str| -> f64 {
        out.get(key)
            .unwrap_or_else(|| panic!("no {key}"))
            .parse()
            .unwrap()
    };
    eprintln!("{:?}", out.summary);
    // The square column's 16 front points with T <= 3 (the n^2 = 2 table has 13 there).
    assert_eq!(get("front_points"), 16.0);
    assert_eq!(get("height_points"), 7.0);
    // Measured at dx = 0.04: front_rms_error 0.459, front_sheet_rms_error 0.289 (the sheet
    // at least 0.05 a deep trails the one-particle tongue), height_rms_error 0.020. Bounds:
    // the measured values plus about 20 %.
    let (front, sheet) = (get("front_rms_error"), get("front_sheet_rms_error"));
    assert!(front < 0.55, "front_rms_error = {front}");
    assert!(sheet < 0.35, "front_sheet_rms_error = {sheet}");
    assert!(
        sheet < front,
        "the sheet front {sheet} should trail the detected front {front}"
    );
    assert!(get("front_sheet_t_end_Z") <= get("front_t_end_Z"));
    let height = get("height_rms_error");
    assert!(height < 0.03, "height_rms_error = {height}");
}
