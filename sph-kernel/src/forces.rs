//! The neighbour loops: rates (continuity, momentum, XSPH), the Shepard filter, interpolation.
//!
//! Gather formulation: the loop runs over particles `a` in sorted order and sums over the
//! neighbours `b` found in the 3x3 cell stencil, in sorted order; each `a` writes only its own
//! output slot. The sums therefore have one fixed order whatever the executor does.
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

/// Read-only view of the sorted points and the grid, shared by all threads.
#[derive(Clone, Copy)]
pub struct Neighbourhood<'s, R> {
    /// Sorted positions \[m\].
    pub x: &'s [R],
    /// Sorted positions \[m\].
    pub y: &'s [R],
    /// Sorted velocities \[m/s\].
    pub vx: &'s [R],
    /// Sorted velocities \[m/s\].
    pub vy: &'s [R],
    /// Sorted densities \[kg/m^3\].
    pub rho: &'s [R],
    /// Sorted pressures \[Pa\].
    pub p: &'s [R],
    /// Sorted masses \[kg/m\].
    pub m: &'s [R],
    /// Sorted tags.
    pub tag: &'s [u8],
    /// Sorted index -> point index.
    pub perm: &'s [u32],
    /// Cell of each point (point order).
    pub cell_of: &'s [u32],
    /// Cell starts.
    pub cell_start: &'s [u32],
    /// Region of each fluid particle.
    pub region: &'s [u8],
    /// Number of fluid particles (points below this index are fluid).
    pub n_fluid: usize,
    /// First dummy point (points from here on are dummies).
    pub dummy_start: usize,
    /// Grid geometry.
    pub geo: GridGeometry<R>,
    /// Kernel.
    pub kernel: WendlandC2<R>,
}

