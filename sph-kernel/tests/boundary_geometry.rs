//! The boundary geometry of SPEC 2.1-2.2 and 3.3 (`sph_kernel::boundary::Walls`) against ghosts,
//! regions, floors and reflections worked out by hand for fixed particles.
//!
//! All coordinates, velocities, the support radius and the plate are dyadic fractions (multiples
//! of 1/128), so a mirror image `2 l - v` is exact and a particle exactly at a border (a distance
//! of exactly 2h from a wall, exactly on a region border) is exactly there: the tables compare
//! with `==` and each `<` of the rules is tested on both sides of its border. (The slope of the
//! ramp is not dyadic: those cases compare to 1e-12.)
//!
//! Conventions of SPEC 2.1: a ghost keeps the particle's tangential velocity and reflects the
//! normal one about the wall's, `u_n,ghost = 2 u_n,wall - u_n`; the plate's top moves at `V`.
//! SPEC 2.2 regions: above the plate `TOP`, beside its face `*_FACE`, beyond the edge `*_DIAG`;
//! a border belongs to the outer side.

use sph_kernel::boundary::{region, Ghost, Walls};
use sph_kernel::dummies::Ramp;
use sph_kernel::motion::PlateState;

/// Tank length, support radius 2h.
const L: f64 = 2.0;
const R: f64 = 0.03125;
/// Plate edges, height of its top and velocity, for the plate away from the walls.
const X0: f64 = 0.5;
const X1: f64 = 1.125;
const HT: f64 = 0.0625;
const V: f64 = 0.25;
/// The particle's velocity in every case.
const VX: f64 = 0.125;
const VY: f64 = -0.25;

fn walls(plate: Option<(f64, f64, f64)>, ramp: Option<Ramp<f64>>) -> Walls<f64> {
    Walls {
        length: L,
        reach: R,
        plate: plate.map(|(x0, x1, top)| (x0, x1, PlateState { top, v: V })),
        ramp,
    }
}

/// A ghost as a tuple: (x, y, vx, vy, tag).
type G = (f64, f64, f64, f64, u8);

fn ghosts(w: &Walls<f64>, x: f64, y: f64) -> (u8, Vec<G>) {
    let reg = w.region(x, y);
    let mut g = Vec::new();
    w.ghosts(x, y, VX, VY, reg, |h: Ghost<f64>| {
        g.push((h.x, h.y, h.vx, h.vy, h.tag))
    });
    (reg, g)
}

#[track_caller]
fn check(w: &Walls<f64>, x: f64, y: f64, reg: u8, expected: &[G]) {
    let (got_reg, got) = ghosts(w, x, y);
    assert_eq!(got_reg, reg, "region of ({x}, {y})");
    assert_eq!(got, expected, "ghosts of ({x}, {y}), region {reg}");
}

// Velocities of the ghosts (VX = 0.125, VY = -0.25, plate V = 0.25):
/// Across a vertical wall at rest: (-VX, VY).
const VW: (f64, f64) = (-0.125, -0.25);
/// Across the bed: (VX, -VY).
const VB: (f64, f64) = (0.125, 0.25);
/// Across the plate's top: (VX, 2 V - VY).
const VT: (f64, f64) = (0.125, 0.75);

fn g(x: f64, y: f64, v: (f64, f64), tag: u8) -> G {
    (x, y, v.0, v.1, tag)
}

