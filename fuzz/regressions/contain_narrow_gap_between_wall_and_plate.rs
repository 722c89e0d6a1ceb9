//! Found by the `ghosts` target (its `contain` check).
//!
//! `Walls::contain` reflects a particle that crossed a wall within one step. When the plate's
//! left face is closer to the left wall than the particle's step (a gap `0 < plate.x0 < 2h`,
//! which `Scene::new` accepts), a particle in that gap that moves left through the wall is
//! reflected to the right of `x0`, i.e. into the raised plate; it was left of the plate before
//! (`x_old <= x0`), so it is then reflected about the face, which sends it back through the left
//! wall: it ends at x < 0. The step then fails with `LeftDomain` although the particle moved by
//! less than h. The mirror case happens at the right face with `tank.length - plate.x1 < 2h`.
//!
//! The ramp's left face (dummy walls) has the same problem: a ramp whose face is closer to the
//! left wall than half a step (`0 < ramp.x0 < step / 2`) sends a particle from the gap through
//! the wall, then into the ramp, then about its face back through the wall. (The ramp test
//! `x_old < r.x0 && p.0 >= r.x0` also does not check that the particle is inside the ramp: a
//! particle that passes beyond a ramp shorter than one step is reflected about a face it did not
//! cross.)
//!
//! Fixed in f391f30 by validation: `Scene::new` refuses plate gaps (x0, or length - x1) and a
//! ramp gap (ramp.x0) in (0, 2h), and ramps shorter than 4h (the `scene_refuses_*` tests
//! below). `Walls::contain` itself is unchanged, so the three `Walls`-level tests, which build
//! such walls directly, still fail; they are `#[ignore]`d and kept as documentation.
//!
//! Expected: after `contain`, a particle that moved by less than h from a valid position lies
//! in the fluid domain (0 <= x <= L, y >= floor(x)), e.g. by repeating the reflections until
//! none applies, or by rejecting gaps narrower than 2h in `Scene::new`.

use sph_kernel::boundary::Walls;
use sph_kernel::motion::PlateState;

fn in_domain(w: &Walls<f64>, x: f64, y: f64) -> bool {
    x >= 0.0 && x <= w.length && y >= w.floor(x)
}

#[test]
#[ignore = "unreachable through Scene::new since f391f30 (gaps < 2h refused); Walls::contain unchanged"]
fn contain_narrow_gap_between_wall_and_plate() {
    // h = 0.013 m (reach 2h); a 5 cm plate top, its left face 2 mm from the left wall.
    let w = Walls::<f64> {
        length: 2.0,
        reach: 0.026,
        plate: Some((0.002, 0.6, PlateState { top: 0.05, v: 0.0 })),
        ramp: None,
    };
    let (x_old, y_old) = (0.001, 0.04); // in the gap, below the plate top: valid
    assert!(in_domain(&w, x_old, y_old));
    // Moves 8 mm (< h) to the left within one step.
    let mut q = (x_old - 0.008, y_old, -1.0, 0.0);
    let hit = w.contain(x_old, &mut q);
    assert!(hit);
    assert!(
        in_domain(&w, q.0, q.1),
        "contain left the particle outside the tank: {q:?}"
    );
}

#[test]
#[ignore = "unreachable through Scene::new since f391f30 (gaps < 2h refused); Walls::contain unchanged"]
fn contain_narrow_gap_at_the_right_face() {
    let w = Walls::<f64> {
        length: 2.0,
        reach: 0.026,
        plate: Some((1.0, 1.998, PlateState { top: 0.05, v: 0.0 })),
        ramp: None,
    };
    let (x_old, y_old) = (1.999, 0.04);
    assert!(in_domain(&w, x_old, y_old));
    let mut q = (x_old + 0.008, y_old, 1.0, 0.0);
    w.contain(x_old, &mut q);
    assert!(
        in_domain(&w, q.0, q.1),
        "contain left the particle outside the tank: {q:?}"
    );
}

#[test]
#[ignore = "unreachable through Scene::new since f391f30 (gaps < 2h refused); Walls::contain unchanged"]
fn contain_narrow_gap_between_wall_and_ramp() {
    use sph_kernel::dummies::Ramp;
    // Dummy walls with a ramp (SPEC 3.3 dimensions) whose face is 3 mm from the left wall.
    let w = Walls::<f64> {
        length: 2.0,
        reach: 0.026,
        plate: None,
        ramp: Some(Ramp {
            x0: 0.003,
            height: 0.06,
            length: 0.224,
        }),
    };
    let (x_old, y_old) = (0.001, 0.002); // in the gap, on the bed: valid
    assert!(in_domain(&w, x_old, y_old));
    let mut q = (x_old - 0.008, y_old, -1.0, 0.0);
    w.contain(x_old, &mut q);
    assert!(
        in_domain(&w, q.0, q.1),
        "contain left the particle outside the tank: {q:?}"
    );
}

/// The scenes of the three tests above (h = 0.013 m) are refused.
#[test]
fn scene_refuses_gaps_narrower_than_2h() {
    use sph_kernel::{PlateConfig, RampConfig, Scene, SceneConfig, WallMethod};
    let motion = [(0.0, 0.0), (0.1, 0.05)];
    let base = SceneConfig {
        dx: 0.01,
        h_over_dx: 1.3,
        tank_length: 2.0,
        fluid_x1: 2.0,
        depth: 0.3,
        ..SceneConfig::default()
    };
    let plate = |x0, x1| SceneConfig {
        plate: Some(PlateConfig {
            x0,
            x1,
            motion: &motion,
        }),
        ..base
    };
    assert!(
        Scene::<f64>::new(&plate(0.002, 0.6)).is_err(),
        "left gap 2 mm"
    );
    assert!(
        Scene::<f64>::new(&plate(1.0, 1.998)).is_err(),
        "right gap 2 mm"
    );
    assert!(
        Scene::<f64>::new(&plate(0.0, 0.6)).is_ok(),
        "against the left wall"
    );
    assert!(
        Scene::<f64>::new(&plate(1.0, 2.0)).is_ok(),
        "against the right wall"
    );
    assert!(Scene::<f64>::new(&plate(0.03, 0.6)).is_ok(), "gap >= 2h");
    let ramp = |x0| SceneConfig {
        walls: WallMethod::Dummy,
        ramp: Some(RampConfig {
            x0,
            height: 0.06,
            length: 0.224,
        }),
        ..base
    };
    assert!(
        Scene::<f64>::new(&ramp(0.003)).is_err(),
        "ramp 3 mm from the wall"
    );
    assert!(Scene::<f64>::new(&ramp(0.6)).is_ok());
}
