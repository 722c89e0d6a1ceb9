//! Walls by ghost (mirror) particles, slip condition; the moving plate and its edge regions.
//!
//! SPEC 2.1: a fluid particle `a` within 2h of a wall gets a ghost, its mirror image across the
//! wall, with a's density and pressure; the ghost keeps a's tangential velocity and reflects the
//! normal one about the wall's own velocity, `u_n,ghost = 2 u_n,wall - u_n,a`. Ghosts below the
//! bed and below the plate carry the hydrostatic correction `P_g = P_a + rho_a g (y_a - y_g)`
//! with a density consistent with it under the Tait equation.
//!
//! SPEC 2.2: at a concave tank corner a particle near both walls gets a ghost across each wall
//! and one across the corner point. At the plate's convex edge `(x1, top)` the fluid is split
//! into regions: TOP (above the plate, `x < x1`), RIGHT_FACE (`x >= x1`, `y < top`) and
//! RIGHT_DIAG (`x >= x1`, `y >= top`), the paper's 3, 5 and 4. TOP particles are mirrored
//! across the top, face particles across the face, diagonal particles through the edge point
//! (or, as the scene picks, across the chamfer at 45 degrees: [`EdgeImage`]), and a ghost made
//! from a region-k particle is seen only by region-k particles. A plate that
//! is not against the left wall has a left edge with the mirrored regions. Region borders
//! belong to the outer side: `x == x1` is outside the plate, `y == top` is diagonal.
//!
//! The ramp walled by mirror particles (SPEC 3.3, `ramp.walls = "mirror"`): see
//! [`Walls::ramp_ghosts`]. Its ghosts are untagged; each is kept only where it lands in the part
//! of the solid nearest to the wall it was mirrored across, so the ghosts of the face, the slope
//! and the concave corner at the face's foot tile the ramp without overlapping and never lie in
//! the fluid. The slope's foot is rounded by an arc ([`Ramp::foot`]) that joins it to the bed as
//! one smooth wall.
//! Over the ramp's span the bed is not a wall (no bed ghost); a ramp standing at the plate's
//! edge walls it (no convex edge there, only the joint of the plate's top and the ramp).
//!
//! A plate below the bed (`top < 0`, a negative displacement) is the floor of a pit: SPEC 2.2
//! mirrored (`Walls::pit_ghosts`). The bed beside the pit ([`region::BED`], the mirror of
//! TOP) is mirrored across the bed; in the pit below the bed (the face regions) across the
//! pit's face and through the floor's concave corner; over the pit at or above the bed (the
//! diagonal regions) through the rim, the bed's convex corner. Every particle over the pit
//! is mirrored across its floor, untagged. Region borders: `x == x1` is the bed, `y == 0`
//! diagonal.
//!
//! While the plate's top is at the bed (`top == 0`) there is no edge: the bed is flat, no
//! region is assigned, and the plate only lends its velocity to the ghosts above it. So a plate
//! at rest gives exactly the run of a flat bed.

use crate::motion::{PlateMotion, PlateState};
use crate::ramp::Ramp;
use crate::real::Real;

/// The ghost of a fluid particle beyond the plate's convex edge, above its top and beside its
/// face (SPEC 2.2's region 4; ghost walls only): the scene picks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EdgeImage {
    /// Through the edge point (SPEC 2.2, the paper's). The image turns with the particle round
    /// the edge, so the two push each other apart sideways as well, with a force that grows
    /// with the absolute pressure: a raised plate's edge in still water starts a swirl
    /// (docs/reports/validation.md, "The plate's edge in still water").
    #[default]
    Point,
    /// Across the chamfer, the line through the edge point at 45 degrees to the top and the
    /// face. The image moves as a mirror image does, with no sideways push, and the images of
    /// the lattice beyond the edge are that lattice's continuation into the plate; at the
    /// region borders the image jumps (by up to sqrt 2 times the distance to the edge).
    Chamfer,
}

/// The scene's choices at the plate's edges ([`Walls::ghosts_with`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EdgeRules {
    /// The bed ghosts of regions 4 and 5 seen by those regions only while the plate is low
    /// ([`crate::SceneConfig::edge_bed_regions`]).
    pub bed_regions: bool,
    /// The ghost of a region-4 particle ([`crate::SceneConfig::edge_image`]).
    pub image: EdgeImage,
}

/// Region codes (visibility tags of ghosts) near the plate's edges.
pub mod region {
    /// No region: sees only untagged ghosts.
    pub const NONE: u8 = 0;
    /// Above the plate (the paper's region 3).
    pub const TOP: u8 = 1;
    /// Beyond the right edge, above the top (region 4).
    pub const RIGHT_DIAG: u8 = 2;
    /// Right of the right face, below the top (region 5).
    pub const RIGHT_FACE: u8 = 3;
    /// Beyond the left edge, above the top.
    pub const LEFT_DIAG: u8 = 4;
    /// Left of the left face, below the top.
    pub const LEFT_FACE: u8 = 5;
    /// A sunken plate: on the bed beside the pit (outside `x0 < x < x1`), the mirror of
    /// [`TOP`]: its bed ghosts are seen by this region only.
    pub const BED: u8 = 6;
    /// In the pit below the bed (`y < 0`), nearer its right face (the mirror of region 5).
    pub const PIT_RIGHT_FACE: u8 = 7;
    /// Over the pit at or above the bed (`y >= 0`), nearer its right rim (the mirror of 4).
    pub const PIT_RIGHT_DIAG: u8 = 8;
    /// In the pit below the bed, nearer its left face.
    pub const PIT_LEFT_FACE: u8 = 9;
    /// Over the pit at or above the bed, nearer its left rim.
    pub const PIT_LEFT_DIAG: u8 = 10;
}

