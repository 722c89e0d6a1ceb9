//! The neighbour loops: rates (continuity, momentum, XSPH), the Shepard filter, interpolation.
//!
//! Gather formulation: the loop runs over the fluid particles `a` in cell order and sums over
//! the neighbours `b` found in the 3x3 cell stencil: the fluid runs of the three rows, then the
//! boundary runs of the three rows, each in cell order; each `a` writes only its own output
//! slot. The sums therefore have one fixed order whatever the executor does.
//!
//! Lanes: consecutive particles of one cell share the stencil, so up to eight of them go
//! through it together (each candidate's fields are loaded once and its distance to all of
//! them tested at once). Each particle still gets its neighbours one at a time in its own fixed
//! order, so a particle's sums have the same bits whatever group it was computed in.
//!
//! A boundary point `b` with tag `k != 0` is seen only by fluid particles of region `k`
//! (SPEC 2.2). Fluid particles and untagged boundary points are seen by all.
//!
//! Dispatch: [`rates`] matches the scene's viscosity and XSPH choice once and calls a loop
//! monomorphised for that combination, so an effect that is off is absent from the loop.

use crate::grid::GridGeometry;
use crate::particles::Deriv;
use crate::real::Real;
use crate::scene::ViscosityModel;
use crate::terms::{
    continuity, pressure, ArtificialViscosity, MorrisViscosity, NoViscosity, NoXsph, Own, Pair,
    ViscosityTerm, Xsph, XsphTerm,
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
        }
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
        mut visit: impl FnMut(usize, &Neighbour<R>),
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
                let (rho, pr) = (&pts.rho[lo..hi][..n], &pts.p[lo..hi][..n]);
                let (vx, vy) = (&pts.vx[lo..hi][..n], &pts.vy[lo..hi][..n]);
                let tag = tags.map(|t| &t[lo..hi][..n]);
                for j in 0..n {
                    let (xb, yb) = (x[j], y[j]);
                    let mut rx = [R::ZERO; L];
                    let mut ry = [R::ZERO; L];
                    let mut r2 = [R::ZERO; L];
                    let mut any = false;
                    for l in 0..L {
                        rx[l] = xa[l] - xb;
                        ry[l] = ya[l] - yb;
                        r2[l] = rx[l] * rx[l] + ry[l] * ry[l];
                        any |= r2[l] < support2;
                    }
                    if !any {
                        continue;
                    }
                    let t = tag.map_or(0, |t| t[j]);
                    for l in 0..L {
                        if r2[l] < support2 && (t == 0 || t == reg[l]) {
                            let nb = Neighbour {
                                rx: rx[l],
                                ry: ry[l],
                                r2: r2[l],
                                m,
                                rho: rho[j],
                                p: pr[j],
                                vx: vx[j],
                                vy: vy[j],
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

    /// Rates of the fluid particles `start..start + out.len()`; the XSPH sums go to `xs`
    /// (two slices of the same chunk, empty when XSPH is off).
    fn rates_chunk<V: ViscosityTerm<R>, X: XsphTerm<R>>(
        &self,
        visc: V,
        xsph: X,
        start: usize,
        out: &mut [Deriv<R>],
        xs_out: (&mut [R], &mut [R]),
    ) {
        struct Group<'g, 'n, 's, R: Real, V, X> {
            nb: &'n Neighbourhood<'s, R>,
            visc: V,
            xsph: X,
            out: &'g mut [Deriv<R>],
            xs_out: (&'g mut [R], &'g mut [R]),
        }
        impl<R: Real, V: ViscosityTerm<R>, X: XsphTerm<R>> LaneGroups for Group<'_, '_, '_, R, V, X> {
            #[inline(always)]
            fn run<const L: usize>(&mut self, i: usize, s: usize, rows: &StencilRows) -> usize {
                let (nb, k) = (self.nb, &self.nb.kernel);
                let mut r: [Rates<R>; L] = core::array::from_fn(|l| Rates::new(nb, s + l));
                nb.for_neighbours::<L>(s, rows, |l, b| r[l].add(k, self.visc, self.xsph, b));
                for (l, r) in r.iter().enumerate() {
                    r.write(i + l, self.out, &mut self.xs_out);
                }
                L
            }
        }
        let len = out.len();
        self.for_groups(
            start,
            len,
            Group {
                nb: self,
                visc,
                xsph,
                out,
                xs_out,
            },
        );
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

/// The sums of one particle's rates while its neighbours are visited.
struct Rates<R> {
    a: Own<R>,
    drho: R,
    acc: (R, R),
    xs: (R, R),
}

impl<R: Real> Rates<R> {
    #[inline(always)]
    fn new(nb: &Neighbourhood<'_, R>, s: usize) -> Self {
        let f = &nb.fluid;
        Rates {
            a: Own {
                rho: f.rho[s],
                p: f.p[s],
                vx: f.vx[s],
                vy: f.vy[s],
            },
            drho: R::ZERO,
            acc: (R::ZERO, R::ZERO),
            xs: (R::ZERO, R::ZERO),
        }
    }

    /// Adds neighbour `nb`'s terms (SPEC 1.2, 1.3, 1.6).
    #[inline(always)]
    fn add<V: ViscosityTerm<R>, X: XsphTerm<R>>(
        &mut self,
        k: &WendlandC2<R>,
        visc: V,
        xsph: X,
        nb: &Neighbour<R>,
    ) {
        let a = &self.a;
        let q = k.q(nb.r2.sqrt());
        let (t, f) = k.t_and_f(q);
        let pr = Pair {
            rx: nb.rx,
            ry: nb.ry,
            r2: nb.r2,
            q,
            t,
            f,
            m_b: nb.m,
            rho_b: nb.rho,
            p_b: nb.p,
            ux: a.vx - nb.vx,
            uy: a.vy - nb.vy,
        };
        self.drho += continuity(&pr);
        pressure(a, &pr, &mut self.acc);
        visc.add(a, &pr, &mut self.acc);
        xsph.add(k, a, &pr, &mut self.xs);
    }

    #[inline(always)]
    fn write(&self, i: usize, out: &mut [Deriv<R>], xs_out: &mut (&mut [R], &mut [R])) {
        out[i] = Deriv {
            drho: self.drho,
            ax: self.acc.0,
            ay: self.acc.1,
        };
        if let (Some(x), Some(y)) = (xs_out.0.get_mut(i), xs_out.1.get_mut(i)) {
            *x = self.xs.0;
            *y = self.xs.1;
        }
    }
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

/// A neighbour b of a particle a, as the loops read it: `r_ab = r_a - r_b` \[m\], `|r_ab|^2`
/// \[m^2\], and b's mass \[kg/m\], density \[kg/m^3\], pressure \[Pa\] and velocity \[m/s\].
struct Neighbour<R> {
    rx: R,
    ry: R,
    r2: R,
    m: R,
    rho: R,
    p: R,
    vx: R,
    vy: R,
}

/// The rates for one chunk under the scene's viscosity and XSPH choice (the one dispatch point).
pub fn rates<R: Real>(
    nb: &Neighbourhood<'_, R>,
    visc: ViscosityModel<R>,
    xsph: bool,
    start: usize,
    out: &mut [Deriv<R>],
    xs: (&mut [R], &mut [R]),
) {
    match (visc, xsph) {
        (ViscosityModel::None, false) => nb.rates_chunk(NoViscosity, NoXsph, start, out, xs),
        (ViscosityModel::None, true) => nb.rates_chunk(NoViscosity, Xsph, start, out, xs),
        (ViscosityModel::Laminar { nu, eta2 }, false) => {
            nb.rates_chunk(MorrisViscosity { nu, eta2 }, NoXsph, start, out, xs)
        }
        (ViscosityModel::Laminar { nu, eta2 }, true) => {
            nb.rates_chunk(MorrisViscosity { nu, eta2 }, Xsph, start, out, xs)
        }
        (ViscosityModel::Artificial { alpha_c_h, eta2 }, false) => nb.rates_chunk(
            ArtificialViscosity { alpha_c_h, eta2 },
            NoXsph,
            start,
            out,
            xs,
        ),
        (ViscosityModel::Artificial { alpha_c_h, eta2 }, true) => nb.rates_chunk(
            ArtificialViscosity { alpha_c_h, eta2 },
            Xsph,
            start,
            out,
            xs,
        ),
    }
}
