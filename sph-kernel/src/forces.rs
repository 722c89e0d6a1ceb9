//! The neighbour loops: rates (continuity, momentum, XSPH), the Shepard filter, interpolation.
//!
//! The rates ([`rates_on`]) compute each fluid pair once for both particles: a particle `a`
//! lists the fluid ahead of it in the 3x3 cell stencil (the rest of its cell and the cell to
//! the right, then the row above) and all its boundary neighbours; each pair's terms go to
//! `a`'s lanes and, for a fluid pair, b's share (the same continuity term, the opposite
//! force) straight to b's slot. The fluid runs by strips of one cell row, even rows then odd
//! ones: a strip writes only its row and the row above, so the strips of one phase never share
//! a slot, and every slot receives its sums in one order fixed by the data, whatever the
//! executor does (no atomics). `a`'s lanes use the lane-blocked order of [`crate::simd`]: its
//! k-th neighbour from each source goes to lane `k % 8`, the lanes combined by one fixed tree,
//! on every path.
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
use crate::simd::{filter, Checked, Lanes, List, OnLanes, Query, Source, BLOCK, CAP, PIECE};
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

    /// The masses of the points `idx[at..at + L::WIDTH]` on lanes (an index past the end reads
    /// the last point, as [`Lanes::gather`] does), `m0` in every lane when they carry none.
    #[inline(always)]
    fn masses<L: Lanes<R = R>>(&self, m0: R, idx: &[u32], at: usize) -> L {
        let Some(last) = self.m.len().checked_sub(1) else {
            return L::splat(m0);
        };
        let mut lanes = [m0; crate::simd::BLOCK];
        for (l, v) in lanes.iter_mut().enumerate().take(L::WIDTH) {
            *v = self.m[(idx[at + l] as usize).min(last)];
        }
        L::load_exact(&lanes[..L::WIDTH])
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

/// A particle's lane partial sums (one value of `L` covers `L::WIDTH` lanes).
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

    /// Quantity `k`: 0 drho, 1 and 2 the acceleration, 3 and 4 the XSPH sum.
    #[inline(always)]
    fn part(&self, k: usize) -> L {
        match k {
            0 => self.drho,
            1 => self.acc.0,
            2 => self.acc.1,
            3 => self.xs.0,
            _ => self.xs.1,
        }
    }
}

/// The eight lane partials of quantity `k` ([`Sums::part`]) of a particle's sums, combined by
/// the fixed tree. (An index, not a closure: a closure would be compiled apart, without the
/// vector path's target features.)
#[inline(always)]
fn combine<L: Lanes>(sums: &L::Block<Sums<L>>, k: usize) -> L::R {
    let mut regs = L::block(L::splat(L::R::ZERO));
    for (r, s) in regs.as_mut().iter_mut().zip(sums.as_ref()) {
        *r = s.part(k);
    }
    L::tree(&regs)
}

/// What one register of pairs gives b: its density rate, the pair's force (b gains it) and the
/// XSPH value (b's sum gains it).
struct Back<L> {
    drho: L,
    force: (L, L),
    xs: (L, L),
}

