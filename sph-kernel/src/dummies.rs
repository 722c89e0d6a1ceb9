//! Fixed dummy particles, SPEC 2.3 (the paper's alternative wall method), and the sloped ramp
//! of SPEC 3.3.
//!
//! Two lines of particles at spacing dx lie behind each wall, at 0.5 dx and 1.5 dx from it,
//! fixed relative to their wall (the plate's move with the plate). They take part in every
//! neighbour sum of the fluid like fluid particles, with the wall's velocity. Their pressure is
//! interpolated from the fluid around them with the hydrostatic correction (Adami, Hu & Adams
//! 2012, for a wall at rest or moving vertically at constant speed):
//! ```text
//! P_d = sum_f (P_f + rho_f g (y_f - y_d)) W_df / sum_f W_df,   clamped at P_d >= 0
//! ```
//! (0 with no fluid neighbour), and their density follows from P_d under the Tait equation.
//! The clamp keeps a dummy from pulling fluid onto the wall at the free surface.
//!
//! The ramp (SPEC 3.3) is a solid triangle from `(x_r, h_r)` down to `(x_r + l_r, 0)` with a
//! vertical left face at `x_r`. With `ramp.walls = "dummy"` it is walled by dummies: the points
//! of the dx lattice inside it within 2h + dx/2 of its slope or its face (a staircase along the slope: the irregular
//! arrangement the paper blames for its noisy pressure). With `ramp.walls = "mirror"` it is
//! walled by ghost particles instead (`Walls::ramp_ghosts` in the boundary module).

use crate::boundary::Walls;
use crate::real::Real;

/// The ramp's geometry lives in its own module; named here too, beside its dummies.
pub use crate::ramp::Ramp;

/// Where dummies go: all tank walls (and the plate), or only the ramp.
#[derive(Clone, Copy, Debug)]
pub struct DummyLayout<R> {
    /// Spacing dx \[m\].
    pub dx: R,
    /// Tank height \[m\]: wall columns go up to it.
    pub height: R,
    /// Dummies for the tank walls, the bed and the plate (wall method "dummy").
    pub walls: bool,
    /// The ramp, if any (always dummies).
    pub ramp: Option<Ramp<R>>,
    /// Depth of the ramp's dummy layer \[m\]: the kernel support 2h plus dx/2, so that a fluid
    /// particle on the staircase slope sees a full support of wall (two lines, as on the
    /// straight walls, left holes in the staircase and the fluid sank into the ramp).
    pub depth: R,
}

