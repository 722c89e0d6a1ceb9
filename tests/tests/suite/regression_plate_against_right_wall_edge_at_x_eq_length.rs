//! Found by the `ghosts` target (its `contain` check; the region check has the same cause).
//!
//! A plate against the right wall (`plate.x1 == tank.length`, accepted by `Scene::new`) is not
//! treated like a plate against the left wall (`plate.x0 == 0`):
//! - `Walls::floor` (via `over_plate`: `x < x1 && (x > x0 || x0 <= 0)`) counts the border
//!   `x == x0 == 0` as over the plate, but `x == x1 == length` as outside it: on the line
//!   x = length the floor is the bed, so a particle there below the plate top counts as fluid,
//!   while `Walls::region` calls it TOP (above the plate) and mirrors it across the top;
//! - `Walls::contain` decides "entered through the right face" from `x_old >= x1`, even when
//!   there is no right face (`x1 == length`, where `region` has `right_edge == false`): a
//!   particle on the right wall above the plate that moves down into the plate top is reflected
//!   about x1, i.e. through the right wall, and ends at x > length (the step then fails with
//!   `LeftDomain`).
//!
//! Expected: the right border behaves like the left one (`x == x1 >= length` is over the
//! plate), and `contain` reflects about the right face only when the plate has one
//! (`x1 < length`, as in `region`).

use sph_kernel::boundary::{region, Walls};
use sph_kernel::motion::PlateState;

fn plate_at_both_walls(top: f64) -> (Walls<f64>, Walls<f64>) {
    let s = PlateState { top, v: 0.0 };
    let left = Walls {
        length: 2.0,
        reach: 0.026,
        plate: Some((0.0, 0.6, s)),
        ramp: None,
    };
    let right = Walls {
        length: 2.0,
        reach: 0.026,
        plate: Some((1.4, 2.0, s)),
        ramp: None,
    };
    (left, right)
}

#[test]
fn floor_at_the_wall_is_the_plate_top_on_both_sides() {
    let (left, right) = plate_at_both_walls(0.05);
    assert_eq!(left.floor(0.0), 0.05, "plate against the left wall");
    assert_eq!(
        right.floor(2.0),
        0.05,
        "plate against the right wall: floor at x = length"
    );
    // A point on the right wall below the plate top is inside the plate, yet `region` calls it
    // TOP while `floor` lets it be fluid.
    assert_eq!(right.region(2.0, 0.03), region::TOP);
}

#[test]
fn contain_plate_against_right_wall_reflects_about_the_top() {
    let (_, w) = plate_at_both_walls(0.05);
    let (x_old, y_old) = (2.0, 0.06); // on the right wall, above the plate top: valid
    assert!(y_old >= w.floor(x_old));
    // Moves down-left (by less than h = 0.013) into the plate top.
    let mut q = (1.995, 0.045, -0.5, -1.5);
    assert!(w.contain(x_old, &mut q));
    assert!(
        q.0 >= 0.0 && q.0 <= w.length && q.1 >= w.floor(q.0),
        "contain left the particle outside: {q:?}"
    );
}
