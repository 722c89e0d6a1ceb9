//! The neighbour loops: rates (continuity, momentum, XSPH), the Shepard filter, interpolation.
//!
//! The rates ([`rates_on`]) compute each fluid pair once for both particles, by clusters: up
//! to [`CLUSTER`] = 4 consecutive particles of one cell, from the cell's first, one register
//! (or four lanes of the scalar reference). A cluster takes its candidates one at a time, each
//! loaded once and broadcast against its members: the fluid ahead of its first member in the
//! 3x3 cell stencil (the rest of its cell and the cell to the right, then the row above), each
//! candidate a neighbour of the members before it within 2h, then the boundary points of the
//! whole stencil. Each member sums its own terms in candidate order; a fluid candidate's
//! shares (the same continuity term, the opposite force), combined over the members by the
//! fixed tree `(l0 + l1) + (l2 + l3)` ([`crate::simd::tree4`]), go straight to its slot; when
//! the cluster is done each member's sums go to its slot. No gathers and no lane-at-a-time
//! writes: the members' fields are contiguous loads, a candidate's fields one load each.
//! The fluid runs by strips of one cell row, even rows then odd ones: a strip writes only its
//! row and the row above, so the strips of one phase never share a slot, and every slot
//! receives its sums in one order fixed by the data, whatever the executor does (no atomics).
//!
//! The Shepard filter and the point interpolations gather instead: each particle sums over the
//! whole stencil (the fluid runs of the three rows, then the boundary runs, each in cell order)
//! in plain neighbour order and writes only its own slot; their groups of up to eight
//! consecutive particles of one cell go through the stencil together (each candidate loaded
//! once and tested against all of them), and each particle still gets its neighbours one at a
//! time in its own fixed order.
//!
//! A boundary point `b` with tag `k != 0` is seen only by fluid particles of region `k`
//! (SPEC 2.2). Fluid particles and untagged boundary points are seen by all.
//!
//! Dispatch: each strip matches the scene's viscosity, XSPH and diffusion choice once and
//! calls a loop monomorphised for that combination, so an effect that is off is absent from
//! the loop.

use crate::grid::GridGeometry;
use crate::parallel::{Executor, Ranges, Sequential};
use crate::particles::Deriv;
use crate::real::{Arith, Real};
use crate::scene::{DiffusionModel, ViscosityModel};
use crate::simd::{tree4, Checked, Lanes, OnLanes, BLOCK, CLUSTER};
use crate::terms::{
    continuity, pressure, ArtificialViscosity, DiffusionTerm, MorrisViscosity, Neighbour,
    NoDiffusion, NoViscosity, NoXsph, Own, Pair, ViscosityTerm, Xsph, XsphTerm,
};
use crate::wendland::WendlandC2;

/// The fields of a set of points in cell order, read-only.
#[derive(Clone, Copy)]
pub struct Points<'s, R> {
    /// Positions \[m\].
    pub x: &'s [R],
    /// Positions \[m\].
    pub y: &'s [R],
    /// Velocities \[m/s\].
    pub vx: &'s [R],
    /// Velocities \[m/s\].
    pub vy: &'s [R],
    /// Densities \[kg/m^3\].
    pub rho: &'s [R],
    /// Pressures \[Pa\].
    pub p: &'s [R],
    /// Masses \[kg/m\], or empty when every point has the scene's mass (all but the images
    /// that share the solid under a ramp's convex top, [`crate::boundary::Ghost::w`]).
    pub m: &'s [R],
}

impl<'s, R> Points<'s, R> {
    /// No points.
    pub const EMPTY: Self = Points {
        x: &[],
        y: &[],
        vx: &[],
        vy: &[],
        rho: &[],
        p: &[],
        m: &[],
    };

    /// The first `n` points of `f`.
    pub fn of(f: &'s crate::particles::Fields<'_, R>, n: usize) -> Self {
        Points {
            x: &f.x[..n],
            y: &f.y[..n],
            vx: &f.vx[..n],
            vy: &f.vy[..n],
            rho: &f.rho[..n],
            p: &f.p[..n],
            m: &[],
        }
    }

    /// These points with the masses `m` (empty: the scene's mass).
    pub fn with_masses(self, m: &'s [R]) -> Self {
        Points { m, ..self }
    }
}

impl<R: Real> Points<'_, R> {
    /// The mass of point `j` \[kg/m\], `m0` when the points carry none.
    #[inline(always)]
    pub fn mass(&self, j: usize, m0: R) -> R {
        self.m.get(j).copied().unwrap_or(m0)
    }
}