#[test]
fn ghosts_around_a_raised_plate_away_from_the_walls() {
    let w = walls(Some((X0, X1, HT)), None);
    use region::*;
    // Above the plate, far from it: nothing; within 2h of the top: one ghost across the top,
    // moving with it; exactly 2h above the top: nothing.
    check(&w, 1.0, 0.25, TOP, &[]);
    check(&w, 0.75, 0.078125, TOP, &[g(0.75, 0.046875, VT, TOP)]);
    check(&w, 0.75, 0.09375, TOP, &[]);
    // Beside the right face, near the bed: the bed ghost, the face ghost and the ghost through
    // the concave corner (edge, 0).
    check(
        &w,
        1.140625,
        0.015625,
        RIGHT_FACE,
        &[
            g(1.140625, -0.015625, VB, NONE),
            g(1.109375, 0.015625, VW, RIGHT_FACE),
            g(1.109375, -0.015625, (-0.125, 0.25), RIGHT_FACE),
        ],
    );
    // Exactly 2h above the bed: the face ghost only; exactly 2h from the face as well: none.
    check(
        &w,
        1.140625,
        0.03125,
        RIGHT_FACE,
        &[g(1.109375, 0.03125, VW, RIGHT_FACE)],
    );
    check(&w, 1.15625, 0.03125, RIGHT_FACE, &[]);
    // Beyond the edge: one ghost through the edge point (x1, top), within 2h of it only
    // (Euclidean distance: (3/128, 3/128) is 0.033 > 2h although each coordinate is < 2h).
    check(
        &w,
        1.140625,
        0.078125,
        RIGHT_DIAG,
        &[g(1.109375, 0.046875, (-0.125, 0.75), RIGHT_DIAG)],
    );
    check(&w, 1.15625, HT, RIGHT_DIAG, &[]);
    check(&w, 1.1484375, 0.0859375, RIGHT_DIAG, &[]);
    // The left edge, mirrored.
    check(
        &w,
        0.484375,
        0.015625,
        LEFT_FACE,
        &[
            g(0.484375, -0.015625, VB, NONE),
            g(0.515625, 0.015625, VW, LEFT_FACE),
            g(0.515625, -0.015625, (-0.125, 0.25), LEFT_FACE),
        ],
    );
    check(
        &w,
        0.484375,
        0.078125,
        LEFT_DIAG,
        &[g(0.515625, 0.046875, (-0.125, 0.75), LEFT_DIAG)],
    );
    // Borders belong to the outer side: the edge points are diagonal, the faces face regions.
    check(
        &w,
        X0,
        HT,
        LEFT_DIAG,
        &[g(X0, HT, (-0.125, 0.75), LEFT_DIAG)],
    );
    check(
        &w,
        X1,
        HT,
        RIGHT_DIAG,
        &[g(X1, HT, (-0.125, 0.75), RIGHT_DIAG)],
    );
    check(&w, X1, R, RIGHT_FACE, &[g(X1, R, VW, RIGHT_FACE)]);
    check(&w, X0, R, LEFT_FACE, &[g(X0, R, VW, LEFT_FACE)]);
    // Just inside the plate's span, on its top: TOP.
    assert_eq!(w.region(X1 - 0.0078125, HT), TOP);
    assert_eq!(w.region(X0 + 0.0078125, HT), TOP);
}

#[test]
fn ghosts_at_the_tank_walls_and_corners() {
    let w = walls(Some((X0, X1, HT)), None);
    use region::*;
    // Right wall near the bed (right of the plate: face region, too far from the face for a
    // face ghost): wall, bed, and the concave corner.
    check(
        &w,
        1.984375,
        0.015625,
        RIGHT_FACE,
        &[
            g(2.015625, 0.015625, VW, NONE),
            g(1.984375, -0.015625, VB, NONE),
            g(2.015625, -0.015625, (-0.125, 0.25), NONE),
        ],
    );
    check(&w, L - R, 0.25, RIGHT_DIAG, &[]);
    // Left wall, above the bed and in the corner.
    check(
        &w,
        0.015625,
        0.25,
        LEFT_DIAG,
        &[g(-0.015625, 0.25, VW, NONE)],
    );
    check(&w, R, 0.25, LEFT_DIAG, &[]);
    check(
        &w,
        0.015625,
        0.015625,
        LEFT_FACE,
        &[
            g(-0.015625, 0.015625, VW, NONE),
            g(0.015625, -0.015625, VB, NONE),
            g(-0.015625, -0.015625, (-0.125, 0.25), NONE),
        ],
    );
    // No plate: no region, the bed at rest.
    let flat = walls(None, None);
    check(&flat, 1.0, 0.015625, NONE, &[g(1.0, -0.015625, VB, NONE)]);
    check(&flat, 1.0, R, NONE, &[]);
}

