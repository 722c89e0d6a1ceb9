//! Hard cases stay numerically stable. Each case runs coarse and asserts bounds after every
//! step: every value finite; no fluid particle inside a wall, the plate or the ramp, none
//! outside the tank; density within a documented band around rho0; every particle present exactly
//! once (no slot lost or duplicated by the cell sort);
//! kinetic energy bounded after the forcing stops. A failure names the case, step, particle and
//! quantity. (Blow-up detection itself is in the kernel: a step that fails returns an error and
//! leaves the last good state; see `blow_up_is_an_error_with_the_last_good_state_kept`.)

use sph_kernel::boundary::Walls;
use sph_kernel::motion::PlateMotion;
use sph_kernel::{
    Arith, Error, Fx, PlateConfig, RampConfig, Real, Scene, SceneConfig, Sequential, Simulation,
    Viscosity, WallMethod,
};
use sph_tests::{still_water, Heap};

struct Bounds {
    /// Allowed |rho/rho0 - 1|.
    density: f64,
    /// After `t_quiet` [s], the mechanical energy per unit mass (kinetic plus g y) may not
    /// exceed its value at t_quiet by more than `slack` [m^2/s^2]: no energy is created once the
    /// forcing has stopped (water falling back turns potential energy into kinetic, so kinetic
    /// energy alone is not the bound).
    ke_after: Option<(f64, f64)>,
    /// Still water: the kinetic energy per unit mass after 0.5 s may not exceed this.
    ke_max: Option<f64>,
}

fn floor_at(cfg: &SceneConfig<'_>, motion: &PlateMotion<f64>, t: f64, x: f64) -> f64 {
    let walls = Walls::<f64> {
        length: cfg.tank_length,
        reach: 0.0,
        plate: cfg.plate.map(|p| (p.x0, p.x1, motion.state(t))),
        // The dummy ramp's foot is sharp.
        ramp: cfg.ramp.map(|r| sph_kernel::dummies::Ramp {
            x0: r.x0,
            height: r.height,
            length: r.length,
            foot: 0.0,
        }),
    };
    walls.floor(x)
}

/// Runs `cfg` to `t_end` checking the invariants after every step; returns the simulation's
/// step count and the largest density deviation seen.
fn run_checked<R: Real>(
    name: &str,
    cfg: &SceneConfig<'_>,
    t_end: f64,
    b: &Bounds,
    mut prepare: impl FnMut(&mut Simulation<'_, R>),
) -> (u64, f64) {
    let scene = Scene::<R>::new(cfg).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    prepare(&mut sim);
    let motion = match cfg.plate {
        Some(p) if !p.motion.is_empty() => PlateMotion::<f64>::new(p.motion).unwrap(),
        _ => PlateMotion::at_rest(),
    };
    let n0 = sim.n_fluid();
    let rho0 = cfg.rho0;
    let mut worst = 0.0_f64;
    let mut ke_quiet: Option<f64> = None;
    while sim.time().to_f64() < t_end {
        if let Err(e) = sim.step(&Sequential) {
            panic!("{name}: step {} failed: {e}", sim.steps());
        }
        let t = sim.time().to_f64();
        let f = sim.fluid();
        let (mut ke, mut pe) = (0.0, 0.0);
        for i in 0..sim.n_fluid() {
            let (x, y, vx, vy, rho) = (
                f.x[i].to_f64(),
                f.y[i].to_f64(),
                f.vx[i].to_f64(),
                f.vy[i].to_f64(),
                f.rho[i].to_f64(),
            );
            let at = |q: &str, v: f64| {
                format!(
                    "{name}: step {}, t = {t:.4} s, particle {i}: {q} = {v}",
                    sim.steps()
                )
            };
            assert!(
                x.is_finite()
                    && y.is_finite()
                    && vx.is_finite()
                    && vy.is_finite()
                    && rho.is_finite(),
                "{}",
                at("non-finite state, x", x)
            );
            assert!(
                (0.0..=cfg.tank_length).contains(&x) && y <= cfg.tank_height,
                "{}",
                at("position outside the tank, x", x)
            );
            let fl = floor_at(cfg, &motion, t, x);
            assert!(y >= fl - 1e-12, "{}", at("position inside a solid, y", y));
            let dev = (rho / rho0 - 1.0).abs();
            worst = worst.max(dev);
            assert!(dev <= b.density, "{}", at("density deviation", dev));
            ke += 0.5 * (vx * vx + vy * vy);
            pe += cfg.g * y;
        }
        if let Some(k) = b.ke_max {
            let ke = ke / sim.n_fluid() as f64;
            assert!(
                t < 0.5 || ke <= k,
                "{name}: t = {t:.3} s: kinetic energy per unit mass {ke} > {k}"
            );
        }
        if let Some((t_quiet, slack)) = b.ke_after {
            let e = (ke + pe) / sim.n_fluid() as f64;
            if t >= t_quiet {
                let e0 = *ke_quiet.get_or_insert(e);
                assert!(
                    e <= e0 + slack,
                    "{name}: t = {t:.3} s: mechanical energy per unit mass {e} > {e0} + {slack}"
                );
            }
        }
    }
    // Every particle exactly once: the ids of the slots are a permutation of 0..n (the mass of
    // a particle is a constant, so this is what mass conservation can get wrong).
    let mut seen = vec![false; n0];
    for &id in sim.fluid().id {
        let slot = seen.get_mut(id as usize);
        assert!(
            matches!(slot.as_deref(), Some(false)),
            "{name}: particle id {id} lost, duplicated or out of range"
        );
        *slot.unwrap() = true;
    }
    assert_eq!(sim.n_fluid(), n0, "{name}: particle count changed");
    (sim.steps(), worst)
}

fn motion(rise: f64, t0: f64, duration: f64) -> Vec<(f64, f64)> {
    let mut v = vec![(0.0, 0.0), (t0, 0.0)];
    for k in 1..=20 {
        let s = k as f64 / 20.0;
        v.push((
            t0 + duration * s,
            rise / 2.0 * (1.0 - (std::f64::consts::PI * s).cos()),
        ));
    }
    v.push((100.0, rise));
    v
}

/// The plate scene in a 2 m tank, 1.5 m high so that the jet a fast plate throws up the left
/// wall stays inside it (above the tank top a particle has left the domain: an error).
fn fault(dx: f64, m: &[(f64, f64)]) -> SceneConfig<'_> {
    SceneConfig {
        tank_length: 2.0,
        tank_height: 1.5,
        fluid_x1: 2.0,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.6,
            motion: m,
        }),
        ..still_water(dx)
    }
}