/// Read-only view of the fluid and the boundary points in cell order, each with its cell
/// table, shared by all threads.
#[derive(Clone, Copy)]
pub struct Neighbourhood<'s, R> {
    /// The fluid particles, in cell order.
    pub fluid: Points<'s, R>,
    /// Start of each cell's run of fluid particles.
    pub cell_start: &'s [u32],
    /// Region of each fluid particle.
    pub region: &'s [u8],
    /// The boundary points (ghosts and dummies), in cell order.
    pub bnd: Points<'s, R>,
    /// Tag of each boundary point.
    pub bnd_tag: &'s [u8],
    /// Start of each cell's run of boundary points.
    pub bnd_cell_start: &'s [u32],
    /// The mass of every particle and point \[kg/m\].
    pub m: R,
    /// Grid geometry.
    pub geo: GridGeometry<R>,
    /// Kernel.
    pub kernel: WendlandC2<R>,
}

impl<R: Real> Neighbourhood<'_, R> {
    /// Calls `visit(l, b)` with every point b within 2h of fluid particle `s + l` that it may
    /// see, for the `L` consecutive particles `s..s + L` of one cell (so one stencil), in the
    /// fixed order of each particle: the fluid runs of the three stencil rows, then the
    /// boundary runs of the three rows, each in cell order. The `L` particles go through the
    /// stencil together (each candidate is loaded once and tested against all of them), but
    /// each particle's neighbours come in the same order as they would alone, so each sum has
    /// the same bits for any `L`.
    ///
    /// Each stencil row is a contiguous run: the fields are sliced to the run once, so the
    /// loop body indexes them without bounds checks; fluid runs need no visibility test.
    #[inline(always)]
    fn for_neighbours<const L: usize>(
        &self,
        s: usize,
        rows: &StencilRows,
        mut visit: impl FnMut(usize, &Near<R>),
    ) {
        let xa: [R; L] = core::array::from_fn(|l| self.fluid.x[s + l]);
        let ya: [R; L] = core::array::from_fn(|l| self.fluid.y[s + l]);
        let reg: [u8; L] = core::array::from_fn(|l| self.region[s + l]);
        let support2 = self.kernel.support2;
        let m = self.m;
        for (pts, starts, tags) in [
            (&self.fluid, &rows.fluid, None),
            (&self.bnd, &rows.bnd, Some(self.bnd_tag)),
        ] {
            for &(lo, hi) in starts {
                let x = &pts.x[lo..hi];
                let n = x.len();
                let y = &pts.y[lo..hi][..n];
                let rho = &pts.rho[lo..hi][..n];
                let tag = tags.map(|t| &t[lo..hi][..n]);
                for j in 0..n {
                    let (xb, yb) = (x[j], y[j]);
                    let mut r2 = [R::ZERO; L];
                    let mut any = false;
                    for l in 0..L {
                        let (rx, ry) = (xa[l] - xb, ya[l] - yb);
                        r2[l] = rx * rx + ry * ry;
                        any |= r2[l] < support2;
                    }
                    if !any {
                        continue;
                    }
                    let t = tag.map_or(0, |t| t[j]);
                    let mass = pts.mass(lo + j, m);
                    for l in 0..L {
                        if r2[l] < support2 && (t == 0 || t == reg[l]) {
                            let nb = Near {
                                r2: r2[l],
                                m: mass,
                                rho: rho[j],
                            };
                            visit(l, &nb);
                        }
                    }
                }
            }
        }
    }

    /// Runs `group::<L>(i, s, rows)` over the fluid particles `start..start + len` in groups
    /// of consecutive particles of one cell: eight at a time, then four, two and one for the
    /// rest of a cell (`i` is the group's first index in the chunk, `s` its fluid slot).
    #[inline(always)]
    fn for_groups(&self, start: usize, len: usize, mut group: impl LaneGroups) {
        let mut rows = StencilRows::at(self, start);
        let mut i = 0;
        while i < len {
            let s = start + i;
            rows.advance(self, s);
            let cell_end = self
                .cell_start
                .get(rows.cell + 1)
                .map_or(0, |&e| e as usize);
            let left = cell_end.saturating_sub(s).min(len - i);
            i += match left {
                0 | 1 => group.run::<1>(i, s, &rows),
                2 | 3 => group.run::<2>(i, s, &rows),
                4..=7 => group.run::<4>(i, s, &rows),
                _ => group.run::<8>(i, s, &rows),
            };
        }
    }

    /// Shepard-filtered density of the fluid particles of `out` (SPEC 1.5), stored in `drho`:
    /// `rho_a = sum_b m_b W_ab / sum_b (m_b/rho_b) W_ab`, b including a itself.
    pub fn shepard_chunk(&self, start: usize, out: &mut [Deriv<R>]) {
        struct Group<'g, 'n, 's, R> {
            nb: &'n Neighbourhood<'s, R>,
            out: &'g mut [Deriv<R>],
        }
        impl<R: Real> LaneGroups for Group<'_, '_, '_, R> {
            #[inline(always)]
            fn run<const L: usize>(&mut self, i: usize, s: usize, rows: &StencilRows) -> usize {
                let k = &self.nb.kernel;
                let (mut num, mut den) = ([R::ZERO; L], [R::ZERO; L]);
                self.nb.for_neighbours::<L>(s, rows, |l, b| {
                    let q = k.q(b.r2.sqrt());
                    let (t, _) = k.t_and_f(q);
                    let mw = b.m * k.w_qt(q, t);
                    num[l] += mw;
                    den[l] += mw / b.rho;
                });
                for l in 0..L {
                    self.out[i + l] = Deriv {
                        drho: num[l] / den[l],
                        ..Deriv::ZERO
                    };
                }
                L
            }
        }
        self.for_groups(start, out.len(), Group { nb: self, out });
    }

    /// Calls `visit(b, w)` for every fluid particle b within 2h of the point (x, y), with
    /// the kernel value `W` there, in cell order; `false` if the point is outside the grid.
    fn for_fluid_around(&self, x: R, y: R, mut visit: impl FnMut(usize, R)) -> bool {
        let Some(cell) = self.geo.cell(x, y) else {
            return false;
        };
        let k = &self.kernel;
        let f = &self.fluid;
        for (lo, hi) in self.geo.stencil(cell, self.cell_start) {
            for b in lo..hi {
                let rx = x - f.x[b];
                let ry = y - f.y[b];
                let r2 = rx * rx + ry * ry;
                if r2 < k.support2 {
                    let q = k.q(r2.sqrt());
                    let (t, _) = k.t_and_f(q);
                    visit(b, k.w_qt(q, t));
                }
            }
        }
        true
    }

    /// Pressure of a dummy particle at (xd, yd) (SPEC 2.3):
    /// `P_d = max(0, sum_f (P_f + rho_f g (y_f - y_d)) W_df / sum_f W_df)` over fluid f.
    pub fn dummy_pressure(&self, g: R, xd: R, yd: R) -> R {
        let f = &self.fluid;
        let (mut num, mut den) = (R::ZERO, R::ZERO);
        self.for_fluid_around(xd, yd, |b, w| {
            num += (f.p[b] + f.rho[b] * g * (f.y[b] - yd)) * w;
            den += w;
        });
        let pd = if den > R::ZERO { num / den } else { R::ZERO };
        pd.max(R::ZERO)
    }

    /// SPH-interpolated density of the fluid alone at an arbitrary point (SPEC 3.4):
    /// `rho(x) = sum_b m_b W(x - x_b)` over fluid particles. `None` outside the grid.
    pub fn fluid_density_at(&self, x: R, y: R) -> Option<R> {
        let mut rho = R::ZERO;
        let m = self.m;
        self.for_fluid_around(x, y, |_, w| rho += m * w)
            .then_some(rho)
    }
}

