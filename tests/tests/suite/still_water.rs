//! The still-water tank stays hydrostatic (issue: the kernel and the still-water tank).
//! Resolution dx = 0.02 m (750 particles) for 2 s, small enough for CI.

use sph_kernel::{Arith, Sequential};
use sph_tests::{run, still_water};

#[test]
fn still_water_stays_hydrostatic_for_two_seconds() {
    let dx = 0.02;
    let cfg = still_water(dx);
    let (rho0, g, d, length) = (cfg.rho0, cfg.g, cfg.depth, cfg.tank_length);
    let mut worst_speed = 0.0_f64;
    let mut y_max = f64::MIN;
    let mut final_state = None;
    let mut volume0 = None;
    run::<f64, _>(&cfg, 2.0, u64::MAX, &Sequential, |sim| {
        let f = sim.fluid();
        // The SPH volume of the water, sum m / rho, after the first step.
        volume0.get_or_insert_with(|| f.rho.iter().map(|&r| f.m / r).sum::<f64>());
        for i in 0..sim.n_fluid() {
            let (x, y) = (f.x[i], f.y[i]);
            assert!(
                (0.0..=length).contains(&x) && y >= 0.0,
                "step {}: particle {i} through a wall at ({x}, {y})",
                sim.steps()
            );
            worst_speed = worst_speed.max((f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i]).sqrt());
            y_max = y_max.max(y);
        }
        final_state = Some((
            f.y.to_vec(),
            f.rho.to_vec(),
            f.m,
            sim.scene().eos,
            sim.wall_reflections(),
        ));
    })
    .unwrap();
    let (y, rho, m, eos, reflections) = final_state.unwrap();
    assert_eq!(reflections, 0, "no particle needed the wall safety net");
    // Pressure against rho0 g (D - y), RMS relative to rho0 g D.
    let n = y.len() as f64;
    let err = (y
        .iter()
        .zip(&rho)
        .map(|(&y, &r)| {
            let p = eos.pressure(r).to_f64();
            ((p - rho0 * g * (d - y)) / (rho0 * g * d)).powi(2)
        })
        .sum::<f64>()
        / n)
        .sqrt();
    assert!(err <= 0.02, "pressure_rms_error_rel = {err}");
    assert!(worst_speed <= 0.02, "max speed {worst_speed} m/s");
    assert!(
        y_max <= d + dx,
        "a particle rose to {y_max} m, more than dx above the surface"
    );
    // Volume: the water's SPH volume sum m/rho stays that of the start. The particle mass is
    // a constant, so a density drift (a leak of density through a wall, a continuity sum of
    // the wrong sign or size) is what would change it; the hydrostatic compression itself is
    // 0.1 % (P/(7 B) at the bed).
    let volume: f64 = rho.iter().map(|&r| m / r).sum();
    let v0 = volume0.unwrap();
    let drift = volume / v0 - 1.0;
    println!("SPH volume {volume:.6} m^2 against {v0:.6} m^2 after the first step ({drift:+.2e})");
    assert!(
        drift.abs() <= VOLUME_DRIFT,
        "SPH volume drifted by {drift:+.3e}"
    );
}

/// Allowed relative drift of the SPH volume over 2 s: measured -6.5e-5 at dx = 0.02 on
/// 2026-12-17; five times that, a third of the hydrostatic compression.
const VOLUME_DRIFT: f64 = 3e-4;