#[test]
fn still_water_for_ten_seconds() {
    // Density band 3 %; after the start-up the kinetic energy stays tiny.
    // Measured at dx = 0.03: the kinetic energy per unit mass creeps from 5e-7 m^2/s^2 at 1 s
    // to 1e-5 at 9 s (rms speed 4.5 mm/s); the bound on the mechanical energy is 1e-4.
    let b = Bounds {
        density: 0.03,
        ke_after: None,
        ke_max: Some(1e-4),
    };
    let (steps, worst) =
        run_checked::<f64>("still water 10 s", &still_water(0.03), 10.0, &b, |_| {});
    println!("still water 10 s: {steps} steps, max |rho/rho0 - 1| = {worst:.4}");
}

#[test]
fn a_plate_rising_four_times_faster() {
    // 0.06 m in 0.05 s (the paper's 0.2 s / 4). The plate's peak speed is 1.9 m/s and the jet
    // it throws up the left wall is faster, so c_s = 10 sqrt(g D) = 17 m/s is no longer ten
    // times the largest speed (SPEC 1.4): with it the jet falling back into the corner at
    // 0.685 s compresses the water by more than 25 % and the kernel stops the run (measured).
    // With c_s = 35 m/s (ten times 3.5 m/s) the density stays within 10 %.
    let m = motion(0.06, 0.2, 0.05);
    let cfg = SceneConfig {
        c_s: Some(35.0),
        ..fault(0.02, &m)
    };
    let b = Bounds {
        density: 0.10,
        ke_after: Some((0.5, 1e-3)),
        ke_max: None,
    };
    let (steps, worst) = run_checked::<f64>("fast plate", &cfg, 2.0, &b, |_| {});
    println!("fast plate: {steps} steps, max |rho/rho0 - 1| = {worst:.4}");
}

#[test]
fn the_sloped_ramp_with_dummy_walls() {
    // The paper's unstable case: pressure noise near the slope. Bounded here by the density band
    // (5 %) and the kinetic energy after the rise.
    let m = motion(0.06, 0.2, 0.2);
    let cfg = SceneConfig {
        walls: WallMethod::Dummy,
        ramp: Some(RampConfig {
            x0: 0.6,
            height: 0.06,
            length: 0.224,
        }),
        ..fault(0.02, &m)
    };
    let b = Bounds {
        density: 0.05,
        ke_after: Some((0.6, 1e-3)),
        ke_max: None,
    };
    let (steps, worst) = run_checked::<f64>("ramp", &cfg, 2.0, &b, |_| {});
    println!("ramp: {steps} steps, max |rho/rho0 - 1| = {worst:.4}");
}