/// A loop body over groups of `L` particles of one cell ([`Neighbourhood::for_groups`]):
/// computes and stores the group's results, returns `L`.
trait LaneGroups {
    fn run<const L: usize>(&mut self, i: usize, s: usize, rows: &StencilRows) -> usize;
}

/// The stencil runs of the cell a loop is in, kept while consecutive fluid particles share
/// the cell (the fluid is in cell order: about eight particles a cell at h = 1.4 dx).
struct StencilRows {
    /// The cell holding the current particle.
    cell: usize,
    /// Fluid slots of the stencil's three rows.
    fluid: [(usize, usize); 3],
    /// Boundary slots of the stencil's three rows.
    bnd: [(usize, usize); 3],
}

impl StencilRows {
    /// The runs for the cell holding fluid slot `s` (found by bisection of the cell table).
    fn at<R: Real>(nb: &Neighbourhood<'_, R>, s: usize) -> Self {
        let cell = nb.cell_start.partition_point(|&v| v as usize <= s).max(1) - 1;
        Self::of(nb, cell)
    }

    fn of<R: Real>(nb: &Neighbourhood<'_, R>, cell: usize) -> Self {
        // A cell whose stencil would leave the grid holds no fluid (the grid has an empty
        // border): no runs.
        let inside =
            cell > nb.geo.nx as usize && cell + nb.geo.nx as usize + 2 < nb.cell_start.len();
        let c = cell as u32;
        StencilRows {
            cell,
            fluid: if inside {
                nb.geo.stencil(c, nb.cell_start)
            } else {
                [(0, 0); 3]
            },
            bnd: if inside {
                nb.geo.stencil(c, nb.bnd_cell_start)
            } else {
                [(0, 0); 3]
            },
        }
    }

    /// Moves on to the cell holding slot `s` (at or after the current one).
    #[inline(always)]
    fn advance<R: Real>(&mut self, nb: &Neighbourhood<'_, R>, s: usize) {
        let mut c = self.cell;
        while c + 1 < nb.cell_start.len() && nb.cell_start[c + 1] as usize <= s {
            c += 1;
        }
        if c != self.cell {
            *self = Self::of(nb, c);
        }
    }
}

