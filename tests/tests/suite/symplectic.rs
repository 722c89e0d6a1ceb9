//! The symplectic integrator (`integrator.scheme = "symplectic"`): still water stays at rest
//! as with Verlet; it converges in time at second order; it is stable where explicit Euler
//! blows up; a failed step (in the predictor or in the corrector) leaves the state and the
//! checkpoint untouched; a checkpoint resumes bit for bit. The thread-count determinism of the
//! symplectic step is in `determinism.rs`.

use sph_kernel::{
    Arith, Error, Integrator, PlateConfig, Scene, SceneConfig, Sequential, Simulation, Viscosity,
};
use sph_tests::{run, still_water, Heap};

/// Max speed over the run (after every step) and the final pressure error against
/// rho0 g (D - y), RMS over particles relative to rho0 g D.
fn still_water_run(integrator: Integrator, t_end: f64) -> (f64, f64) {
    let cfg = SceneConfig {
        integrator,
        ..still_water(0.02)
    };
    let (rho0, g, d) = (cfg.rho0, cfg.g, cfg.depth);
    let mut worst = 0.0_f64;
    let mut err = 0.0;
    run::<f64, _>(&cfg, t_end, u64::MAX, &Sequential, |sim| {
        let f = sim.fluid();
        for i in 0..sim.n_fluid() {
            worst = worst.max((f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i]).sqrt());
        }
        let eos = sim.scene().eos;
        let s: f64 = (0..sim.n_fluid())
            .map(|i| {
                let p = eos.pressure(f.rho[i]).to_f64();
                ((p - rho0 * g * (d - f.y[i])) / (rho0 * g * d)).powi(2)
            })
            .sum();
        err = (s / sim.n_fluid() as f64).sqrt();
    })
    .unwrap();
    (worst, err)
}

#[test]
fn still_water_stays_at_rest_as_with_verlet() {
    let (v_speed, v_err) = still_water_run(Integrator::Verlet { euler_every: 40 }, 2.0);
    let (s_speed, s_err) = still_water_run(Integrator::Symplectic, 2.0);
    assert!(s_speed <= 0.02, "symplectic: max speed {s_speed} m/s");
    assert!(s_err <= 0.02, "symplectic: pressure error {s_err}");
    // Comparable to Verlet (measured: speeds and errors within a few per cent of each other).
    assert!(
        s_err <= 1.2 * v_err && s_speed <= 2.0 * v_speed.max(1e-3),
        "symplectic {s_speed} m/s, {s_err}; Verlet {v_speed} m/s, {v_err}"
    );
}

#[test]
fn stable_where_explicit_euler_blows_up() {
    // README: explicit Euler amplifies every acoustic mode of the still tank and fails at
    // C = 0.2. Symplectic is neutrally stable at the same C.
    let euler = SceneConfig {
        integrator: Integrator::Euler,
        ..still_water(0.02)
    };
    let e = run::<f64, _>(&euler, 2.0, u64::MAX, &Sequential, |_| {});
    assert!(
        matches!(e, Err(Error::Numerical { .. } | Error::LeftDomain { .. })),
        "explicit Euler was expected to blow up: {e:?}"
    );
    let (speed, err) = still_water_run(Integrator::Symplectic, 2.0);
    assert!(speed <= 0.02 && err <= 0.02, "{speed} m/s, {err}");
}

/// A small dam break (smooth for its first 0.1 s), no Shepard filter (a filter every N steps
/// is not a function of time), run to `t_end` at Courant number `cfl`. Returns the positions,
/// each carried from the time reached to exactly `t_end` by its velocity (a second-order
/// correction for the last step's overshoot).
fn positions_at(integrator: Integrator, cfl: f64, t_end: f64) -> Vec<(f64, f64)> {
    let cfg = SceneConfig {
        dx: 0.02,
        h_over_dx: 1.5,
        tank_length: 1.0,
        tank_height: 0.6,
        fluid_x1: 0.3,
        depth: 0.3,
        shepard_period: None,
        xsph_eps: None,
        viscosity: Viscosity::Artificial { alpha: 0.02 },
        cfl,
        integrator,
        ..SceneConfig::default()
    };
    let scene = Scene::<f64>::new(&cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    while sim.time() < t_end {
        sim.step(&Sequential).unwrap();
    }
    assert_eq!(sim.wall_reflections(), 0);
    let (f, back) = (sim.fluid(), t_end - sim.time());
    // By particle number: runs with other time steps store the fluid in other orders.
    sph_host::run::id_order(f.id)
        .into_iter()
        .map(|i| i as usize)
        .map(|i| (f.x[i] + back * f.vx[i], f.y[i] + back * f.vy[i]))
        .collect()
}

fn max_distance(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt())
        .fold(0.0, f64::max)
}

