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

/// The fixed ramp on the bed (SPEC 3.3).
#[derive(Clone, Copy, Debug)]
pub struct Ramp<R> {
    /// x of the ramp's top and of its vertical left face \[m\].
    pub x0: R,
    /// Height of the top \[m\].
    pub height: R,
    /// Horizontal length of the slope \[m\].
    pub length: R,
    /// Tangent length \[m\] of the arc that rounds the foot, the concave corner where the slope
    /// meets the bed: the arc touches the slope and the bed this far from the corner (0: a
    /// sharp foot, as the dummy ramp has). The mirrored ramp needs it: across a smooth wall every
    /// particle has one mirror image that moves continuously with it, where the sharp
    /// 165-degree corner can only be tiled by images that appear and vanish in pairs.
    pub foot: R,
}

impl<R: Real> Ramp<R> {
    /// Height of the ramp's straight surface at x \[m\], or `None` outside its span (the rounded
    /// foot not included: [`Ramp::floor`]).
    #[inline]
    pub fn surface(&self, x: R) -> Option<R> {
        if x >= self.x0 && x <= self.x0 + self.length {
            Some(self.height * (R::ONE - (x - self.x0) / self.length))
        } else {
            None
        }
    }

    /// Height of the ramp's solid at x \[m\], the rounded foot included (it reaches
    /// `foot` beyond the slope's end over the bed), or `None` outside that span.
    #[inline]
    pub fn floor(&self, x: R) -> Option<R> {
        if self.foot > R::ZERO {
            let (_, _, len) = self.normal();
            let (cx, cy, radius) = self.foot_arc(len);
            let xa = self.x0 + self.length - self.foot * self.length / len;
            if x >= xa && x <= cx {
                let e = x - cx;
                return Some(cy - (radius * radius - e * e).sqrt());
            }
        }
        self.surface(x)
    }

    /// Where the ramp's solid ends over the bed \[m\]: the slope's end, or the rounded foot's
    /// tangent point on the bed.
    #[inline]
    pub fn end(&self) -> R {
        self.x0 + self.length + self.foot
    }

    /// The rounded foot's arc for the slope length `len` (of [`Ramp::normal`]): centre
    /// `(x_c, y_c)` and radius \[m\]. The centre stands above the arc's tangent point on the
    /// bed ([`Ramp::end`]), at the radius `foot (|slope| + length) / height` (the tangent length
    /// over the tangent of half the corner's angle).
    #[inline]
    pub fn foot_arc(&self, len: R) -> (R, R, R) {
        let radius = self.foot * (len + self.length) / self.height;
        (self.end(), radius, radius)
    }
}

impl<R: Real> Ramp<R> {
    /// The slope's unit normal, pointing into the fluid, and its length:
    /// `(n_x, n_y, |slope|)` with `n = (height, length) / |slope|` (one square root).
    #[inline]
    pub fn normal(&self) -> (R, R, R) {
        let len = (self.length * self.length + self.height * self.height).sqrt();
        (self.height / len, self.length / len, len)
    }

    /// Signed distance \[m\] of (x, y) from the slope's line, positive on the fluid side,
    /// and the position along the slope \[m\] from the top `(x0, height)` (0 at the top,
    /// `|slope|` at the foot), for the normal `(nx, ny)` of [`Ramp::normal`].
    #[inline]
    pub fn slope_coordinates(&self, nx: R, ny: R, x: R, y: R) -> (R, R) {
        let (ex, ey) = (x - self.x0, y - self.height);
        (ex * nx + ey * ny, ex * ny - ey * nx)
    }

    /// The mirror image of a point (x, y) with velocity (vx, vy) across the slope's line, for
    /// the normal `(nx, ny)` of [`Ramp::normal`]: `r - 2 d n` and `u - 2 (u . n) n` (slip: the
    /// tangential velocity kept, the normal one reversed; the ramp is at rest).
    #[inline]
    pub fn reflect(&self, nx: R, ny: R, x: R, y: R, vx: R, vy: R) -> (R, R, R, R) {
        let (d, _) = self.slope_coordinates(nx, ny, x, y);
        let un = vx * nx + vy * ny;
        (
            x - (d + d) * nx,
            y - (d + d) * ny,
            vx - (un + un) * nx,
            vy - (un + un) * ny,
        )
    }
}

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