impl<R: Real> Neighbourhood<'_, R> {
    /// Calls `visit` with every point b within 2h of sorted point `s` that `s` may see, in
    /// the fixed order (stencil rows, then sorted index).
    ///
    /// Each stencil row is a contiguous run of sorted points: the fields are sliced to the run
    /// once, so the loop body indexes them without bounds checks.
    #[inline(always)]
    fn for_neighbours(&self, s: usize, reg: u8, mut visit: impl FnMut(&Neighbour<R>)) {
        let p = self.perm[s] as usize;
        let (xa, ya) = (self.x[s], self.y[s]);
        let support2 = self.kernel.support2;
        for (lo, hi) in self.geo.stencil(self.cell_of[p], self.cell_start) {
            let x = &self.x[lo..hi];
            let n = x.len();
            let (y, tag) = (&self.y[lo..hi][..n], &self.tag[lo..hi][..n]);
            let (m, rho, pr) = (
                &self.m[lo..hi][..n],
                &self.rho[lo..hi][..n],
                &self.p[lo..hi][..n],
            );
            let (vx, vy) = (&self.vx[lo..hi][..n], &self.vy[lo..hi][..n]);
            for j in 0..n {
                let rx = xa - x[j];
                let ry = ya - y[j];
                let r2 = rx * rx + ry * ry;
                if r2 < support2 {
                    let t = tag[j];
                    if t == 0 || t == reg {
                        visit(&Neighbour {
                            rx,
                            ry,
                            r2,
                            m: m[j],
                            rho: rho[j],
                            p: pr[j],
                            vx: vx[j],
                            vy: vy[j],
                        });
                    }
                }
            }
        }
    }

    /// Whether sorted point `s` is a fluid particle; its region if so.
    #[inline(always)]
    fn fluid_region(&self, s: usize) -> Option<u8> {
        let p = self.perm[s] as usize;
        if p < self.n_fluid {
            Some(self.region[p])
        } else {
            None
        }
    }

    /// Rates of the fluid particles of `out` (sorted indices `start..start + out.len()`).
    fn rates_chunk<V: ViscosityTerm<R>, X: XsphTerm<R>>(
        &self,
        visc: V,
        xsph: X,
        start: usize,
        out: &mut [Deriv<R>],
    ) {
        let k = &self.kernel;
        for (i, d) in out.iter_mut().enumerate() {
            let s = start + i;
            let Some(reg) = self.fluid_region(s) else {
                *d = Deriv::ZERO;
                continue;
            };
            let a = Own {
                rho: self.rho[s],
                p: self.p[s],
                vx: self.vx[s],
                vy: self.vy[s],
            };
            let mut drho = R::ZERO;
            let mut acc = (R::ZERO, R::ZERO);
            let mut xs = (R::ZERO, R::ZERO);
            self.for_neighbours(s, reg, |nb| {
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
                drho += continuity(&pr);
                pressure(&a, &pr, &mut acc);
                visc.add(&a, &pr, &mut acc);
                xsph.add(k, &a, &pr, &mut xs);
            });
            *d = Deriv {
                drho,
                ax: acc.0,
                ay: acc.1,
                ux: xs.0,
                uy: xs.1,
            };
        }
    }

    /// Shepard-filtered density of the fluid particles of `out` (SPEC 1.5), stored in `drho`:
    /// `rho_a = sum_b m_b W_ab / sum_b (m_b/rho_b) W_ab`, b including a itself.
    pub fn shepard_chunk(&self, start: usize, out: &mut [Deriv<R>]) {
        let k = &self.kernel;
        for (i, d) in out.iter_mut().enumerate() {
            let s = start + i;
            let Some(reg) = self.fluid_region(s) else {
                *d = Deriv::ZERO;
                continue;
            };
            let (mut num, mut den) = (R::ZERO, R::ZERO);
            self.for_neighbours(s, reg, |nb| {
                let q = k.q(nb.r2.sqrt());
                let (t, _) = k.t_and_f(q);
                let mw = nb.m * k.w_qt(q, t);
                num += mw;
                den += mw / nb.rho;
            });
            *d = Deriv {
                drho: num / den,
                ..Deriv::ZERO
            };
        }
    }

    /// Pressure of the dummy particles of `out` (SPEC 2.3), stored in `drho`:
    /// `P_d = max(0, sum_f (P_f + rho_f g (y_f - y_d)) W_df / sum_f W_df)` over fluid f.
    pub fn dummy_pressure_chunk(&self, g: R, start: usize, out: &mut [Deriv<R>]) {
        let k = &self.kernel;
        for (i, d) in out.iter_mut().enumerate() {
            let s = start + i;
            let p = self.perm[s] as usize;
            if p < self.dummy_start {
                continue;
            }
            let (xd, yd) = (self.x[s], self.y[s]);
            let (mut num, mut den) = (R::ZERO, R::ZERO);
            for (lo, hi) in self.geo.stencil(self.cell_of[p], self.cell_start) {
                for b in lo..hi {
                    if (self.perm[b] as usize) >= self.n_fluid {
                        continue;
                    }
                    let rx = xd - self.x[b];
                    let ry = yd - self.y[b];
                    let r2 = rx * rx + ry * ry;
                    if r2 < k.support2 {
                        let q = k.q(r2.sqrt());
                        let (t, _) = k.t_and_f(q);
                        let w = k.w_qt(q, t);
                        num += (self.p[b] + self.rho[b] * g * (self.y[b] - yd)) * w;
                        den += w;
                    }
                }
            }
            let pd = if den > R::ZERO { num / den } else { R::ZERO };
            *d = Deriv {
                drho: pd.max(R::ZERO),
                ..Deriv::ZERO
            };
        }
    }

    /// SPH-interpolated density of the fluid alone at an arbitrary point (SPEC 3.4):
    /// `rho(x) = sum_b m_b W(x - x_b)` over fluid particles. `None` outside the grid.
    pub fn fluid_density_at(&self, x: R, y: R) -> Option<R> {
        let cell = self.geo.cell(x, y)?;
        let k = &self.kernel;
        let mut rho = R::ZERO;
        for (lo, hi) in self.geo.stencil(cell, self.cell_start) {
            for b in lo..hi {
                if (self.perm[b] as usize) >= self.n_fluid {
                    continue;
                }
                let rx = x - self.x[b];
                let ry = y - self.y[b];
                let r2 = rx * rx + ry * ry;
                if r2 < k.support2 {
                    let q = k.q(r2.sqrt());
                    let (t, _) = k.t_and_f(q);
                    rho += self.m[b] * k.w_qt(q, t);
                }
            }
        }
        Some(rho)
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
) {
    match (visc, xsph) {
        (ViscosityModel::None, false) => nb.rates_chunk(NoViscosity, NoXsph, start, out),
        (ViscosityModel::None, true) => nb.rates_chunk(NoViscosity, Xsph, start, out),
        (ViscosityModel::Laminar { nu, eta2 }, false) => {
            nb.rates_chunk(MorrisViscosity { nu, eta2 }, NoXsph, start, out)
        }
        (ViscosityModel::Laminar { nu, eta2 }, true) => {
            nb.rates_chunk(MorrisViscosity { nu, eta2 }, Xsph, start, out)
        }
        (ViscosityModel::Artificial { alpha_c_h, eta2 }, false) => {
            nb.rates_chunk(ArtificialViscosity { alpha_c_h, eta2 }, NoXsph, start, out)
        }
        (ViscosityModel::Artificial { alpha_c_h, eta2 }, true) => {
            nb.rates_chunk(ArtificialViscosity { alpha_c_h, eta2 }, Xsph, start, out)
        }
    }
}