#[test]
fn symplectic_converges_at_second_order_in_time() {
    let t_end = 0.1;
    let reference = positions_at(Integrator::Symplectic, 0.025, t_end);
    let e: Vec<f64> = [0.4, 0.2, 0.1]
        .iter()
        .map(|&c| max_distance(&positions_at(Integrator::Symplectic, c, t_end), &reference))
        .collect();
    let (r1, r2) = (e[0] / e[1], e[1] / e[2]);
    eprintln!("symplectic: errors {e:?} m, ratios {r1:.2} {r2:.2}");
    // Halving dt divides the error by about 4 (order 2); first order would give 2.
    assert!(r1 > 3.0 && r2 > 3.0, "errors {e:?}: ratios {r1} {r2}");
}

fn state(sim: &Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.visit_state(|b| v.extend_from_slice(b));
    v
}

fn checkpoint(sim: &Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.write_checkpoint(|b| v.extend_from_slice(b));
    v
}

#[test]
fn a_failed_step_leaves_state_and_checkpoint_untouched() {
    // A still tank with an upper density bound just above its densest particle: the run fails
    // within a few steps. Scanning the bound gives failures in the predictor (the error's time
    // is t + dt/2) and in the corrector (t + dt, after the predictor wrote the half step into
    // the fluid arrays); each must leave the state and the checkpoint as they were.
    let (dx, depth, g) = (0.05_f64, 0.2_f64, 9.81_f64);
    let c_s = 10.0 * (g * depth).sqrt();
    let rho_bed = (1.0 + 7.0 * g * (depth - 0.5 * dx) / (c_s * c_s)).powf(1.0 / 7.0);
    let (mut predictor, mut corrector) = (0, 0);
    for shepard in [None, Some(1)] {
        for k in 1..=200 {
            let hi = rho_bed * (1.0 + k as f64 * 2e-6);
            let cfg = SceneConfig {
                dx,
                tank_length: 0.6,
                fluid_x1: 0.6,
                depth,
                shepard_period: shepard,
                integrator: Integrator::Symplectic,
                density_bounds: (0.8, hi),
                ..SceneConfig::default()
            };
            let scene = Scene::<f64>::new(&cfg).unwrap();
            let mut heap = Heap::for_scene(&scene);
            let mut sim = heap.simulation(scene);
            let mut last_dt = 0.0;
            for _ in 0..60 {
                let (s0, c0) = (state(&sim), checkpoint(&sim));
                let t0 = sim.time();
                match sim.step(&Sequential) {
                    Ok(info) => last_dt = info.dt,
                    Err(e) => {
                        let time = match e {
                            Error::Numerical { time, .. } | Error::LeftDomain { time, .. } => time,
                            other => panic!("unexpected error {other}"),
                        };
                        // The time step changes little from one step to the next.
                        if time - t0 < 0.75 * last_dt {
                            predictor += 1;
                        } else {
                            corrector += 1;
                        }
                        assert!(state(&sim) == s0, "bound {hi}: {e} changed the state");
                        assert!(
                            checkpoint(&sim) == c0,
                            "bound {hi}: {e} changed the checkpoint"
                        );
                        break;
                    }
                }
            }
        }
    }
    eprintln!("{predictor} predictor, {corrector} corrector failures");
    assert!(
        predictor > 0 && corrector > 0,
        "the scan should fail in both stages: {predictor} predictor, {corrector} corrector failures"
    );
}

#[test]
fn checkpoint_resumes_bit_for_bit() {
    // The symplectic step carries no state between steps (the step-start copy is scratch),
    // but the moving plate is evaluated at t + dt/2 and the gauges at t: resume across both.
    let motion = [(0.0, 0.0), (0.02, 0.0), (0.1, 0.01), (1.0, 0.01)];
    let cfg = SceneConfig {
        tank_length: 1.5,
        fluid_x1: 1.5,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.6,
            motion: &motion,
        }),
        gauges: &[0.6, 1.0],
        integrator: Integrator::Symplectic,
        ..still_water(0.03)
    };
    let (n_total, k) = (400, 157);
    let scene = Scene::<f64>::new(&cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut full = heap.simulation(scene.clone());
    for _ in 0..n_total {
        full.step(&Sequential).unwrap();
    }
    let mut heap2 = Heap::for_scene(&scene);
    let mut first = heap2.simulation(scene.clone());
    for _ in 0..k {
        first.step(&Sequential).unwrap();
    }
    let ckpt = checkpoint(&first);
    let mut heap3 = Heap::for_scene(&scene);
    let mut resumed = heap3.simulation(scene);
    resumed.restore_checkpoint(&ckpt).unwrap();
    while resumed.steps() < n_total {
        resumed.step(&Sequential).unwrap();
    }
    assert!(state(&resumed) == state(&full), "resumed run differs");
}