#[test]
fn dam_break_hits_the_far_wall_and_overturns() {
    // 1 m x 2 m column in a 4 m x 3 m tank, dx 0.05, to t = 2 s (the front reaches the far wall
    // at about 0.6 s, climbs it and overturns): density band 15 % (measured peak about 10 % at
    // the impact, with c_s = 10 sqrt(2 g H)).
    let cfg = SceneConfig {
        tank_length: 4.0,
        // DualSPHysics's tank is 3 m high; the thin jet up the far wall passes 3 m at
        // t = 1.02 s and 5 m at 1.35 s (measured), which here would be a particle leaving the
        // domain: 8 m.
        tank_height: 8.0,
        fluid_x1: 1.0,
        depth: 2.0,
        dx: 0.05,
        c_s: Some(62.64),
        viscosity: Viscosity::Artificial { alpha: 0.02 },
        xsph_eps: None,
        shepard_period: Some(30),
        ..still_water(0.05)
    };
    let b = Bounds {
        density: 0.15,
        ke_after: None,
        ke_max: None,
    };
    let (steps, worst) = run_checked::<f64>("dam break", &cfg, 2.0, &b, |_| {});
    println!("dam break: {steps} steps, max |rho/rho0 - 1| = {worst:.4}");
}

#[test]
fn particles_placed_exactly_on_walls_borders_and_the_edge() {
    // Particles put exactly on the left wall, the bed, the plate's edge point and its face
    // (region borders) after the plate has risen 0.03 m at t = 0 (the series starts raised).
    let m = [(0.0, 0.03), (1.0, 0.03)];
    let cfg = fault(0.02, &m);
    let b = Bounds {
        density: 0.10,
        ke_after: None,
        ke_max: None,
    };
    run_checked::<f64>("particles on borders", &cfg, 0.3, &b, |sim| {
        let rho = sim.fluid().rho[0];
        let spots = [
            (0.0, 0.2),
            (0.6, 0.03),
            (0.6, 0.02),
            (0.6, 0.0),
            (0.3, 0.03),
            (2.0, 0.1),
            (0.61, 0.0),
        ];
        for (k, (x, y)) in spots.into_iter().enumerate() {
            // Move the particle nearest to the spot onto it.
            let f = sim.fluid();
            let i = (0..sim.n_fluid())
                .min_by(|&a, &b| {
                    let d =
                        |j: usize| (f.x[j].to_f64() - x).powi(2) + (f.y[j].to_f64() - y).powi(2);
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            let _ = k;
            assert!(sim.set_particle(
                f.id[i] as usize,
                Arith::from_f64(x),
                Arith::from_f64(y),
                Arith::ZERO,
                Arith::ZERO,
                rho
            ));
        }
    });
}

#[test]
fn a_time_step_at_the_cfl_limit() {
    // C = 0.4, twice the default: either it stays within the bounds, or the kernel stops it
    // with an error value. Here it must stay stable for 1 s of still water.
    let cfg = SceneConfig {
        cfl: 0.4,
        ..still_water(0.03)
    };
    let b = Bounds {
        density: 0.03,
        ke_after: None,
        ke_max: Some(1e-4),
    };
    run_checked::<f64>("cfl 0.4", &cfg, 1.0, &b, |_| {});
}

#[test]
fn only_ten_particles_over_the_depth() {
    let m = motion(0.06, 0.3, 0.2);
    let b = Bounds {
        density: 0.10,
        ke_after: None,
        ke_max: None,
    };
    run_checked::<f64>(
        "10 particles over the depth",
        &fault(0.03, &m),
        1.5,
        &b,
        |_| {},
    );
}

#[test]
fn each_numeric_backend_stays_stable() {
    let b = Bounds {
        density: 0.03,
        ke_after: None,
        ke_max: Some(1e-4),
    };
    run_checked::<f64>("still water f64", &still_water(0.03), 1.5, &b, |_| {});
    run_checked::<f32>("still water f32", &still_water(0.03), 1.5, &b, |_| {});
    run_checked::<Fx>("still water fixed", &still_water(0.03), 1.5, &b, |_| {});
}

#[test]
fn blow_up_is_an_error_with_the_last_good_state_kept() {
    // A particle given an absurd velocity: the step must fail with an error value naming it,
    // and the state must be the last good one.
    let scene = Scene::<f64>::new(&still_water(0.03)).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    for _ in 0..5 {
        sim.step(&Sequential).unwrap();
    }
    let f = sim.fluid();
    let s7 = f.id.iter().position(|&i| i == 7).unwrap();
    let (x, y, rho) = (f.x[s7], f.y[s7], f.rho[s7]);
    sim.set_particle(7, x, y, 1.0e6, 0.0, rho);
    let mut before = Vec::new();
    sim.visit_state(|b| before.extend_from_slice(b));
    let mut failed = None;
    for _ in 0..20 {
        if let Err(e) = sim.step(&Sequential) {
            failed = Some(e);
            break;
        }
        before.clear();
        sim.visit_state(|b| before.extend_from_slice(b));
    }
    let e = failed.expect("the blow-up is detected");
    assert!(
        matches!(e, Error::Numerical { .. } | Error::LeftDomain { .. }),
        "{e}"
    );
    let mut after = Vec::new();
    sim.visit_state(|b| after.extend_from_slice(b));
    assert!(after == before, "the failed step changed the state");
}