#[test]
fn a_plate_against_a_wall_has_one_edge() {
    use region::*;
    // The paper's plate, against the left wall: the wall, the top and the corner between them.
    let w = walls(Some((0.0, 0.625, HT)), None);
    check(
        &w,
        0.015625,
        0.078125,
        TOP,
        &[
            g(-0.015625, 0.078125, VW, NONE),
            g(0.015625, 0.046875, VT, TOP),
            g(-0.015625, 0.046875, (-0.125, 0.75), TOP),
        ],
    );
    assert_eq!(w.region(0.0, 0.078125), TOP, "x = 0 is over the plate");
    check(
        &w,
        0.640625,
        0.078125,
        RIGHT_DIAG,
        &[g(0.609375, 0.046875, (-0.125, 0.75), RIGHT_DIAG)],
    );
    // A plate against the right wall: its left edge only.
    let w = walls(Some((1.5, L, HT)), None);
    check(
        &w,
        1.984375,
        0.078125,
        TOP,
        &[
            g(2.015625, 0.078125, VW, NONE),
            g(1.984375, 0.046875, VT, TOP),
            g(2.015625, 0.046875, (-0.125, 0.75), TOP),
        ],
    );
    assert_eq!(w.region(L, 0.078125), TOP, "x = length is over the plate");
    check(
        &w,
        1.484375,
        0.015625,
        LEFT_FACE,
        &[
            g(1.484375, -0.015625, VB, NONE),
            g(1.515625, 0.015625, VW, LEFT_FACE),
            g(1.515625, -0.015625, (-0.125, 0.25), LEFT_FACE),
        ],
    );
}

#[test]
fn a_plate_flush_with_the_bed_moves_the_bed_above_it_only() {
    use region::*;
    // top = 0: no edge, no region; the bed ghosts over the plate move with it (2 V - VY = 0.75),
    // the others are at rest; x = x1 is outside the plate.
    let w = walls(Some((0.0, 0.625, 0.0)), None);
    check(&w, 0.25, 0.015625, NONE, &[g(0.25, -0.015625, VT, NONE)]);
    check(
        &w,
        0.640625,
        0.015625,
        NONE,
        &[g(0.640625, -0.015625, VB, NONE)],
    );
    check(&w, 0.625, 0.015625, NONE, &[g(0.625, -0.015625, VB, NONE)]);
    assert_eq!(w.region(0.625, HT), NONE);
    assert_eq!(w.floor(0.25), 0.0);
}

fn ramp(x0: f64) -> Ramp<f64> {
    Ramp {
        x0,
        height: 0.0625,
        length: 0.25,
        foot: 0.0,
    }
}

#[test]
fn a_ramp_at_the_plate_edge_removes_the_edge() {
    use region::*;
    let w = walls(Some((0.0, 0.625, R)), Some(ramp(0.625)));
    // Beside the plate over the ramp: TOP within 2h of the joint (0.625, top), else no region.
    assert_eq!(w.region(0.640625, 0.046875), TOP);
    assert_eq!(w.region(0.65625, R), NONE, "exactly 2h from the joint");
    assert_eq!(w.region(0.65625, 0.0625), NONE);
    assert_eq!(w.region(0.3, 0.05), TOP);
}