/// Calls `emit(x, y, vx, vy)` for each dummy particle at the current wall positions, in a fixed
/// order: bed, left wall, right wall, plate top, plate faces, ramp.
pub fn dummies<R: Real>(walls: &Walls<R>, lay: &DummyLayout<R>, mut emit: impl FnMut(R, R, R, R)) {
    let zero = R::ZERO;
    let dx = lay.dx;
    let half = R::from_f64(0.5);
    let lines = [half * dx, (R::ONE + half) * dx];
    let plate = walls.plate;
    let in_plate = |x: R| matches!(plate, Some((x0, x1, _)) if x >= x0 && x < x1);
    if lay.walls {
        // Bed: x = -1.5 dx + i dx up to L + 1.5 dx (the corners included), except under the plate.
        let mut i = 0u32;
        loop {
            let x = R::from_u32(i) * dx - lines[1];
            if x > walls.length + lines[1] {
                break;
            }
            if !in_plate(x) {
                for d in lines {
                    emit(x, -d, zero, zero);
                }
            }
            i += 1;
        }
        // Side walls: columns behind x = 0 and x = L from 0.5 dx to the tank height.
        for wall in [zero, walls.length] {
            let mut j = 0u32;
            loop {
                let y = (R::from_u32(j) + half) * dx;
                if y > lay.height {
                    break;
                }
                for d in lines {
                    let x = if wall == zero { -d } else { wall + d };
                    emit(x, y, zero, zero);
                }
                j += 1;
            }
        }
        if let Some((x0, x1, s)) = plate {
            // Plate top: two lines below the top, moving with the plate.
            let mut i = 0u32;
            loop {
                let x = x0 + (R::from_u32(i) + half) * dx;
                if x >= x1 {
                    break;
                }
                for d in lines {
                    emit(x, s.top - d, zero, s.v);
                }
                i += 1;
            }
            if s.top >= zero {
                // Faces: columns inside the plate below the two top lines, down to the bed lines.
                let faces = [
                    (x1 < walls.length, x1 - lines[0], x1 - lines[1]),
                    (x0 > zero, x0 + lines[0], x0 + lines[1]),
                ];
                for (present, xa, xb) in faces {
                    if !present {
                        continue;
                    }
                    let mut k = 2u32;
                    loop {
                        let y = s.top - (R::from_u32(k) + half) * dx;
                        if y < -lines[1] {
                            break;
                        }
                        emit(xa, y, zero, s.v);
                        emit(xb, y, zero, s.v);
                        k += 1;
                    }
                }
            } else {
                // A sunken plate's pit: its faces are columns in the bed beside it, at rest,
                // below the bed's two lines down to the floor's (so they fill the floor's
                // concave corners).
                let faces = [
                    (x1 < walls.length, x1 + lines[0], x1 + lines[1]),
                    (x0 > zero, x0 - lines[0], x0 - lines[1]),
                ];
                for (present, xa, xb) in faces {
                    if !present {
                        continue;
                    }
                    let mut k = 2u32;
                    loop {
                        let y = zero - (R::from_u32(k) + half) * dx;
                        if y < s.top - lines[1] {
                            break;
                        }
                        emit(xa, y, zero, zero);
                        emit(xb, y, zero, zero);
                        k += 1;
                    }
                }
            }
        }
    }
    if let Some(r) = lay.ramp {
        // Lattice points inside the ramp within 2h + dx/2 of its slope or its left face: the
        // staircase arrangement along the slope that the paper blames for its noisy pressure.
        let cos = r.length / (r.length * r.length + r.height * r.height).sqrt();
        let reach = lay.depth;
        let mut i = 0u32;
        loop {
            let x = r.x0 + (R::from_u32(i) + half) * dx;
            let Some(top) = r.surface(x) else { break };
            // With ghost walls nothing else fills the solid below the bed in the concave corner
            // between the bed and the ramp's left face: there the columns go down two lines
            // below the bed, as the bed's own dummies would.
            let below = if !lay.walls && x - r.x0 < reach { 2 } else { 0 };
            let mut j = 0u32;
            loop {
                let y = (R::from_u32(j) + half) * dx - R::from_u32(below) * dx;
                if y >= top {
                    break;
                }
                let d = (top - y) * cos;
                if d < reach || x - r.x0 < reach {
                    emit(x, y, zero, zero);
                }
                j += 1;
            }
            i += 1;
        }
    }
}

/// An upper bound on the number of dummies of a layout (for buffer sizes), evaluated in f64.
pub fn dummy_capacity(
    length: f64,
    height: f64,
    dx: f64,
    walls: bool,
    plate: Option<(f64, f64, f64)>,
    ramp: Option<(f64, f64)>,
) -> usize {
    let mut n = 0.0;
    if walls {
        n += 2.0 * (length / dx + 4.0); // bed
        n += 4.0 * (height / dx + 2.0); // side walls
        if let Some((x0, x1, top_max)) = plate {
            n += 2.0 * ((x1 - x0) / dx + 2.0) + 4.0 * (top_max / dx + 3.0);
        }
    }
    if let Some((h, l)) = ramp {
        n += (l / dx + 2.0) * (h / dx + 2.0) + 16.0 * (h / dx + 8.0);
    }
    n as usize + 16
}
