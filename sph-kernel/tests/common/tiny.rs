//! The tiny scene of `tiny_scene.rs`, shared with the Cortex-M program in `embedded/` (both
//! include this file), so that both run the very scene whose hash is pinned.

use sph_kernel::{PlateConfig, SceneConfig};

/// The plate's displacement series: still for 10 ms, then 4 mm up by 50 ms.
pub const MOTION: [(f64, f64); 4] = [(0.0, 0.0), (0.01, 0.0), (0.05, 0.004), (1.0, 0.004)];

/// Steps the pinned hash is taken after.
pub const STEPS: u32 = 12;

/// Fluid particles of the scene.
pub const PARTICLES: usize = 45;

/// 45 particles at dx = 0.04 m, a plate under the left half that rises during the run, a gauge,
/// Shepard every 5 steps.
pub fn config(motion: &[(f64, f64)]) -> SceneConfig<'_> {
    SceneConfig {
        dx: 0.04,
        tank_length: 0.6,
        fluid_x1: 0.6,
        depth: 0.12,
        h_over_dx: 1.5,
        shepard_period: Some(5),
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.3,
            motion,
        }),
        gauges: &[0.3],
        ..SceneConfig::default()
    }
}