impl<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>, D: DiffusionTerm<R>>
    RatesOp<'_, '_, '_, R, V, X, D>
{
    /// Adds the neighbours of `list` (from source `pts`) to `sums` a block at a time: all of
    /// them if `all`, else the whole blocks, keeping the rest in the list. With `BACK` (the
    /// fluid's forward neighbours) each pair's share of b is added to b's slot, lane by lane in
    /// list order.
    #[inline(always)]
    fn sum_blocks<L: Lanes<R = R>, const BACK: bool>(
        &mut self,
        list: &mut List,
        pts: &Points<'_, R>,
        (a, (xa, ya)): (&Own<L>, (L, L)),
        sums: &mut L::Block<Sums<L>>,
        all: bool,
    ) {
        let end = if all { list.n } else { list.n / BLOCK * BLOCK };
        let k = self.nb.kernel;
        let m0 = self.nb.m;
        let src = Source::new((pts.x, pts.y), pts.rho, pts.p, (pts.vx, pts.vy));
        let mut b0 = 0;
        while b0 < end {
            let valid = end - b0;
            for (sb, sum) in sums.as_mut().iter_mut().enumerate() {
                let lo = sb * L::WIDTH;
                if lo >= valid {
                    break;
                }
                let at = b0 + lo;
                let lanes = valid - lo;
                let g = L::gather(&src, &list.idx, at);
                let m = pts.masses::<L>(m0, &list.idx, at);
                // The lanes past the list get mass 0, so every term they give is +-0 (each
                // term is a multiple of m_b, of finite fields: the gather reads real points),
                // and adding +-0 leaves a lane sum as it is (a sum that starts at +0 is never
                // -0 under rounding to nearest): the bits of the reference, which has no such
                // lanes.
                let m = if lanes >= L::WIDTH {
                    m
                } else {
                    L::select(L::first(lanes), m, L::splat(R::ZERO))
                };
                // As the filter computed them (`simd::filter`): the same bits.
                let (rx, ry) = (xa - g.x, ya - g.y);
                let b = Neighbour {
                    rx,
                    ry,
                    r2: rx * rx + ry * ry,
                    m,
                    rho: g.rho,
                    p: g.p,
                    vx: g.vx,
                    vy: g.vy,
                };
                let pr = Pair::new(&k, a, &b);
                let c = continuity(&pr);
                let mut drho = c;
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
                    let mut drho_b = c;
                    self.diff.add_back(a, &pr, &mut drho_b);
                    let back = Back {
                        drho: drho_b,
                        force,
                        xs,
                    };
                    self.scatter::<L>(&list.idx[at..], lanes.min(L::WIDTH), &back);
                }
            }
            b0 += BLOCK;
        }
        list.keep_from(end);
    }

    /// Adds the first `n` lanes of `back` to the slots of the neighbours `idx[..n]`, in lane
    /// order.
    #[inline(always)]
    fn scatter<L: Lanes<R = R>>(&mut self, idx: &[u32], n: usize, back: &Back<L>) {
        let shares = (back.drho, back.force.0, back.force.1);
        let xs = if X::ON {
            Some((&mut *self.xs_out.0, &mut *self.xs_out.1, back.xs))
        } else {
            None
        };
        L::add_to_slots((self.out, xs), idx, self.w0, n, shares);
    }

    /// Lists the neighbours of `q` in the runs of one source and adds them to `sums` (with
    /// `BACK`, b's share to b's slot): the source's neighbours are dealt from lane 0.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn source<L: Lanes<R = R>, const BACK: bool>(
        &mut self,
        list: &mut List,
        pts: &Points<'_, R>,
        runs: &[(usize, usize)],
        tags: Option<&[u8]>,
        (q, a, pos): (&Query<R>, &Own<L>, (L, L)),
        sums: &mut L::Block<Sums<L>>,
    ) {
        list.n = 0;
        for &(lo, hi) in runs {
            let mut j = lo;
            while j < hi {
                let e = hi.min(j + PIECE);
                if list.n > CAP - PIECE {
                    self.sum_blocks::<L, BACK>(list, pts, (a, pos), sums, false);
                }
                filter::<L>(q, pts.x, pts.y, tags, (j, e), list);
                j = e;
            }
        }
        self.sum_blocks::<L, BACK>(list, pts, (a, pos), sums, true);
    }
}

impl<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>, D: DiffusionTerm<R>> OnLanes<R>
    for RatesOp<'_, '_, '_, R, V, X, D>
{
    type Output = ();

    #[inline(always)]
    fn go<L: Lanes<R = R>>(mut self) {
        let nb = self.nb;
        let f = &nb.fluid;
        let (s0, s1) = self.slots;
        if s0 >= s1 {
            return;
        }
        let mut list = List::new();
        let mut rows = StencilRows::at(nb, s0);
        for s in s0..s1 {
            rows.advance(nb, s);
            let a = Own {
                rho: L::splat(f.rho[s]),
                p: L::splat(f.p[s]),
                vx: L::splat(f.vx[s]),
                vy: L::splat(f.vy[s]),
            };
            let pos = (L::splat(f.x[s]), L::splat(f.y[s]));
            let q = Query {
                x: f.x[s],
                y: f.y[s],
                support2: nb.kernel.support2,
                region: nb.region[s],
            };
            let mut sums = L::block(Sums::<L>::zero());
            // The fluid ahead of s in the stencil: the rest of its cell and the cell to the
            // right (one run), then the row above; each pair once, b's share to b.
            let own_row = rows.fluid[1].1.max(s + 1);
            let ahead = [(s + 1, own_row), rows.fluid[2]];
            self.source::<L, true>(&mut list, &nb.fluid, &ahead, None, (&q, &a, pos), &mut sums);
            let bnd_runs = rows.bnd;
            let tags = Some(nb.bnd_tag);
            self.source::<L, false>(
                &mut list,
                &nb.bnd,
                &bnd_runs,
                tags,
                (&q, &a, pos),
                &mut sums,
            );
            let i = s - self.w0;
            if let Some(o) = self.out.get_mut(i) {
                o.drho += combine::<L>(&sums, 0);
                o.ax += combine::<L>(&sums, 1);
                o.ay += combine::<L>(&sums, 2);
            }
            if X::ON {
                if let (Some(x), Some(y)) = (self.xs_out.0.get_mut(i), self.xs_out.1.get_mut(i)) {
                    *x += combine::<L>(&sums, 3);
                    *y += combine::<L>(&sums, 4);
                }
            }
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
/// The order of sums: the fluid goes by strips of one cell row, the even rows first, then the
/// odd ones; each strip's particles in slot order. A particle `a` lists its fluid neighbours
/// ahead of it in the stencil (the rest of its cell and the cell to the right, then the three
/// cells of the row above, in slot order), then its boundary neighbours (the whole stencil);
/// their terms go to `a`'s lanes (the k-th neighbour of each source to lane `k % 8`), and each
/// fluid pair's share of `b` is added to `b`'s slot at once. When `a` is done its lanes,
/// combined by the fixed tree, are added to its slot. A slot therefore receives its sums in
/// one order fixed by the data: the pairs of the particles before it in its strip, its own,
/// and those of the strip below, in the order the two phases run them. A strip writes only its
/// row and the row above, so the strips of one phase never share a slot: no atomics.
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
        R::on_lanes(path, op)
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