/// A neighbour b of a particle a, as the Shepard loop reads it: `|r_ab|^2` \[m^2\], and b's
/// mass \[kg/m\] and density \[kg/m^3\].
struct Near<R> {
    r2: R,
    m: R,
    rho: R,
}

/// The rates of the fluid particles of one strip (one cell row, slots `slots.0..slots.1`) on
/// lanes `L`. `out` and `xs_out` (empty when XSPH is off) are the slots `w0..`: the strip's row
/// and the row above, the only slots the strip's pairs reach.
struct RatesOp<'g, 'n, 's, R: Real, V, X, D> {
    nb: &'n Neighbourhood<'s, R>,
    visc: V,
    xsph: X,
    diff: D,
    slots: (usize, usize),
    w0: usize,
    out: &'g mut [Deriv<R>],
    xs_out: (&'g mut [R], &'g mut [R]),
}

/// One register of a cluster's particles: their positions and what the pair terms read of
/// them (lanes past the cluster hold the particles that follow it: finite values, never a
/// neighbour, since their support is 0).
#[derive(Clone, Copy)]
struct Members<L> {
    x: L,
    y: L,
    own: Own<L>,
}

/// A register of a cluster's partial sums, one particle a lane, each summed in the order of
/// its candidates.
#[derive(Clone, Copy)]
struct Sums<L> {
    drho: L,
    acc: (L, L),
    xs: (L, L),
}

impl<L: Lanes> Sums<L> {
    #[inline(always)]
    fn zero() -> Self {
        let z = L::splat(L::R::ZERO);
        Sums {
            drho: z,
            acc: (z, z),
            xs: (z, z),
        }
    }
}

/// What one register of pairs gives the candidate b: its density rate, the pairs' force (b
/// gains it) and the XSPH value (b's sum gains it), one cluster member a lane (0 in the lanes
/// that are not b's neighbours).
#[derive(Clone, Copy)]
struct Back<L> {
    drho: L,
    force: (L, L),
    xs: (L, L),
}

/// Register `r` of a cluster of `n` (`1..=CLUSTER`) members from slot `s`: `field[s + r W..]`
/// (`W` = `L::WIDTH`). Its lanes past the cluster hold the particles that follow it, or where
/// the field ends its first member: finite values, never a neighbour (their support is 0).
#[inline(always)]
fn cluster_lanes<L: Lanes>(field: &[L::R], s: usize, n: usize, r: usize) -> L {
    let w = L::WIDTH;
    let at = s + r * w;
    if let Some(run) = field.get(at..at + w) {
        return L::load_exact(run);
    }
    let first = field.get(s).copied().unwrap_or(L::R::ZERO);
    let mut t = [first; BLOCK];
    for (l, v) in t.iter_mut().enumerate().take(w) {
        if r * w + l < n {
            *v = field.get(at + l).copied().unwrap_or(first);
        }
    }
    L::load_exact(&t[..w])
}

