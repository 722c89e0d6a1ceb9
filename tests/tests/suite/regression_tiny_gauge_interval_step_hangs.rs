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

use sph_kernel::{Scene, SceneConfig};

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
    // Fixed by validation: an interval far below any time step is refused (>= 1e-6 s).
    let e = Scene::<f64>::new(&config).unwrap_err();
    assert_eq!(e.key, "gauges.interval", "{e}");
    let ok = SceneConfig {
        gauge_interval: 1e-6,
        ..config
    };
    assert!(Scene::<f64>::new(&ok).is_ok());
}