/// The moving plate on the bed (SPEC 3.2).
#[derive(Clone, Debug)]
pub struct Plate<R> {
    /// Left end \[m\].
    pub x0: R,
    /// Right end \[m\].
    pub x1: R,
    /// Prescribed displacement.
    pub motion: PlateMotion<R>,
}

/// The reflection of `v` about `level`: `level + (level - v)`. Written this way so that a wall
/// at level 0 gives exactly `0 - v` whatever wall it is (the plate at rest then equals the bed).
#[inline]
pub fn mirror<R: Real>(level: R, v: R) -> R {
    level + (level - v)
}

/// The walls seen at one instant: tank walls, bed, and the plate in its current state.
#[derive(Clone, Copy, Debug)]
pub struct Walls<R> {
    /// Tank length \[m\] (right wall).
    pub length: R,
    /// Support radius 2h \[m\].
    pub reach: R,
    /// Plate extent and state, if any.
    pub plate: Option<(R, R, PlateState<R>)>,
    /// The ramp, if any: its left face replaces the plate's right edge. With ghost walls it is
    /// mirrored ([`Walls::ramp_ghosts`]); with dummy walls only `floor` and `contain` see it.
    pub ramp: Option<Ramp<R>>,
}

/// One ghost: position, velocity, visibility tag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ghost<R> {
    /// Position \[m\].
    pub x: R,
    /// Position \[m\].
    pub y: R,
    /// Velocity \[m/s\].
    pub vx: R,
    /// Velocity \[m/s\].
    pub vy: R,
    /// Visibility tag (a [`region`] code, 0 = all).
    pub tag: u8,
    /// The share of a particle's mass the image carries: 1, except where two walls' images
    /// share the solid under the ramp's convex top ([`Walls::ramp_ghosts`]).
    pub w: R,
}

impl<R: Real> Ghost<R> {
    /// A ghost carrying its particle's whole mass.
    #[inline]
    pub fn whole(x: R, y: R, vx: R, vy: R, tag: u8) -> Self {
        Ghost {
            x,
            y,
            vx,
            vy,
            tag,
            w: R::ONE,
        }
    }
}

impl<R: Real> Walls<R> {
    /// Whether the plate currently forms an edge (its top is above the bed).
    #[inline]
    fn edge_active(&self) -> bool {
        matches!(self.plate, Some((_, _, s)) if s.top > R::ZERO)
    }

    /// The region of a fluid particle at (x, y) (SPEC 2.2).
    #[inline]
    pub fn region(&self, x: R, y: R) -> u8 {
        let Some((x0, x1, s)) = self.plate else {
            return region::NONE;
        };
        if s.top < R::ZERO {
            return self.pit_region(x, y, x0, x1);
        }
        if s.top <= R::ZERO {
            return region::NONE;
        }
        let left_edge = x0 > R::ZERO;
        // A ramp that starts at the plate's edge walls it: no convex edge there.
        let ramp_wall = matches!(self.ramp, Some(r) if r.x0 == x1);
        let right_edge = x1 < self.length && !ramp_wall;
        if ramp_wall && x >= x1 {
            // Beside the plate, over the ramp: the fluid near the joint (x1, top) sees the
            // ghosts under the plate's top; the rest is no region.
            let (dx, dy) = (x - x1, y - s.top);
            return if dx * dx + dy * dy < self.reach * self.reach {
                region::TOP
            } else {
                region::NONE
            };
        }
        if right_edge && x >= x1 {
            if y < s.top {
                region::RIGHT_FACE
            } else {
                region::RIGHT_DIAG
            }
        } else if left_edge && x <= x0 {
            if y < s.top {
                region::LEFT_FACE
            } else {
                region::LEFT_DIAG
            }
        } else {
            region::TOP
        }
    }

    /// The region of a fluid particle at (x, y) beside a sunken plate's pit (SPEC 2.2
    /// mirrored): over the pit's span (`x0 < x < x1`, borders as in [`Walls::over_plate`]) a
    /// particle belongs to the side of the nearer rim that is not a tank wall, below the bed
    /// (`y < 0`) to its face region, at or above it to its diagonal region; outside the span,
    /// to [`region::BED`]. With tank walls on both sides the span's particles take the right
    /// side's codes, which then only mark the pit's floor (no face, no rim).
    #[inline]
    fn pit_region(&self, x: R, y: R, x0: R, x1: R) -> u8 {
        if !self.over_plate(x, x0, x1) {
            return region::BED;
        }
        let (right, left) = (x1 < self.length, x0 > R::ZERO);
        let right_side = !left || (right && x1 - x <= x - x0);
        match (right_side, y < R::ZERO) {
            (true, true) => region::PIT_RIGHT_FACE,
            (true, false) => region::PIT_RIGHT_DIAG,
            (false, true) => region::PIT_LEFT_FACE,
            (false, false) => region::PIT_LEFT_DIAG,
        }
    }