impl<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>, D: DiffusionTerm<R>>
    RatesOp<'_, '_, '_, R, V, X, D>
{
    /// The pairs of the cluster's members (`c`, each lane seeing the support `s2`) with
    /// candidate `j` of `run`: each member with `|r_ab|^2` below its `s2` adds the pair's
    /// terms to its lane of `sums`; with `BACK` (a fluid candidate, slot `run.first + j`) the
    /// pairs' shares of b, combined over the members by the fixed tree, go to b's slot.
    #[inline(always)]
    fn candidate<L: Lanes<R = R>, const U: usize, const BACK: bool>(
        &mut self,
        (c, s2): (&[Members<L>; U], &[L; U]),
        run: &Run<'_, R>,
        j: usize,
        sums: &mut [Sums<L>; U],
    ) {
        let (xj, yj) = (run.x[j], run.y[j]);
        let (xb, yb) = (L::splat(xj), L::splat(yj));
        let zero = L::splat(R::ZERO);
        let mut near = [Seen {
            rx: zero,
            ry: zero,
            r2: zero,
            hit: L::first(1),
            bits: 0,
        }; U];
        let mut any = 0;
        for ((n, m), s2) in near.iter_mut().zip(c).zip(s2) {
            let (rx, ry) = (m.x - xb, m.y - yb);
            let r2 = rx * rx + ry * ry;
            let hit = r2.lt(*s2);
            let bits = L::bits(hit);
            *n = Seen {
                rx,
                ry,
                r2,
                hit,
                bits,
            };
            any |= bits;
        }
        if any == 0 {
            return;
        }
        let k = self.nb.kernel;
        let mb = L::splat(run.m.get(j).copied().unwrap_or(self.nb.m));
        let (rho, p) = (L::splat(run.rho[j]), L::splat(run.p[j]));
        let (vx, vy) = (L::splat(run.vx[j]), L::splat(run.vy[j]));
        let mut back = [Back {
            drho: zero,
            force: (zero, zero),
            xs: (zero, zero),
        }; U];
        for (((n, m), sum), bk) in near.iter().zip(c).zip(sums.iter_mut()).zip(&mut back) {
            if n.bits == 0 {
                continue;
            }
            // The lanes that are not b's neighbours get mass 0, so every term they give is
            // +-0 (each term is a multiple of m_b, of finite fields), and adding +-0 leaves a
            // sum as it is (a sum that starts at +0 is never -0 under rounding to nearest):
            // the bits of the reference, which adds only the neighbours.
            let b = Neighbour {
                rx: n.rx,
                ry: n.ry,
                r2: n.r2,
                m: L::select(n.hit, mb, zero),
                rho,
                p,
                vx,
                vy,
            };
            let a = &m.own;
            let pr = Pair::new(&k, a, &b);
            let cont = continuity(&pr);
            let mut drho = cont;
            self.diff.add(a, &pr, &mut drho);
            let mut force = pressure(a, &pr);
            self.visc.add(&pr, &mut force);
            let xs = self.xsph.value(&k, &pr);
            sum.drho = sum.drho + drho;
            sum.acc = (sum.acc.0 - force.0, sum.acc.1 - force.1);
            if X::ON {
                sum.xs = (sum.xs.0 - xs.0, sum.xs.1 - xs.1);
            }
            if BACK {
                let mut drho_b = cont;
                self.diff.add_back(a, &pr, &mut drho_b);
                *bk = Back {
                    drho: drho_b,
                    force,
                    xs,
                };
            }
        }
        if BACK {
            let i = (run.first + j).wrapping_sub(self.w0);
            if let Some(o) = self.out.get_mut(i) {
                L::add_shares(o, (&part(&back, 0), &part(&back, 1), &part(&back, 2)));
            }
            if X::ON {
                if let (Some(x), Some(y)) = (self.xs_out.0.get_mut(i), self.xs_out.1.get_mut(i)) {
                    *x += tree4(&part(&back, 3));
                    *y += tree4(&part(&back, 4));
                }
            }
        }
    }
}

/// A candidate as each register of a cluster sees it: `r_ab`, `|r_ab|^2`, and which members
/// have it as a neighbour (as a mask and as bits).
#[derive(Clone, Copy)]
struct Seen<L: Lanes> {
    rx: L,
    ry: L,
    r2: L,
    hit: L::Mask,
    bits: u32,
}

/// A run of candidates of one source, every field cut to the run's length.
struct Run<'r, R> {
    /// The slot of the run's first point in its source.
    first: usize,
    x: &'r [R],
    y: &'r [R],
    rho: &'r [R],
    p: &'r [R],
    vx: &'r [R],
    vy: &'r [R],
    /// Masses, or empty when every point has the scene's.
    m: &'r [R],
}

impl<'r, R> Run<'r, R> {
    /// The points `lo..hi` of `pts` (none if the run leaves the source).
    #[inline(always)]
    fn of(pts: &Points<'r, R>, (lo, hi): (usize, usize)) -> Self {
        let cut = |f: &'r [R]| f.get(lo..hi).unwrap_or(&[]);
        let x = cut(pts.x);
        let n = x.len();
        let part = |f: &'r [R]| cut(f).get(..n).unwrap_or(&[]);
        let (y, rho, p) = (part(pts.y), part(pts.rho), part(pts.p));
        let (vx, vy) = (part(pts.vx), part(pts.vy));
        let n = [y.len(), rho.len(), p.len(), vx.len()]
            .into_iter()
            .fold(vy.len(), usize::min);
        Run {
            first: lo,
            x: &x[..n],
            y: &y[..n],
            rho: &rho[..n],
            p: &p[..n],
            vx: &vx[..n],
            vy: &vy[..n],
            m: pts.m.get(lo..hi).unwrap_or(&[]),
        }
    }
}

/// Quantity `k` of b's share (0 drho, 1 and 2 the force, 3 and 4 the XSPH value), a member a
/// lane. (An index, not a closure: a closure would be compiled apart, without the vector path's
/// target features.)
#[inline(always)]
fn part<L: Lanes, const U: usize>(back: &[Back<L>; U], k: usize) -> [L; U] {
    let mut regs = [L::splat(L::R::ZERO); U];
    for (r, b) in regs.iter_mut().zip(back) {
        *r = match k {
            0 => b.drho,
            1 => b.force.0,
            2 => b.force.1,
            3 => b.xs.0,
            _ => b.xs.1,
        };
    }
    regs
}

