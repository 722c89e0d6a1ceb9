//! Found by reading `Simulation::sample_gauges` while writing the `step` target (the target
//! keeps the gauge interval >= 1e-4 s, so it does not run into this).
//!
//! `Scene::new` accepts any finite `gauges.interval > 0` (`case.rs` passes it through), but
//! `sample_gauges` advances the schedule one interval at a time:
//! `while interval * next_sample <= t { next_sample += 1 }`. A step of dt then costs
//! dt / interval iterations: with `gauges.interval = 1e-12` and dt ~ 1e-4 s about 1e8 per step,
//! with 1e-15 about 1e11 (the run hangs; the time is spent before any physics).
//!
//! (The kernel tree being edited now rejects `gauges.interval < 1e-6 s` in `Scene::new`, which
//! makes this test pass; at 1e-6 a step of 1e-4 s costs 100 iterations.)
//!
//! Expected: a step's cost does not depend on the gauge interval (jump the schedule with
//! `next_sample = floor(t / interval) + 1`, computed once), or `Scene::new` rejects intervals
//! far below any time step.

use sph_kernel::{Buffers, Deriv, Scene, SceneConfig, Sequential, Simulation};
use std::time::{Duration, Instant};

#[test]
fn tiny_gauge_interval_step_hangs() {
    let gauges = [0.3];
    let config = SceneConfig {
        dx: 0.05,
        tank_length: 0.6,
        fluid_x1: 0.6,
        depth: 0.2,
        gauges: &gauges,
        gauge_interval: 1e-12,
        ..SceneConfig::default()
    };
    let scene = match Scene::<f64>::new(&config) {
        Ok(s) => s,
        Err(e) => {
            // Fixed by validation: such an interval is rejected.
            assert_eq!(e.key, "gauges.interval", "{e}");
            return;
        }
    };
    let s = scene.sizes;
    let mut reals = vec![0.0; s.reals()];
    let mut u32s = vec![0; s.u32s()];
    let mut u8s = vec![0; s.u8s()];
    let mut deriv = vec![Deriv::ZERO; s.derivs()];
    let b = Buffers::split(&mut reals, &mut u32s, &mut u8s, &mut deriv, s).unwrap();
    let mut sim = Simulation::new(scene, b).unwrap();
    sim.step(&Sequential).unwrap(); // samples at t = 0: cheap
    let start = Instant::now();
    sim.step(&Sequential).unwrap(); // catches up dt / 1e-12 intervals
    let took = start.elapsed();
    // The same step with the default interval takes well under a millisecond (48 particles).
    assert!(
        took < Duration::from_millis(100),
        "one step of a 48-particle scene took {took:?} with gauges.interval = 1e-12 s"
    );
}