    /// The bottom under a particle of region `reg` at x: (level \[m\], wall velocity \[m/s\], tag).
    /// Over a pit, its floor (untagged, as the bed beside a raised plate); beside it, the bed
    /// (tagged [`region::BED`], as a raised plate's top is tagged [`region::TOP`]).
    #[inline]
    fn bottom(&self, x: R, reg: u8) -> (R, R, u8) {
        match self.plate {
            Some((_, _, s)) if reg == region::TOP => (s.top, s.v, region::TOP),
            Some((_, _, s)) if reg >= region::PIT_RIGHT_FACE => (s.top, s.v, region::NONE),
            Some(_) if reg == region::BED => (R::ZERO, R::ZERO, region::BED),
            // A plate flush with the bed moves the bed above it (no edge yet).
            Some((x0, x1, s)) if !self.edge_active() && self.over_plate(x, x0, x1) => {
                (R::ZERO, s.v, region::NONE)
            }
            _ => (R::ZERO, R::ZERO, region::NONE),
        }
    }

    /// Whether x lies over the plate: `x0 < x < x1`; a border against a tank wall belongs to
    /// the plate, the others to the outside, as in [`Walls::region`].
    #[inline]
    fn over_plate(&self, x: R, x0: R, x1: R) -> bool {
        (x < x1 || x1 >= self.length) && (x > x0 || x0 <= R::ZERO)
    }

    /// The height of the solid under x \[m\] (bed or plate top): fluid must stay above it.
    #[inline]
    pub fn floor(&self, x: R) -> R {
        let base = match self.plate {
            Some((x0, x1, s)) if self.over_plate(x, x0, x1) => s.top,
            _ => R::ZERO,
        };
        match self.ramp.and_then(|r| r.floor(x)) {
            Some(h) if h > base => h,
            _ => base,
        }
    }

    /// The velocity of the solid under x \[m/s\] (the plate's, or 0).
    #[inline]
    fn floor_velocity(&self, x: R) -> R {
        match self.plate {
            Some((x0, x1, s)) if self.over_plate(x, x0, x1) => s.v,
            _ => R::ZERO,
        }
    }

    /// Safety net for a particle that crossed a wall within one step (possible where the
    /// pressure is near zero, at the free surface, so that ghosts do not repel): it is
    /// reflected back as from a slip wall, position and normal velocity mirrored about the
    /// wall. A particle that entered the plate through its vertical face (it was beside the
    /// plate at `x_old`) is reflected about the face, otherwise about the top. Returns whether
    /// a reflection happened (the host reports the count).
    // Not inlined: the update's loop stays small enough to be inlined itself.
    #[inline(never)]
    pub fn contain(&self, x_old: R, p: &mut (R, R, R, R)) -> bool {
        // Nearly every particle is between the side walls and above every solid: no floor
        // lookup. A NaN fails every test and takes the full path, as does anything near a wall.
        let zero = R::ZERO;
        let above = p.1 >= zero
            && self.plate.is_none_or(|(_, _, s)| p.1 >= s.top)
            // The ramp's surface is `height (1 - t)` with `|1 - t| <= 1`: never above |height|.
            && self.ramp.is_none_or(|r| p.1 >= r.height.abs());
        if above && p.0 >= zero && p.0 <= self.length {
            return false;
        }
        let mut hit = false;
        if p.0 < zero {
            p.0 = mirror(zero, p.0);
            p.2 = mirror(zero, p.2);
            hit = true;
        }
        if p.0 > self.length {
            p.0 = mirror(self.length, p.0);
            p.2 = mirror(zero, p.2);
            hit = true;
        }
        let f = self.floor(p.0);
        if p.1 < f {
            hit = true;
            // Entered the raised plate through a vertical face: it was beside the plate before.
            let face = match self.plate {
                Some((x0, x1, s))
                    if s.top > zero && self.over_plate(p.0, x0, x1) && p.1 < s.top =>
                {
                    if x1 < self.length && x_old >= x1 {
                        Some(x1)
                    } else if x0 > zero && x_old <= x0 {
                        Some(x0)
                    } else {
                        None
                    }
                }
                // Entered the bed beside a pit through the pit's face: it was over the pit.
                Some((x0, x1, s))
                    if s.top < zero && !self.over_plate(p.0, x0, x1) && p.1 < zero =>
                {
                    if x1 < self.length && p.0 >= x1 && x_old < x1 {
                        Some(x1)
                    } else if x0 > zero && p.0 <= x0 && x_old > x0 {
                        Some(x0)
                    } else {
                        None
                    }
                }
                _ => match self.ramp {
                    // Entered the ramp through its left face.
                    Some(r) if x_old < r.x0 && p.0 >= r.x0 => Some(r.x0),
                    _ => None,
                },
            };
            if let Some(xf) = face {
                p.0 = mirror(xf, p.0);
                p.2 = mirror(zero, p.2);
            }
            // Below the floor where it now is (also after a face reflection, next to a corner).
            let f = self.floor(p.0);
            if p.1 < f {
                let v = self.floor_velocity(p.0);
                p.1 = mirror(f, p.1);
                p.3 = mirror(v, p.3);
            }
        }
        hit
    }