impl<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>, D: DiffusionTerm<R>>
    RatesOp<'_, '_, '_, R, V, X, D>
{
    /// The rates of one cluster, the `len` (`1..=CLUSTER`) fluid particles from slot `s` of one
    /// cell: its members' pairs with the fluid ahead of them (the members after them, the
    /// rest of the cell and the cell to the right, the row above; b's shares to b's slot) and
    /// with the boundary points of the stencil, then each member's sums added to its slot.
    #[inline(always)]
    fn cluster<L: Lanes<R = R>, const U: usize>(
        &mut self,
        s: usize,
        len: usize,
        rows: &StencilRows,
    ) {
        let nb = self.nb;
        let f = &nb.fluid;
        let w = L::WIDTH;
        let zero = L::splat(R::ZERO);
        let support = L::splat(nb.kernel.support2);
        let mut c = [Members {
            x: zero,
            y: zero,
            own: Own {
                rho: zero,
                p: zero,
                vx: zero,
                vy: zero,
            },
        }; U];
        // The support each lane sees: 4 h^2, 0 in the lanes past the cluster.
        let mut s2 = [zero; U];
        for (r, (m, s2)) in c.iter_mut().zip(&mut s2).enumerate() {
            *m = Members {
                x: cluster_lanes::<L>(f.x, s, len, r),
                y: cluster_lanes::<L>(f.y, s, len, r),
                own: Own {
                    rho: cluster_lanes::<L>(f.rho, s, len, r),
                    p: cluster_lanes::<L>(f.p, s, len, r),
                    vx: cluster_lanes::<L>(f.vx, s, len, r),
                    vy: cluster_lanes::<L>(f.vy, s, len, r),
                },
            };
            *s2 = first_lanes::<L>(len.saturating_sub(r * w), support);
        }
        let mut sums = [Sums::<L>::zero(); U];
        // The fluid ahead of the first member: the members after it, the rest of the cell and
        // the cell to the right (one run), then the row above; a member is a candidate of the
        // members before it only.
        let own_row = rows.fluid[1].1.max(s + 1);
        if L::WIDTH == 1 {
            // The reference: one call of `candidate` (most of the loop's code; on a soft-float
            // target every copy counts), the members' support chosen per candidate.
            for span in [(s + 1, own_row), rows.fluid[2]] {
                let run = Run::of(f, span);
                for j in 0..run.x.len() {
                    let d = (span.0 + j).saturating_sub(s);
                    let seen = if d < len { before::<L, U>(&s2, d) } else { s2 };
                    self.candidate::<L, U, true>((&c, &seen), &run, j, &mut sums);
                }
            }
        } else {
            // The vector paths: the members first, then the runs without a choice per candidate
            // (the same candidates in the same order).
            let members = Run::of(f, (s, s + len));
            for d in 1..members.x.len() {
                self.candidate::<L, U, true>((&c, &before::<L, U>(&s2, d)), &members, d, &mut sums);
            }
            for span in [(s + len, own_row.max(s + len)), rows.fluid[2]] {
                let run = Run::of(f, span);
                for j in 0..run.x.len() {
                    self.candidate::<L, U, true>((&c, &s2), &run, j, &mut sums);
                }
            }
        }
        // The boundary points of the whole stencil; a tagged one only for its region's members.
        for &span in &rows.bnd {
            let run = Run::of(&nb.bnd, span);
            let tags = nb.bnd_tag.get(span.0..span.1).unwrap_or(&[]);
            for j in 0..run.x.len() {
                let seen = match tags.get(j).copied().unwrap_or(0) {
                    0 => s2,
                    t => {
                        let region = nb.region.get(s..s + len).unwrap_or(&[]);
                        region_lanes::<L, U>(region, t, nb.kernel.support2)
                    }
                };
                self.candidate::<L, U, false>((&c, &seen), &run, j, &mut sums);
            }
        }
        // Each member's sums to its slot.
        for (r, sum) in sums.iter().enumerate() {
            let mut t = [[R::ZERO; BLOCK]; 5];
            sum.drho.store(&mut t[0]);
            sum.acc.0.store(&mut t[1]);
            sum.acc.1.store(&mut t[2]);
            if X::ON {
                sum.xs.0.store(&mut t[3]);
                sum.xs.1.store(&mut t[4]);
            }
            let [d, ax, ay, xx, xy] = t;
            let lanes = d.into_iter().zip(ax).zip(ay).zip(xx).zip(xy);
            for (l, ((((d, ax), ay), xx), xy)) in
                lanes.enumerate().take(w.min(len.saturating_sub(r * w)))
            {
                let i = (s + r * w + l).wrapping_sub(self.w0);
                if let Some(o) = self.out.get_mut(i) {
                    o.drho += d;
                    o.ax += ax;
                    o.ay += ay;
                }
                if X::ON {
                    if let (Some(x), Some(y)) = (self.xs_out.0.get_mut(i), self.xs_out.1.get_mut(i))
                    {
                        *x += xx;
                        *y += xy;
                    }
                }
            }
        }
    }
}