#[test]
fn floor_is_the_highest_solid_under_x() {
    let w = walls(Some((X0, X1, HT)), None);
    assert_eq!(w.floor(0.75), HT);
    assert_eq!(w.floor(X0), 0.0, "x0 is beside the plate");
    assert_eq!(w.floor(X1), 0.0, "x1 is beside the plate");
    assert_eq!(w.floor(0.25), 0.0);
    assert_eq!(walls(Some((0.0, 0.625, HT)), None).floor(0.0), HT);
    let right = walls(Some((1.5, L, HT)), None);
    assert_eq!((right.floor(L), right.floor(1.5)), (HT, 0.0));
    // The ramp: 0.0625 high at x0 = 0.625, down to the bed at 0.875, linear in between.
    let w = walls(Some((0.0, 0.625, R)), Some(ramp(0.625)));
    assert_eq!(w.floor(0.3), R);
    assert_eq!(w.floor(0.625), 0.0625);
    assert_eq!(w.floor(0.75), 0.03125);
    assert_eq!(w.floor(0.875), 0.0);
    assert_eq!(w.floor(0.9), 0.0);
    // A plate overlapping the ramp: whichever is higher.
    let w = walls(Some((0.0, 0.75, R)), Some(ramp(0.625)));
    assert_eq!(w.floor(0.6875), 0.046875, "ramp above the plate's top");
    let w = walls(Some((0.0, 0.75, 0.09375)), Some(ramp(0.625)));
    assert_eq!(w.floor(0.6875), 0.09375, "plate's top above the ramp");
}

/// `contain` from `x_old` on `p`: (reflected?, p after).
fn contain(w: &Walls<f64>, x_old: f64, p: (f64, f64, f64, f64)) -> (bool, (f64, f64, f64, f64)) {
    let mut q = p;
    let hit = w.contain(x_old, &mut q);
    (hit, q)
}

#[test]
fn contain_reflects_a_particle_that_crossed_a_wall() {
    let w = walls(Some((X0, X1, HT)), None);
    // Through the tank walls and the bed: position and normal velocity mirrored.
    let cases = [
        (
            0.0078125,
            (-0.0078125, 0.25, -0.25, 0.125),
            (0.0078125, 0.25, 0.25, 0.125),
        ),
        (
            1.99,
            (2.0078125, 0.25, 0.25, 0.0),
            (1.9921875, 0.25, -0.25, 0.0),
        ),
        (
            0.25,
            (0.25, -0.0078125, 0.125, -0.5),
            (0.25, 0.0078125, 0.125, 0.5),
        ),
        // Into the plate through its right face (it was beside it): mirrored about the face.
        (
            1.1328125,
            (1.1171875, 0.03125, -0.25, 0.0),
            (1.1328125, 0.03125, 0.25, 0.0),
        ),
        // ... its left face.
        (
            0.4921875,
            (0.5078125, 0.03125, 0.25, 0.0),
            (0.4921875, 0.03125, -0.25, 0.0),
        ),
        // ... its top (it was above it): mirrored about the moving top, 2 V - v_y.
        (
            0.75,
            (0.75, 0.0546875, 0.0, -0.125),
            (0.75, 0.0703125, 0.0, 0.625),
        ),
        // Through the face and below the bed in one step: both reflections.
        (
            1.1328125,
            (1.1171875, -0.0078125, -0.25, -0.125),
            (1.1328125, 0.0078125, 0.25, 0.125),
        ),
    ];
    for (x_old, p, after) in cases {
        assert_eq!(
            contain(&w, x_old, p),
            (true, after),
            "from x_old {x_old}: {p:?}"
        );
    }
    // On a wall or above the floor: untouched.
    for p in [
        (0.75, 0.078125, 0.1, 0.1),
        (0.0, 0.25, -0.1, 0.0),
        (L, 0.25, 0.1, 0.0),
        (0.25, 0.0, 0.0, -0.1),
        (0.75, HT, 0.0, -0.1),
    ] {
        assert_eq!(contain(&w, p.0, p), (false, p), "{p:?}");
    }
    // A plate against a wall has no face there: from beside the wall it is the top.
    let left = walls(Some((0.0, 0.625, HT)), None);
    let p = (0.0078125, 0.046875, 0.0, -0.125);
    assert_eq!(
        contain(&left, 0.0, p),
        (true, (0.0078125, 0.078125, 0.0, 0.625))
    );
    let right = walls(Some((1.5, L, HT)), None);
    let p = (1.9921875, 0.046875, 0.0, -0.125);
    assert_eq!(
        contain(&right, L, p),
        (true, (1.9921875, 0.078125, 0.0, 0.625))
    );
    // A flush plate has no face: from beside it, the bed over the plate (moving at V).
    let flush = walls(Some((X0, X1, 0.0)), None);
    let p = (1.1171875, -0.0078125, -0.25, -0.125);
    assert_eq!(
        contain(&flush, 1.1328125, p),
        (true, (1.1171875, 0.0078125, -0.25, 0.625))
    );
    // Through the face onto the bed's level exactly: on the bed is not below it.
    let p = (1.1171875, 0.0, -0.25, -0.125);
    assert_eq!(
        contain(&w, 1.1328125, p),
        (true, (1.1328125, 0.0, 0.25, -0.125))
    );
    // The ramp (at rest): through its face mirrored about the face, through its slope
    // mirrored vertically about the surface where the particle is.
    let w = walls(None, Some(ramp(0.875)));
    let p = (0.8828125, 0.03125, 0.25, 0.0);
    assert_eq!(
        contain(&w, 0.8671875, p),
        (true, (0.8671875, 0.03125, -0.25, 0.0))
    );
    let p = (1.0, 0.015625, 0.0, -0.125);
    assert_eq!(contain(&w, 1.0, p), (true, (1.0, 0.046875, 0.0, 0.125)));
    // From exactly on the face (x_old = x0 is the ramp's, the border belongs to the solid's
    // top): not a face crossing, mirrored about the surface.
    let p = (0.8828125, 0.03125, 0.25, 0.0);
    assert_eq!(
        contain(&w, 0.875, p),
        (true, (0.8828125, 0.08984375, 0.25, 0.0))
    );
}

