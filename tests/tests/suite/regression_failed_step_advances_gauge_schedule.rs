//! Found by the `step` target (the "an `Err` leaves the state unchanged" check, on the
//! checkpoint bytes).
//!
//! `Simulation::step` samples the gauges (step 4) before the update is checked (step 9). When
//! the update then fails, the step returns `Err` but has already advanced `next_sample` (part of
//! the checkpoint: "everything the next steps depend on") and replaced `gauge_sample()`. A
//! caller that retries or checkpoints after the error skips the sample at that time. The
//! kernel's contract (simulation/mod.rs module doc): "A step that fails ... leaves the state as it
//! was before the step".
//!
//! Expected: `write_checkpoint` bytes are identical before and after a failed step (commit the
//! gauge schedule only when the step succeeds).

use sph_kernel::{Buffers, Deriv, Error, Scene, SceneConfig, Sequential, Simulation};

fn checkpoint(sim: &Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.write_checkpoint(|b| v.extend_from_slice(b));
    v
}

#[test]
fn failed_step_advances_gauge_schedule() {
    let gauges = [0.3];
    // The hydrostatic start has rho ~ 1.0098 rho0 at the bed; an upper bound of 1.005 rho0 makes
    // the very first update fail with `Numerical` (density), after the t = 0 gauge sample.
    let config = SceneConfig {
        dx: 0.05,
        tank_length: 0.6,
        fluid_x1: 0.6,
        depth: 0.2,
        gauges: &gauges,
        density_bounds: (0.8, 1.005),
        ..SceneConfig::default()
    };
    let scene = Scene::<f64>::new(&config).unwrap();
    let s = scene.sizes;
    let mut reals = vec![0.0; s.reals()];
    let mut u32s = vec![0; s.u32s()];
    let mut u8s = vec![0; s.u8s()];
    let mut deriv = vec![Deriv::ZERO; s.derivs()];
    let b = Buffers::split(&mut reals, &mut u32s, &mut u8s, &mut deriv, s).unwrap();
    let mut sim = Simulation::new(scene, b).unwrap();
    let before = checkpoint(&sim);
    let err = sim.step(&Sequential).unwrap_err();
    assert!(matches!(err, Error::Numerical { .. }), "{err}");
    let after = checkpoint(&sim);
    // Header: "SPHK", version, real size, n, step, next_sample (bytes 28..36), reflections.
    assert_eq!(
        after[28..36],
        before[28..36],
        "next_sample advanced by a failed step"
    );
    assert_eq!(after, before, "checkpoint changed by a failed step");
}