/// The support `s2` of the members before member `d` (`d >= 1`), 0 in the others' lanes.
#[inline(always)]
fn before<L: Lanes, const U: usize>(s2: &[L; U], d: usize) -> [L; U] {
    let mut v = [L::splat(L::R::ZERO); U];
    for (r, (v, &s2)) in v.iter_mut().zip(s2).enumerate() {
        *v = first_lanes::<L>(d.saturating_sub(r * L::WIDTH), s2);
    }
    v
}

/// `v` in the lanes below `n`, 0 in the others (every lane when `n >= L::WIDTH`, none when
/// `n == 0`).
#[inline(always)]
fn first_lanes<L: Lanes>(n: usize, v: L) -> L {
    let zero = L::splat(L::R::ZERO);
    if n == 0 {
        zero
    } else if n >= L::WIDTH {
        v
    } else {
        L::select(L::first(n), v, zero)
    }
}

/// The support `s2` in the lanes of the members of region `t` (`region` holds the cluster's
/// members), 0 in the others, as the registers of a block.
#[inline(always)]
fn region_lanes<L: Lanes, const U: usize>(region: &[u8], t: u8, s2: L::R) -> [L; U] {
    let mut lanes = [L::R::ZERO; BLOCK];
    for (v, &g) in lanes.iter_mut().zip(region) {
        if g == t {
            *v = s2;
        }
    }
    let mut regs = [L::splat(L::R::ZERO); U];
    for (r, v) in regs.iter_mut().enumerate() {
        *v = L::load_exact(&lanes[r * L::WIDTH..(r + 1) * L::WIDTH]);
    }
    regs
}

impl<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>, D: DiffusionTerm<R>> OnLanes<R>
    for RatesOp<'_, '_, '_, R, V, X, D>
{
    type Output = ();

    #[inline(always)]
    fn go<L: Lanes<R = R>>(mut self) {
        let nb = self.nb;
        let (s0, s1) = self.slots;
        if s0 >= s1 {
            return;
        }
        let mut rows = StencilRows::at(nb, s0);
        let mut s = s0;
        while s < s1 {
            rows.advance(nb, s);
            let cell_end = nb.cell_start.get(rows.cell + 1).map_or(s1, |&e| e as usize);
            let len = cell_end.min(s1).saturating_sub(s).clamp(1, CLUSTER);
            // One register holds a cluster, or CLUSTER registers of one lane (the reference).
            if L::WIDTH == 1 {
                self.cluster::<L, CLUSTER>(s, len, &rows);
            } else {
                self.cluster::<L, 1>(s, len, &rows);
            }
            s += len;
        }
    }
}

/// The rates of every fluid particle (`out` and `xs_out` cover the fluid; `xs_out` empty when
/// XSPH is off) under the scene's viscosity and XSPH choice, without density diffusion, on
/// the calling thread ([`rates_on`]).
pub fn rates<R: Real>(
    nb: &Neighbourhood<'_, R>,
    path: Checked,
    visc: ViscosityModel<R>,
    xsph: bool,
    out: &mut [Deriv<R>],
    xs_out: (&mut [R], &mut [R]),
) {
    rates_with(nb, path, visc, xsph, DiffusionModel::None, out, xs_out)
}

/// The rates of every fluid particle under the scene's viscosity, XSPH and density diffusion
/// choice, on the calling thread ([`rates_on`]).
pub fn rates_with<R: Real>(
    nb: &Neighbourhood<'_, R>,
    path: Checked,
    visc: ViscosityModel<R>,
    xsph: bool,
    diffusion: DiffusionModel<R>,
    out: &mut [Deriv<R>],
    xs_out: (&mut [R], &mut [R]),
) {
    let terms = Terms {
        visc,
        xsph,
        diffusion,
    };
    rates_on(&Sequential, nb, path, terms, out, xs_out)
}

/// The scene's choice of pair terms.
#[derive(Clone, Copy, Debug)]
pub struct Terms<R> {
    /// Viscosity.
    pub visc: ViscosityModel<R>,
    /// Whether XSPH is on.
    pub xsph: bool,
    /// Density diffusion.
    pub diffusion: DiffusionModel<R>,
}