// ---------------------------------------------------------------------------------------------
// The ramp walled by mirror particles (SPEC 3.3): slope geometry is not dyadic, 1e-12.
// ---------------------------------------------------------------------------------------------

const TOL: f64 = 1e-12;

#[track_caller]
fn check_close(w: &Walls<f64>, x: f64, y: f64, v: (f64, f64), expected: &[G]) {
    let mut got = Vec::new();
    w.ghosts(x, y, v.0, v.1, w.region(x, y), |h| {
        got.push((h.x, h.y, h.vx, h.vy, h.tag))
    });
    assert_eq!(
        got.len(),
        expected.len(),
        "({x}, {y}): {got:?} against {expected:?}"
    );
    for (a, b) in got.iter().zip(expected) {
        let ok = (a.0 - b.0).abs() < TOL
            && (a.1 - b.1).abs() < TOL
            && (a.2 - b.2).abs() < TOL
            && (a.3 - b.3).abs() < TOL
            && a.4 == b.4;
        assert!(ok, "({x}, {y}): ghost {a:?}, expected {b:?}");
    }
}

/// The mass shares ([`Ghost::w`](sph_kernel::boundary::Ghost::w)) of the ghosts of a particle
/// at (x, y) moving with (VX, VY), in emission order.
fn shares_of(w: &Walls<f64>, x: f64, y: f64) -> Vec<f64> {
    let mut s = Vec::new();
    w.ghosts(x, y, VX, VY, w.region(x, y), |h| s.push(h.w));
    s
}