    /// Calls `emit` for each ghost of a fluid particle of region `reg`, in a fixed order:
    /// left wall, right wall, bottom, the two bottom corners, the ramp's ghosts
    /// ([`Walls::ramp_ghosts`]), then plate-edge ghosts. Over the ramp's span and its rounded
    /// foot (`ramp.x0 <= x < ramp.x0 + ramp.length + ramp.foot`) there is no bottom ghost: the
    /// slope and the foot's arc are the wall.
    #[inline]
    pub fn ghosts(&self, x: R, y: R, vx: R, vy: R, reg: u8, emit: impl FnMut(Ghost<R>)) {
        self.ghosts_with(x, y, vx, vy, reg, EdgeRules::default(), emit);
    }

    /// [`Walls::ghosts`], with the scene's choices at the plate's edges:
    /// - `rules.bed_regions`, SPEC 2.2 to the letter ([`crate::SceneConfig::edge_bed_regions`]):
    ///   while the plate's top is less than 2h above the bed, the bed ghosts (and bed corner
    ///   ghosts) of a particle of region 4 or 5 are emitted twice, tagged with each of the two
    ///   regions of its side, so that regions 4 and 5 see them as before and the fluid over the
    ///   plate (region 3) does not. From 2h up nothing over the plate can reach them, and they
    ///   are untagged as without the choice;
    /// - `rules.image`, the ghost of a region-4 particle ([`EdgeImage`]): through the edge point
    ///   `(2 x_e - x, 2 top - y)`, or across the chamfer, the line through the edge point at 45
    ///   degrees to top and face: `(x_e - (y - top), top - (x - x_e))` beyond the right edge,
    ///   `(x_e + (y - top), top + (x - x_e))` beyond the left one, each a slip mirror moving
    ///   with the plate.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn ghosts_with(
        &self,
        x: R,
        y: R,
        vx: R,
        vy: R,
        reg: u8,
        rules: EdgeRules,
        mut emit: impl FnMut(Ghost<R>),
    ) {
        let zero = R::ZERO;
        let r = self.reach;
        let near_l = x < r;
        let near_r = self.length - x < r;
        let (lvl, vb, tb) = self.bottom(x, reg);
        let over_ramp = matches!(self.ramp, Some(rp) if x >= rp.x0 && x < rp.end());
        let near_b = y - lvl < r && !over_ramp;
        let (xl, xr) = (mirror(zero, x), mirror(self.length, x));
        let vxm = mirror(zero, vx);
        if near_l {
            emit(Ghost::whole(xl, y, vxm, vy, region::NONE));
        }
        if near_r {
            emit(Ghost::whole(xr, y, vxm, vy, region::NONE));
        }
        if near_b {
            let (yb, vyb) = (mirror(lvl, y), mirror(vb, vy));
            let low_plate = matches!(self.plate, Some((_, _, s)) if s.top < r);
            let shallow_pit = matches!(self.plate, Some((_, _, s)) if zero - s.top < r);
            let tags = match reg {
                region::RIGHT_FACE | region::RIGHT_DIAG if rules.bed_regions && low_plate => {
                    [region::RIGHT_FACE, region::RIGHT_DIAG]
                }
                region::LEFT_FACE | region::LEFT_DIAG if rules.bed_regions && low_plate => {
                    [region::LEFT_FACE, region::LEFT_DIAG]
                }
                // The mirror: a shallow pit's floor ghosts seen by the pit's regions only.
                region::PIT_RIGHT_FACE | region::PIT_RIGHT_DIAG
                    if rules.bed_regions && shallow_pit =>
                {
                    [region::PIT_RIGHT_FACE, region::PIT_RIGHT_DIAG]
                }
                region::PIT_LEFT_FACE | region::PIT_LEFT_DIAG
                    if rules.bed_regions && shallow_pit =>
                {
                    [region::PIT_LEFT_FACE, region::PIT_LEFT_DIAG]
                }
                _ => [tb, tb],
            };
            let copies = if tags[0] == tags[1] { 1 } else { 2 };
            for &tag in &tags[..copies] {
                emit(Ghost::whole(x, yb, vx, vyb, tag));
                if near_l {
                    emit(Ghost::whole(xl, yb, vxm, vyb, tag));
                }
                if near_r {
                    emit(Ghost::whole(xr, yb, vxm, vyb, tag));
                }
            }
        }
        self.ramp_ghosts(x, y, vx, vy, &mut emit);
        let Some((x0, x1, s)) = self.plate else {
            return;
        };
        let (edge, face, diag) = match reg {
            region::RIGHT_FACE | region::RIGHT_DIAG => (x1, region::RIGHT_FACE, region::RIGHT_DIAG),
            region::LEFT_FACE | region::LEFT_DIAG => (x0, region::LEFT_FACE, region::LEFT_DIAG),
            region::PIT_RIGHT_FACE | region::PIT_RIGHT_DIAG if x1 < self.length => {
                return self.pit_ghosts(x, y, vx, vy, reg, x1, rules, s, emit);
            }
            region::PIT_LEFT_FACE | region::PIT_LEFT_DIAG if x0 > zero => {
                return self.pit_ghosts(x, y, vx, vy, reg, x0, rules, s, emit);
            }
            _ => return,
        };
        let d = x - edge;
        let xe = mirror(edge, x);
        if reg == face {
            // Across the vertical face, and through the concave corner (edge, 0).
            if d.abs() < r {
                emit(Ghost::whole(xe, y, vxm, vy, face));
                if y < r {
                    emit(Ghost::whole(
                        xe,
                        mirror(zero, y),
                        vxm,
                        mirror(zero, vy),
                        face,
                    ));
                }
            }
        } else if reg == diag {
            // Through the edge point (edge, top), or across the chamfer through it.
            let e = y - s.top;
            if d * d + e * e < r * r {
                let g = match rules.image {
                    EdgeImage::Point => {
                        Ghost::whole(xe, mirror(s.top, y), vxm, mirror(s.v, vy), diag)
                    }
                    // The chamfer's normal is (1, 1)/sqrt 2 at the right edge, (-1, 1)/sqrt 2
                    // at the left; the plate's velocity (0, v) gives the slip mirror's
                    // u - 2 ((u - (0, v)) . n) n without a square root.
                    EdgeImage::Chamfer if reg == region::RIGHT_DIAG => {
                        Ghost::whole(edge - e, s.top - d, s.v - vy, s.v - vx, diag)
                    }
                    EdgeImage::Chamfer => {
                        Ghost::whole(edge + e, s.top + d, vy - s.v, vx + s.v, diag)
                    }
                };
                emit(g);
            }
        }
    }
}