/// The rates of every fluid particle (continuity, momentum, XSPH), each fluid pair computed
/// once for both particles, on `exec`'s threads; the same bits for any executor and on every
/// vector path.
///
/// The order of sums (numerics 3): the fluid goes by strips of one cell row, the even rows
/// first, then the odd ones; each strip's particles in slot order by clusters of up to
/// [`CLUSTER`] consecutive particles of one cell. A cluster takes the fluid ahead of its first
/// member (the rest of its cell and the cell to the right, then the three cells of the row
/// above, in slot order), each candidate a neighbour of the members before it within 2h, then
/// the boundary points of the whole stencil (a tagged one only for the members of its region).
/// Each member sums its terms in that order; a fluid candidate's shares from the members,
/// combined by `(l0 + l1) + (l2 + l3)` (0 in the lanes of members it is not a neighbour of),
/// are added to its slot at once; when the cluster is done each member's sums are added to its
/// slot. A slot therefore receives its sums in one order fixed by the data. A strip writes
/// only its row and the row above, so the strips of one phase never share a slot: no atomics.
pub fn rates_on<R: Real, E: Executor>(
    exec: &E,
    nb: &Neighbourhood<'_, R>,
    path: Checked,
    terms: Terms<R>,
    out: &mut [Deriv<R>],
    xs_out: (&mut [R], &mut [R]),
) {
    let n = out.len();
    let (xs_x, xs_y) = xs_out;
    exec.for_each_split((&mut *out, (&mut *xs_x, &mut *xs_y)), &|_, (o, (x, y))| {
        o.fill(Deriv::ZERO);
        x.fill(R::ZERO);
        y.fill(R::ZERO);
    });
    let nx = nb.geo.nx as usize;
    let ny = nb.geo.ny as usize;
    let cells = nb.cell_start.len().saturating_sub(1);
    let row_start = |r: usize| {
        nb.cell_start
            .get((r * nx).min(cells))
            .map_or(n, |&v| (v as usize).min(n))
    };
    for parity in 0..2 {
        let range = |k: usize| {
            let r = 2 * k + parity;
            (row_start(r), row_start(r + 2))
        };
        let ranges = Ranges {
            count: (ny + 1 - parity) / 2,
            range: &range,
        };
        exec.for_each_range((&mut *out, (&mut *xs_x, &mut *xs_y)), &ranges, &|k,
                                                                              w0,
                                                                              (
            o,
            xs,
        )| {
            let r = 2 * k + parity;
            let slots = (row_start(r), row_start(r + 1));
            strip(nb, path, terms, slots, w0, o, xs)
        });
    }
}

/// One strip of [`rates_on`] under the scene's terms (the one dispatch point over the
/// viscosity, XSPH and diffusion combinations), on the lanes of `path`.
fn strip<R: Real>(
    nb: &Neighbourhood<'_, R>,
    path: Checked,
    terms: Terms<R>,
    slots: (usize, usize),
    w0: usize,
    out: &mut [Deriv<R>],
    xs_out: (&mut [R], &mut [R]),
) {
    let at = (slots, w0);
    match terms.diffusion {
        DiffusionModel::None => with_diffusion(nb, path, terms, NoDiffusion, at, out, xs_out),
        DiffusionModel::Molteni(d) => with_diffusion(nb, path, terms, d, at, out, xs_out),
        DiffusionModel::Fourtakas(d) => with_diffusion(nb, path, terms, d, at, out, xs_out),
    }
}

/// [`strip`] for one diffusion term type.
fn with_diffusion<R: Real, D: DiffusionTerm<R>>(
    nb: &Neighbourhood<'_, R>,
    path: Checked,
    terms: Terms<R>,
    diff: D,
    (slots, w0): ((usize, usize), usize),
    out: &mut [Deriv<R>],
    xs_out: (&mut [R], &mut [R]),
) {
    #[allow(clippy::too_many_arguments)]
    fn go<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>, D: DiffusionTerm<R>>(
        nb: &Neighbourhood<'_, R>,
        path: Checked,
        (visc, xsph, diff): (V, X, D),
        slots: (usize, usize),
        w0: usize,
        out: &mut [Deriv<R>],
        xs_out: (&mut [R], &mut [R]),
    ) {
        let op = RatesOp {
            nb,
            visc,
            xsph,
            diff,
            slots,
            w0,
            out,
            xs_out,
        };
        R::on_lanes(path.for_clusters(), op)
    }
    let (s, w, o, x) = (slots, w0, out, xs_out);
    match (terms.visc, terms.xsph) {
        (ViscosityModel::None, false) => go(nb, path, (NoViscosity, NoXsph, diff), s, w, o, x),
        (ViscosityModel::None, true) => go(nb, path, (NoViscosity, Xsph, diff), s, w, o, x),
        (ViscosityModel::Laminar { nu }, false) => {
            go(nb, path, (MorrisViscosity { nu }, NoXsph, diff), s, w, o, x)
        }
        (ViscosityModel::Laminar { nu }, true) => {
            go(nb, path, (MorrisViscosity { nu }, Xsph, diff), s, w, o, x)
        }
        (ViscosityModel::Artificial { alpha_c_h }, false) => go(
            nb,
            path,
            (ArtificialViscosity { alpha_c_h }, NoXsph, diff),
            s,
            w,
            o,
            x,
        ),
        (ViscosityModel::Artificial { alpha_c_h }, true) => go(
            nb,
            path,
            (ArtificialViscosity { alpha_c_h }, Xsph, diff),
            s,
            w,
            o,
            x,
        ),
    }
}