#[test]
fn ramp_ghosts_across_its_face_slope_and_foot() {
    use region::NONE;
    let rp = ramp(0.875);
    let w = walls(None, Some(rp));
    // The slope from (0.875, 0.0625) to the foot (1.125, 0): unit normal into the fluid
    // (h, l)/|slope| and tangent (l, -h)/|slope| from the top towards the foot.
    let len = (0.25f64 * 0.25 + 0.0625 * 0.0625).sqrt();
    let (nx, ny) = (0.0625 / len, 0.25 / len);
    let (tx, ty) = (ny, -nx);
    // Left of the face, mid-height: one ghost across the face (x = 0.875).
    check_close(&w, 0.859375, R, (VX, VY), &[g(0.890625, R, VW, NONE)]);
    // Near the bed too: the bed ghost, the face ghost, the corner ghost (0.875, 0).
    check_close(
        &w,
        0.859375,
        0.015625,
        (VX, VY),
        &[
            g(0.859375, -0.015625, VB, NONE),
            g(0.890625, 0.015625, VW, NONE),
            g(0.890625, -0.015625, (-0.125, 0.25), NONE),
        ],
    );
    // Exactly 2h left of the face, and farther: nothing from the face (the corner ghost of
    // (0.828125, 0.0078125) would pass the nearest-wall test: only the distance keeps it out).
    check_close(&w, 0.84375, R, (VX, VY), &[]);
    check_close(
        &w,
        0.84375,
        0.015625,
        (VX, VY),
        &[g(0.84375, -0.015625, VB, NONE)],
    );
    check_close(
        &w,
        0.828125,
        0.0078125,
        (VX, VY),
        &[g(0.828125, -0.0078125, VB, NONE)],
    );
    // Above the slope at 0.1 m along it and 0.01 m off it, moving with normal speed 0.3 and
    // tangential 0.1: one ghost 0.01 m below the slope, normal velocity reversed; no bed
    // ghost over the ramp's span.
    let (px, py) = (0.875 + 0.1 * tx, 0.0625 + 0.1 * ty);
    let (x, y) = (px + 0.01 * nx, py + 0.01 * ny);
    let u = (0.3 * nx + 0.1 * tx, 0.3 * ny + 0.1 * ty);
    let ug = (-0.3 * nx + 0.1 * tx, -0.3 * ny + 0.1 * ty);
    check_close(
        &w,
        x,
        y,
        u,
        &[(px - 0.01 * nx, py - 0.01 * ny, ug.0, ug.1, NONE)],
    );
    // Right of the foot, in front of the slope: the bed ghost, the slope ghost, and the ghost
    // through the concave corner at the foot (1.125, 0).
    let (x, y) = (1.126, 0.025);
    let d = (x - 0.875) * nx + (y - 0.0625) * ny;
    let slope = (x - 2.0 * d * nx, y - 2.0 * d * ny);
    let un = VX * nx + VY * ny;
    let slope_v = (VX - 2.0 * un * nx, VY - 2.0 * un * ny);
    check_close(
        &w,
        x,
        y,
        (VX, VY),
        &[
            (x, -y, VX, -VY, NONE),
            (slope.0, slope.1, slope_v.0, slope_v.1, NONE),
            (2.25 - x, -y, -VX, -VY, NONE),
        ],
    );
    // Farther than 2h above the slope: no ghost (over the ramp there is no bed ghost either).
    let (x, y) = (px + 0.05 * nx, py + 0.05 * ny);
    check_close(&w, x, y, (VX, VY), &[]);
    // Right of the foot, in front of the slope but farther than 2h from it and from the foot
    // point: nothing.
    check_close(&w, 1.126, 0.04, (VX, VY), &[]);
    // Over the slope near the foot, within 2h of the foot point but left of it: the slope
    // ghost only (the foot's corner ghost is for particles right of the foot).
    let (x, y) = (1.11, 0.01);
    let d = (x - 0.875) * nx + (y - 0.0625) * ny;
    let un = VX * nx + VY * ny;
    check_close(
        &w,
        x,
        y,
        (VX, VY),
        &[(
            x - 2.0 * d * nx,
            y - 2.0 * d * ny,
            VX - 2.0 * un * nx,
            VY - 2.0 * un * ny,
            NONE,
        )],
    );
    // Just over the ramp's top right of the face: the slope's mirror lands just right of the
    // face, where the face's ghosts hold nearly all of the solid: it carries only a small
    // share of the particle's mass, which falls to 0 at the face's line.
    let (x, y) = (0.880, 0.07);
    let d = (x - 0.875) * nx + (y - 0.0625) * ny;
    let un = VX * nx + VY * ny;
    let slope = (x - 2.0 * d * nx, y - 2.0 * d * ny);
    check_close(
        &w,
        x,
        y,
        (VX, VY),
        &[(
            slope.0,
            slope.1,
            VX - 2.0 * un * nx,
            VY - 2.0 * un * ny,
            NONE,
        )],
    );
    let share = shares_of(&w, x, y);
    assert!(share[0] > 0.0 && share[0] < 0.1, "{share:?}");
    // A plate that ends elsewhere does not lift the face's foot: the corner is on the bed.
    let w2 = walls(Some((0.0, 0.5, 0.015625)), Some(rp));
    check_close(
        &w2,
        0.859375,
        0.015625,
        (VX, VY),
        &[
            g(0.859375, -0.015625, VB, NONE),
            g(0.890625, 0.015625, VW, NONE),
            g(0.890625, -0.015625, (-0.125, 0.25), NONE),
        ],
    );
    // The face's foot on a plate 0.015625 below the ramp's top: the face is short, and the
    // face and corner ghosts share the solid under the top with the slope's.
    let w3 = walls(Some((0.0, 0.875, 0.046875)), Some(rp));
    // The face ghost (0.890625, 0.0546875), 0.0037 under the slope's line and 0.0156 right
    // of the face, carries a small share; the corner ghost (0.890625, 0.0390625), deeper, a
    // larger one; it moves with the plate.
    check_close(
        &w3,
        0.859375,
        0.0546875,
        (VX, VY),
        &[
            g(0.859375, 0.0390625, VT, region::TOP),
            g(0.890625, 0.0546875, VW, NONE),
            g(0.890625, 0.0390625, (-0.125, 0.75), NONE),
        ],
    );
    let shares = shares_of(&w3, 0.859375, 0.0546875);
    assert!(
        shares[0] == 1.0 && 0.0 < shares[1] && shares[1] < shares[2] && shares[2] < 1.0,
        "{shares:?}"
    );
    // Farther from the face: the corner ghost (0.8984375, 0.0322265625), 0.0234 right of the
    // face and 0.0237 under the slope's line, carries less than half a particle's mass (the
    // slope's ghosts carry the rest there); the face ghost lies above the slope, in the
    // fluid: dropped.
    check_close(
        &w3,
        0.8515625,
        0.0615234375,
        (VX, VY),
        &[
            g(0.8515625, 0.0322265625, VT, region::TOP),
            g(0.8984375, 0.0322265625, (-0.125, 0.75), NONE),
        ],
    );
    let shares = shares_of(&w3, 0.8515625, 0.0615234375);
    assert!(0.0 < shares[1] && shares[1] < 0.5, "{shares:?}");
    // At the ramp's height, beside the face: above the face, no face or corner ghost.
    check_close(
        &w3,
        0.859375,
        0.0625,
        (VX, VY),
        &[g(0.859375, 0.03125, VT, region::TOP)],
    );
    // A plate ending at the face lifts the face's foot: the corner ghost is mirrored about the
    // plate's top and moves with it.
    let w = walls(Some((0.0, 0.875, 0.015625)), Some(rp));
    assert_eq!(w.region(0.859375, R), region::TOP);
    check_close(
        &w,
        0.859375,
        R,
        (VX, VY),
        &[
            g(0.859375, 0.0, VT, region::TOP),
            g(0.890625, R, VW, NONE),
            g(0.890625, 0.0, (-0.125, 0.75), NONE),
        ],
    );
}