impl<R: Real> Walls<R> {
    /// The ghosts of a particle of pit region `reg` at its rim `edge` (a sunken plate's pit,
    /// SPEC 2.2 mirrored; [`Walls::pit_region`]), after its floor ghosts:
    /// - face region (in the pit, `y < 0`): across the pit's vertical face `x = edge` (the bed
    ///   beside the pit, at rest), `(2 edge - x, y)`, velocity `(-u_x, u_y)`, and through the
    ///   floor's concave corner `(edge, top)`, `(2 edge - x, 2 top - y)`, velocity
    ///   `(-u_x, 2 v - u_y)`, each within 2h of its wall;
    /// - diagonal region (over the pit, `y >= 0`): within 2h of the rim `(edge, 0)`, the bed's
    ///   convex corner, its image through the rim point `(2 edge - x, -y)`, velocity `-u`, or
    ///   across the chamfer at 45 degrees through it ([`EdgeImage::Chamfer`]):
    ///   `(edge + y, x - edge)`, velocity `(u_y, u_x)` at a right rim, `(edge - y, edge - x)`,
    ///   velocity `(-u_y, -u_x)` at a left one.
    ///
    /// Each tagged with the particle's region, seen by that region only. Every image lies in
    /// the bed beside the pit (`x` beyond the rim, `y < 0`).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn pit_ghosts(
        &self,
        x: R,
        y: R,
        vx: R,
        vy: R,
        reg: u8,
        edge: R,
        rules: EdgeRules,
        s: PlateState<R>,
        mut emit: impl FnMut(Ghost<R>),
    ) {
        let zero = R::ZERO;
        let r = self.reach;
        let d = x - edge;
        let xe = mirror(edge, x);
        let vxm = mirror(zero, vx);
        if reg == region::PIT_RIGHT_FACE || reg == region::PIT_LEFT_FACE {
            if d.abs() < r {
                emit(Ghost::whole(xe, y, vxm, vy, reg));
                if y - s.top < r {
                    emit(Ghost::whole(
                        xe,
                        mirror(s.top, y),
                        vxm,
                        mirror(s.v, vy),
                        reg,
                    ));
                }
            }
        } else if d * d + y * y < r * r {
            let g = match rules.image {
                EdgeImage::Point => Ghost::whole(xe, mirror(zero, y), vxm, mirror(zero, vy), reg),
                EdgeImage::Chamfer if reg == region::PIT_RIGHT_DIAG => {
                    Ghost::whole(edge + y, d, vy, vx, reg)
                }
                EdgeImage::Chamfer => Ghost::whole(edge - y, zero - d, zero - vy, zero - vx, reg),
            };
            emit(g);
        }
    }

    /// The floor left of the ramp's face and its velocity: the plate's top if the plate ends at
    /// the face, else the bed.
    #[inline]
    fn ramp_foot_left(&self, ramp: &Ramp<R>) -> (R, R) {
        match self.plate {
            Some((_, x1, s)) if x1 == ramp.x0 => (s.top, s.v),
            _ => (R::ZERO, R::ZERO),
        }
    }

    /// Calls `emit` for each ghost of a fluid particle at (x, y) across the ramp (SPEC 3.3,
    /// `ramp.walls = "mirror"`), in a fixed order: face, concave corner at the face's foot,
    /// then the slope or the arc of its rounded foot (or a sharp foot's corner). Slip walls at
    /// rest (the corner at the face's
    /// foot moves with the plate's top when the plate ends at the face). All untagged.
    ///
    /// The walls: the face `x = x_r` from the floor left of it (bed or plate top, `lvl`) up to
    /// the top `h_r`, exposed while `lvl < h_r`; the slope from `(x_r, h_r)` to the foot
    /// `(x_f, 0)`, `x_f = x_r + l_r`, with unit normal `n = (h_r, l_r)/|slope|` into the fluid,
    /// signed distance `d` and position `s` along it; the bed beyond the foot.
    /// - face: a particle with `x < x_r`, `lvl <= y < h_r`, `x_r - x < 2h` gets
    ///   `(2 x_r - x, y)`, velocity `(-u_x, u_y)`, and, within 2h of `lvl`, the corner ghost
    ///   `(2 x_r - x, 2 lvl - y)`, velocity `(-u_x, 2 v_plate - u_y)`;
    /// - slope: a particle with `0 <= d < 2h`, `0 <= s <= |slope| - t` gets `r - 2 d n`,
    ///   velocity `u - 2 (u . n) n`, where `t` is the foot's tangent length ([`Ramp::foot`]);
    /// - rounded foot (`t > 0`): a particle with `s > |slope| - t` and `x < x_f + t` (between
    ///   the arc's two end normals, both through its centre `c`, [`Ramp::foot_arc`]) at
    ///   `0 <= d < 2h` from the arc, `d = R - |r - c|`, gets its image across the arc on the ray
    ///   from `c`, at the radius `sqrt(2 R^2 - |r - c|^2)` that maps the annulus between it and
    ///   the arc onto one of equal area beyond the arc (`R + d - d^2 / R` to second order),
    ///   velocity `u - 2 (u . e) e` with `e` the unit vector from `c`. Bed, arc and slope are one
    ///   smooth wall: each particle near it has one image, and that image moves continuously
    ///   along the arc (it steps by `d^2 / R`, about 0.04 h at d = h, where the particle
    ///   crosses an end normal of the arc);
    /// - sharp foot (`t = 0`): a particle with `x >= x_f`, `s <= |slope|` (in front of both the
    ///   bed and the slope) within 2h of the foot gets `(2 x_f - x, -y)`, velocity `-u`; its
    ///   bed ghost is the usual one.
    ///
    /// The top of the ramp is a convex corner with no ghosts of its own: the face's ghosts
    /// (with the corner's) and the slope's share the solid under it. Each carries a share
    /// [`Ghost::w`] of its particle's mass, the face's `A / (A + B)` and the slope's
    /// `B / (A + B)` at the ghost's place, with `A = v (1 - u) c` and `B = u (1 - v)`: `u` its
    /// distance right of the face and `v` its depth under the slope's line, in reaches (2h),
    /// `c` its height in reaches above the lowest corner ghost, `max(2 lvl - h_r, lvl - 2h)`
    /// (all clamped to [0, 1]). A ghost with no share is dropped. So a face ghost fades out
    /// as it nears the slope's line (where it would enter the fluid), a slope ghost as it
    /// nears the face's line (where it would leave the ramp), and each carries everything
    /// where the other wall's ghosts do not reach: as a particle moves, none appears or
    /// vanishes inside a neighbour's support. (Kept whole on the side of the bisector
    /// nearer its own wall instead, a ghost popped in and out there, and the fluid round the
    /// top did not stay at rest: docs/reports/validation.md, the ramp.) With the face covered (the
    /// plate's top at the ramp's) the slope's ghosts carry everything right of the face.
    #[inline]
    pub fn ramp_ghosts(&self, x: R, y: R, vx: R, vy: R, mut emit: impl FnMut(Ghost<R>)) {
        let Some(rp) = self.ramp else {
            return;
        };
        let zero = R::ZERO;
        let r = self.reach;
        let (xr, hr) = (rp.x0, rp.height);
        let xf = xr + rp.length;
        let (nx, ny, len) = rp.normal();
        let (lvl, v_lvl) = self.ramp_foot_left(&rp);
        let face_exposed = lvl < hr;
        let one = R::ONE;
        // The lowest corner ghost's height.
        let y_lo = (lvl + lvl - hr).max(lvl - r);
        // The face's share at (gx, gy), `gd` from the slope's line (negative under it).
        let face_share = |gx: R, gy: R, gd: R| -> R {
            if !face_exposed {
                return zero;
            }
            let unit = |t: R| t.max(zero).min(one);
            let u = unit((gx - xr) / r);
            let v = unit((zero - gd) / r);
            let c = unit((gy - y_lo) / r);
            let a = v * (one - u) * c;
            let b = u * (one - v);
            if a + b > zero {
                a / (a + b)
            } else {
                zero
            }
        };
        let ghost = |x, y, vx, vy, w| Ghost {
            x,
            y,
            vx,
            vy,
            tag: region::NONE,
            w,
        };
        let vxm = mirror(zero, vx);
        if face_exposed && x < xr && y >= lvl && y < hr && xr - x < r {
            let gx = mirror(xr, x);
            let (gd, _) = rp.slope_coordinates(nx, ny, gx, y);
            let w = face_share(gx, y, gd);
            if w > zero {
                emit(ghost(gx, y, vxm, vy, w));
            }
            if y - lvl < r {
                let gy = mirror(lvl, y);
                let (gd, _) = rp.slope_coordinates(nx, ny, gx, gy);
                let w = if gd < zero {
                    face_share(gx, gy, gd)
                } else if gy < zero {
                    one
                } else {
                    zero
                };
                if w > zero {
                    emit(ghost(gx, gy, vxm, mirror(v_lvl, vy), w));
                }
            }
        }
        let (d, s) = rp.slope_coordinates(nx, ny, x, y);
        let rounded = rp.foot > zero;
        if rounded && s > len - rp.foot && x < rp.end() {
            let (cx, cy, radius) = rp.foot_arc(len);
            let (ex, ey) = (x - cx, y - cy);
            let e2 = ex * ex + ey * ey;
            let e = e2.sqrt();
            let d = radius - e;
            if d >= zero && d < r {
                // At the radius that keeps the area: the annulus between the particle and the
                // arc maps onto one of the same area beyond it, so the images are as dense as
                // the fluid (the plain mirror, radius R + d, spreads them by (R + d) / (R - d),
                // and the pressure force then pulls the particle into the wall).
                let k = (radius * radius + radius * radius - e2).sqrt() / e;
                let un = (vx * ex + vy * ey) / e2;
                emit(ghost(
                    cx + ex * k,
                    cy + ey * k,
                    vx - (un + un) * ex,
                    vy - (un + un) * ey,
                    one,
                ));
            }
        } else if d >= zero && d < r && s >= zero && s <= len {
            let (gx, gy, gvx, gvy) = rp.reflect(nx, ny, x, y, vx, vy);
            if gx >= xr {
                let w = one - face_share(gx, gy, zero - d);
                if w > zero {
                    emit(ghost(gx, gy, gvx, gvy, w));
                }
            }
        }
        let ex = x - xf;
        if !rounded && x >= xf && s <= len && ex * ex + y * y < r * r {
            emit(ghost(
                mirror(xf, x),
                mirror(zero, y),
                vxm,
                mirror(zero, vy),
                one,
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walls(top: f64, v: f64) -> Walls<f64> {
        Walls {
            length: 2.0,
            reach: 0.026,
            plate: Some((0.0, 0.6, PlateState { top, v })),
            ramp: None,
        }
    }

    fn collect(w: &Walls<f64>, x: f64, y: f64) -> heapless::Vec<Ghost<f64>, 8> {
        let mut g = heapless::Vec::new();
        let reg = w.region(x, y);
        w.ghosts(x, y, 0.1, -0.2, reg, |gh| g.push(gh).unwrap());
        g
    }

    #[test]
    fn a_mirror_of_a_mirror_is_the_particle() {
        for &(lvl, v) in &[
            (0.0_f64, 0.3_f64),
            (0.6, 0.59),
            (2.0, 1.987),
            (0.04, 0.05),
            (0.0, -0.0),
        ] {
            // Exact here; in general to within rounding of 2 level - v.
            let back = mirror(lvl, mirror(lvl, v));
            assert!(
                (back - v).abs() <= 4.0 * f64::EPSILON * lvl.abs().max(v.abs()),
                "{lvl} {v}"
            );
        }
    }

    #[test]
    fn corner_particle_gets_three_ghosts() {
        let w = Walls::<f64> {
            length: 2.0,
            reach: 0.026,
            plate: None,
            ramp: None,
        };
        let g = collect(&w, 0.005, 0.005);
        assert_eq!(g.len(), 3);
        assert_eq!((g[2].x, g[2].y), (-0.005, -0.005));
        assert_eq!((g[2].vx, g[2].vy), (-0.1, 0.2));
    }

    #[test]
    fn plate_at_bed_is_a_flat_bed() {
        let flat = Walls::<f64> {
            length: 2.0,
            reach: 0.026,
            plate: None,
            ramp: None,
        };
        let plate = walls(0.0, 0.0);
        for &(x, y) in &[(0.3, 0.01), (0.599, 0.005), (0.6, 0.02), (0.61, 0.001)] {
            assert_eq!(plate.region(x, y), region::NONE);
            assert_eq!(collect(&flat, x, y), collect(&plate, x, y));
        }
    }

    #[test]
    fn edge_regions_and_their_ghosts() {
        let w = walls(0.05, 0.3);
        // Above the plate near the edge: one ghost across the top, seen by TOP only.
        let g = collect(&w, 0.595, 0.06);
        assert_eq!(w.region(0.595, 0.06), region::TOP);
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].tag, region::TOP);
        assert!((g[0].y - 0.04).abs() < 1e-15);
        assert!((g[0].vy - (0.6 + 0.2)).abs() < 1e-15, "2 v_wall - v");
        // Right of the face: face ghost (and bed ghosts when near the bed).
        let g = collect(&w, 0.61, 0.03);
        assert_eq!(w.region(0.61, 0.03), region::RIGHT_FACE);
        assert_eq!(g.len(), 1);
        assert_eq!((g[0].tag, g[0].vx), (region::RIGHT_FACE, -0.1));
        assert!((g[0].x - 0.59).abs() < 1e-15);
        // Exactly on the edge point: diagonal region, its ghost coincides with it.
        let g = collect(&w, 0.6, 0.05);
        assert_eq!(w.region(0.6, 0.05), region::RIGHT_DIAG);
        assert_eq!(g.len(), 1);
        assert_eq!((g[0].x, g[0].y, g[0].tag), (0.6, 0.05, region::RIGHT_DIAG));
        // Exactly on the face: face region, ghost on the face.
        assert_eq!(w.region(0.6, 0.049), region::RIGHT_FACE);
        // Every ghost lies outside the fluid domain (inside a solid or beyond a wall).
        for &(x, y) in &[(0.595, 0.06), (0.61, 0.03), (0.62, 0.06), (0.61, 0.004)] {
            for gh in collect(&w, x, y) {
                let in_plate = gh.x <= 0.6 && gh.y <= 0.05;
                let below_bed = gh.y <= 0.0;
                assert!(
                    in_plate || below_bed || gh.x <= 0.0,
                    "{gh:?} from ({x}, {y})"
                );
            }
        }
    }

    /// A plate 0.05 m below the bed between x = 0.4 and 0.6 (a pit with two faces).
    fn pit(v: f64) -> Walls<f64> {
        Walls {
            length: 2.0,
            reach: 0.026,
            plate: Some((0.4, 0.6, PlateState { top: -0.05, v })),
            ramp: None,
        }
    }

    #[test]
    fn pit_regions_and_their_ghosts() {
        let w = pit(-0.3);
        // Regions: the bed beside the pit, the pit's faces below the bed and its diagonals
        // over it, each side by the nearer rim; borders: x == x1 is the bed, y == 0 diagonal.
        for &(x, y, reg) in &[
            (0.61, 0.01, region::BED),
            (0.6, -0.001, region::BED),
            (0.39, 0.01, region::BED),
            (0.59, -0.01, region::PIT_RIGHT_FACE),
            (0.59, 0.0, region::PIT_RIGHT_DIAG),
            (0.41, -0.04, region::PIT_LEFT_FACE),
            (0.41, 0.02, region::PIT_LEFT_DIAG),
        ] {
            assert_eq!(w.region(x, y), reg, "({x}, {y})");
        }
        // The bed beside the rim: one bed ghost, tagged BED.
        let g = collect(&w, 0.61, 0.01);
        assert_eq!(g.len(), 1);
        assert_eq!((g[0].tag, g[0].y), (region::BED, -0.01));
        // In the pit's right concave corner: face, corner (moving with the floor), floor.
        let g = collect(&w, 0.595, -0.045);
        assert_eq!(g.len(), 3, "{g:?}");
        assert_eq!(g[0].tag, region::NONE, "the floor's ghost is seen by all");
        assert!((g[0].y + 0.055).abs() < 1e-15 && (g[0].vy - (-0.6 + 0.2)).abs() < 1e-15);
        assert_eq!((g[1].tag, g[1].vx), (region::PIT_RIGHT_FACE, -0.1));
        assert!((g[1].x - 0.605).abs() < 1e-15 && g[1].y == -0.045);
        assert!((g[2].x - 0.605).abs() < 1e-15 && (g[2].y + 0.055).abs() < 1e-15);
        // Over the pit near the right rim: the image through the rim point, seen by its region.
        let g = collect(&w, 0.59, 0.01);
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].tag, region::PIT_RIGHT_DIAG);
        assert!((g[0].x - 0.61).abs() < 1e-15 && g[0].y == -0.01);
        assert_eq!((g[0].vx, g[0].vy), (-0.1, 0.2));
        // Every ghost lies in a solid: the bed beside the pit, under the floor, or beyond a
        // tank wall; the chamfer's too.
        for image in [EdgeImage::Point, EdgeImage::Chamfer] {
            let rules = EdgeRules {
                bed_regions: false,
                image,
            };
            for i in 0..=80 {
                for j in 0..=40 {
                    let (x, y) = (0.36 + i as f64 * 0.0035, -0.049 + j as f64 * 0.002);
                    if y < w.floor(x) {
                        continue;
                    }
                    let reg = w.region(x, y);
                    w.ghosts_with(x, y, 0.1, -0.2, reg, rules, |gh| {
                        let in_bed = gh.y <= 0.0 && (gh.x >= 0.6 || gh.x <= 0.4);
                        let under_floor = gh.y <= -0.05;
                        assert!(in_bed || under_floor, "{gh:?} from ({x}, {y}) {reg}");
                    });
                }
            }
        }
    }

    #[test]
    fn a_pit_reflects_a_particle_that_crossed_its_face() {
        let w = pit(0.0);
        // Into the bed through the right face: reflected about the face.
        let mut p = (0.602, -0.02, 0.3, 0.0);
        assert!(w.contain(0.598, &mut p));
        assert!((p.0 - 0.598).abs() < 1e-15 && p.1 == -0.02 && p.2 == -0.3);
        // Through the floor: about the floor.
        let mut p = (0.5, -0.051, 0.0, -0.1);
        assert!(w.contain(0.5, &mut p));
        assert!((p.1 + 0.049).abs() < 1e-15 && p.3 == 0.1);
        // In the pit, above its floor: untouched.
        let mut p = (0.5, -0.04, 0.0, -0.1);
        assert!(!w.contain(0.5, &mut p));
    }
}
