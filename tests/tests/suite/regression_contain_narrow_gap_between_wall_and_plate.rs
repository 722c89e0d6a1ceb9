//! Found by the `ghosts` fuzz target (its `contain` check; the reproduction is in
//! fuzz/regressions/contain_narrow_gap_between_wall_and_plate.rs).
//!
//! `Walls::contain` reflects a particle that crossed a wall within one step. In a gap narrower
//! than 2h between a tank wall and the plate's face (or the ramp's), a particle that moves
//! through the wall is reflected into the solid, then about its face, back through the wall.
//! Such a slot holds no particle row; the fix refuses the geometry in `Scene::new`: the plate
//! touches a wall or stands at least 2h from it, and so does the ramp.

use sph_kernel::{PlateConfig, RampConfig, Scene, SceneConfig, WallMethod};

fn base(dx: f64) -> SceneConfig<'static> {
    SceneConfig {
        dx,
        h_over_dx: 1.5,
        tank_length: 2.0,
        fluid_x1: 2.0,
        ..SceneConfig::default()
    }
}

#[test]
fn contain_narrow_gap_between_wall_and_plate() {
    let m = [(0.0, 0.05), (1.0, 0.05)];
    // h = 0.015: a plate 0.01 m from the left wall is refused, 0 and 0.04 are accepted.
    let cfg = |x0: f64| SceneConfig {
        plate: Some(PlateConfig {
            x0,
            x1: 0.6,
            motion: &m,
        }),
        ..base(0.01)
    };
    assert_eq!(Scene::<f64>::new(&cfg(0.01)).unwrap_err().key, "plate.x0");
    assert!(Scene::<f64>::new(&cfg(0.0)).is_ok());
    assert!(Scene::<f64>::new(&cfg(0.04)).is_ok());
}

#[test]
fn contain_narrow_gap_at_the_right_face() {
    let m = [(0.0, 0.05), (1.0, 0.05)];
    let cfg = |x1: f64| SceneConfig {
        plate: Some(PlateConfig {
            x0: 0.0,
            x1,
            motion: &m,
        }),
        ..base(0.01)
    };
    assert_eq!(Scene::<f64>::new(&cfg(1.99)).unwrap_err().key, "plate.x1");
    assert!(Scene::<f64>::new(&cfg(2.0)).is_ok());
    assert!(Scene::<f64>::new(&cfg(1.9)).is_ok());
}

#[test]
fn contain_narrow_gap_between_wall_and_ramp() {
    let cfg = |x0: f64| SceneConfig {
        walls: WallMethod::Dummy,
        ramp: Some(RampConfig {
            x0,
            height: 0.06,
            length: 0.224,
        }),
        ..base(0.01)
    };
    assert_eq!(Scene::<f64>::new(&cfg(0.001)).unwrap_err().key, "ramp.x0");
    assert!(Scene::<f64>::new(&cfg(0.6)).is_ok());
}
