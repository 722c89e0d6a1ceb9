//! The still-water tank stays hydrostatic (issue: the kernel and the still-water tank).
//! Resolution dx = 0.02 m (750 particles) for 2 s, small enough for CI.

use sph_kernel::{Real, Sequential};
use sph_tests::{run, still_water};

#[test]
fn still_water_stays_hydrostatic_for_two_seconds() {
    let dx = 0.02;
    let cfg = still_water(dx);
    let (rho0, g, d, length) = (cfg.rho0, cfg.g, cfg.depth, cfg.tank_length);
    let mut worst_speed = 0.0_f64;
    let mut y_max = f64::MIN;
    let mut final_state = None;
    run::<f64, _>(&cfg, 2.0, u64::MAX, &Sequential, |sim| {
        let f = sim.fluid();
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
    // Mass: no particle is lost, and the one mass is rho0 dx^2.
    assert_eq!(y.len(), 750);
    assert!((m - rho0 * dx * dx).abs() <= 1e-9 * m);
}
