//! Pair terms of the neighbour loop, each a small function whose body reads like its formula.
//!
//! Continuity (SPEC 1.2) and the pressure gradient (SPEC 1.3) are always on. Viscosity and XSPH
//! are generic term types with a zero-sized "off" type, so a term that a scene leaves out is
//! absent from the machine code of the loop (see [`crate::forces`] for the dispatch).
//!
//! Every term is written once over [`Lanes`]: for one pair at a time ([`crate::simd::One`]) or
//! for a register of pairs, with the same operations on each lane, so every vector path gives
//! the bits of the scalar one. A term's `if` is a [`Lanes::select`].
//!
//! Notation: `a` is the particle whose rates are summed, `b` the neighbour,
//! `r_ab = r_a - r_b`, `u_ab = u_a - u_b`, `grad_a W_ab = F(r) r_ab` (see [`crate::wendland`]).
//!
//! Each fluid pair is computed once for both particles ([`crate::forces`]): with one mass for
//! every fluid particle the momentum and XSPH terms are antisymmetric and continuity is
//! symmetric, so a term gives the pair's value once (`force`: what b gains and a loses) and
//! only density diffusion, whose volumes differ, computes b's share apart
//! ([`DiffusionTerm::add_back`]).
//!
//! Divisions: one per pair. A pair's denominators (`rho_a rho_b`, `rho_bar_ab`,
//! `|r_ab|^2 + eta^2`) come from the one reciprocal `1 / (rho_a rho_b (|r_ab|^2 + eta^2)
//! (rho_a + rho_b))` ([`Factors`]); a division costs as much as ten multiplications, and the
//! loop is bound by them. The fixed-point backend, whose range cannot hold that product, divides
//! by each denominator instead ([`Arith::ONE_DIVISION`]).

use crate::real::{Arith, Real};
use crate::simd::Lanes;
use crate::wendland::WendlandC2;

/// What the pair loop knows of particle `a`.
#[derive(Clone, Copy, Debug)]
pub struct Own<L> {
    /// Density \[kg/m^3\].
    pub rho: L,
    /// Pressure \[Pa\].
    pub p: L,
    /// Velocity \[m/s\].
    pub vx: L,
    /// Velocity \[m/s\].
    pub vy: L,
}

/// A neighbour b of a particle a, as the loop reads it.
#[derive(Clone, Copy, Debug)]
pub struct Neighbour<L> {
    /// r_ab, x \[m\].
    pub rx: L,
    /// r_ab, y \[m\].
    pub ry: L,
    /// |r_ab|^2 \[m^2\].
    pub r2: L,
    /// Mass of b \[kg/m\].
    pub m: L,
    /// Density of b \[kg/m^3\].
    pub rho: L,
    /// Pressure of b \[Pa\].
    pub p: L,
    /// Velocity of b \[m/s\].
    pub vx: L,
    /// Velocity of b \[m/s\].
    pub vy: L,
}

/// The reciprocal denominators of a pair.
#[derive(Clone, Copy, Debug)]
pub struct Factors<L> {
    /// `1 / (rho_a rho_b)` \[m^6/kg^2\].
    pub inv_rho_ab: L,
    /// `1 / rho_bar_ab`, `rho_bar_ab = (rho_a + rho_b)/2` \[m^3/kg\].
    pub inv_rho_bar: L,
    /// `1 / (rho_bar_ab (|r_ab|^2 + eta^2))`.
    pub inv_rho_bar_d2: L,
    /// `1 / (|r_ab|^2 + eta^2)` \[1/m^2\].
    pub inv_d2: L,
    /// `(rho_a + rho_b) / (rho_a rho_b)` \[m^3/kg\].
    pub sum_over_prod: L,
}

impl<L: Lanes> Factors<L> {
    /// The factors of densities `rho_a`, `rho_b` at `d2 = |r_ab|^2 + eta^2`.
    #[inline(always)]
    pub fn new(rho_a: L, rho_b: L, d2: L) -> Self {
        let one = L::splat(L::R::ONE);
        let two = one + one;
        let sum = rho_a + rho_b;
        let prod = rho_a * rho_b;
        if L::R::ONE_DIVISION {
            let pd = prod * d2;
            let inv = one / (pd * sum);
            let inv_rho_bar_d2 = two * (inv * prod);
            let inv_rho_ab = (inv * sum) * d2;
            Factors {
                inv_rho_ab,
                sum_over_prod: inv_rho_ab * sum,
                inv_rho_bar: inv_rho_bar_d2 * d2,
                inv_rho_bar_d2,
                inv_d2: (inv * prod) * sum,
            }
        } else {
            Factors {
                inv_rho_ab: one / prod,
                inv_rho_bar: two / sum,
                inv_rho_bar_d2: two / (sum * d2),
                inv_d2: one / d2,
                sum_over_prod: sum / prod,
            }
        }
    }
}

/// One interacting pair (a, b) with `r_ab < 2h`.
#[derive(Clone, Copy, Debug)]
pub struct Pair<L> {
    /// r_ab, x \[m\].
    pub rx: L,
    /// r_ab, y \[m\].
    pub ry: L,
    /// |r_ab|^2 \[m^2\].
    pub r2: L,
    /// q = |r_ab|/h.
    pub q: L,
    /// t = 1 - q/2.
    pub t: L,
    /// Gradient factor F \[1/m^4\]: grad_a W_ab = F r_ab.
    pub f: L,
    /// Mass of b \[kg/m\].
    pub m_b: L,
    /// Density of b \[kg/m^3\].
    pub rho_b: L,
    /// Pressure of b \[Pa\].
    pub p_b: L,
    /// u_ab, x \[m/s\].
    pub ux: L,
    /// u_ab, y \[m/s\].
    pub uy: L,
    /// u_ab . r_ab \[m^2/s\].
    pub ur: L,
    /// The reciprocal denominators.
    pub inv: Factors<L>,
}

impl<L: Lanes> Pair<L> {
    /// The pair of `a` and its neighbour `b` under kernel `k`.
    #[inline(always)]
    pub fn new(k: &WendlandC2<L::R>, a: &Own<L>, b: &Neighbour<L>) -> Self {
        let q = b.r2.sqrt() * L::splat(k.inv_h());
        let (t, f) = k.t_and_f_lanes(q);
        let ux = a.vx - b.vx;
        let uy = a.vy - b.vy;
        Pair {
            rx: b.rx,
            ry: b.ry,
            r2: b.r2,
            q,
            t,
            f,
            m_b: b.m,
            rho_b: b.rho,
            p_b: b.p,
            ux,
            uy,
            ur: ux * b.rx + uy * b.ry,
            inv: Factors::new(a.rho, b.rho, b.r2 + L::splat(k.eta2)),
        }
    }
}

/// A viscous acceleration term of a pair.
pub trait ViscosityTerm<R: Real>: Copy + Send + Sync {
    /// Name in output headers.
    const NAME: &'static str;
    /// Adds this pair's contribution to `force` \[m/s^2\], the pair's acceleration of b
    /// (`-du_a/dt` of the pair; b's mass is a's).
    fn add<L: Lanes<R = R>>(&self, pr: &Pair<L>, force: &mut (L, L));
}

/// No viscosity: adds nothing (and compiles to nothing).
#[derive(Clone, Copy, Debug)]
pub struct NoViscosity;

impl<R: Real> ViscosityTerm<R> for NoViscosity {
    const NAME: &'static str = "none";
    #[inline(always)]
    fn add<L: Lanes<R = R>>(&self, _: &Pair<L>, _: &mut (L, L)) {}
}

/// Morris laminar viscosity, SPEC 1.3:
/// `du_a/dt += m_b nu (rho_a + rho_b)/(rho_a rho_b) (r_ab . grad_a W_ab)/(r^2 + eta^2) u_ab`.
#[derive(Clone, Copy, Debug)]
pub struct MorrisViscosity<R> {
    /// Kinematic viscosity nu \[m^2/s\].
    pub nu: R,
}

impl<R: Real> ViscosityTerm<R> for MorrisViscosity<R> {
    const NAME: &'static str = "laminar";
    #[inline(always)]
    fn add<L: Lanes<R = R>>(&self, pr: &Pair<L>, force: &mut (L, L)) {
        let mu_term = L::splat(self.nu) * pr.inv.sum_over_prod;
        let r_dot_grad = pr.f * pr.r2;
        let s = pr.m_b * mu_term * r_dot_grad * pr.inv.inv_d2;
        force.0 = force.0 - s * pr.ux;
        force.1 = force.1 - s * pr.uy;
    }
}

/// Monaghan's artificial viscosity, SPEC 1.3: for approaching pairs (u_ab . r_ab < 0),
/// `Pi_ab = -alpha c_s h (u_ab . r_ab) / (rho_bar (r^2 + eta^2))` and
/// `du_a/dt -= m_b Pi_ab grad_a W_ab`.
#[derive(Clone, Copy, Debug)]
pub struct ArtificialViscosity<R> {
    /// alpha c_s h \[m^2/s\].
    pub alpha_c_h: R,
}

impl<R: Real> ViscosityTerm<R> for ArtificialViscosity<R> {
    const NAME: &'static str = "artificial";
    #[inline(always)]
    fn add<L: Lanes<R = R>>(&self, pr: &Pair<L>, force: &mut (L, L)) {
        let zero = L::splat(R::ZERO);
        let approaching = pr.ur.lt(zero);
        let pi_ab = zero - L::splat(self.alpha_c_h) * pr.ur * pr.inv.inv_rho_bar_d2;
        let s = pr.m_b * pi_ab * pr.f;
        force.0 = L::select(approaching, force.0 + s * pr.rx, force.0);
        force.1 = L::select(approaching, force.1 + s * pr.ry, force.1);
    }
}

/// The XSPH velocity correction, SPEC 1.6:
/// `sum_b (m_b / rho_bar_ab) (u_b - u_a) W_ab` (the caller multiplies by eps).
pub trait XsphTerm<R: Real>: Copy + Send + Sync {
    /// Name in output headers.
    const NAME: &'static str;
    /// Whether the term is on (the loops skip its sums when not).
    const ON: bool;
    /// The pair's value `(m_b / rho_bar_ab) u_ab W_ab` \[m/s\]: b's sum gains it, a's loses it.
    fn value<L: Lanes<R = R>>(&self, k: &WendlandC2<R>, pr: &Pair<L>) -> (L, L);
}

/// No XSPH.
#[derive(Clone, Copy, Debug)]
pub struct NoXsph;

impl<R: Real> XsphTerm<R> for NoXsph {
    const NAME: &'static str = "off";
    const ON: bool = false;
    #[inline(always)]
    fn value<L: Lanes<R = R>>(&self, _: &WendlandC2<R>, _: &Pair<L>) -> (L, L) {
        let z = L::splat(R::ZERO);
        (z, z)
    }
}

/// XSPH on.
#[derive(Clone, Copy, Debug)]
pub struct Xsph;

impl<R: Real> XsphTerm<R> for Xsph {
    const NAME: &'static str = "xsph";
    const ON: bool = true;
    #[inline(always)]
    fn value<L: Lanes<R = R>>(&self, k: &WendlandC2<R>, pr: &Pair<L>) -> (L, L) {
        let s = pr.m_b * pr.inv.inv_rho_bar * k.w_qt_lanes(pr.q, pr.t);
        (s * pr.ux, s * pr.uy)
    }
}

/// Continuity, SPEC 1.2: `d rho_a/dt += m_b u_ab . grad_a W_ab`.
#[inline(always)]
pub fn continuity<L: Lanes>(pr: &Pair<L>) -> L {
    pr.m_b * pr.f * pr.ur
}

/// Pressure gradient, SPEC 1.3: `du_a/dt -= m_b (P_a + P_b)/(rho_a rho_b) grad_a W_ab`. Returns
/// the pair's force `m_b (P_a + P_b)/(rho_a rho_b) F r_ab` (b gains it, a loses it).
#[inline(always)]
pub fn pressure<L: Lanes>(a: &Own<L>, pr: &Pair<L>) -> (L, L) {
    let s = pr.m_b * (a.p + pr.p_b) * pr.inv.inv_rho_ab * pr.f;
    (s * pr.rx, s * pr.ry)
}

/// A density diffusion term added to d rho_a/dt (delta-SPH): `D_a += sum_b delta h c_s psi_ab .
/// grad_a W_ab V_b`, `psi_ab = 2 (rho_b - rho_a - rho^H_ab) (r_b - r_a) / (|r_ab|^2 + eta^2)`,
/// `V_b = m_b / rho_b`. With `r_ab . grad_a W_ab = F |r_ab|^2` the pair adds
/// `-2 delta h c_s V_b (rho_b - rho_a - rho^H_ab) F |r_ab|^2 / (|r_ab|^2 + eta^2)` (F < 0: a
/// denser neighbour raises rho_a). `1/rho_b` is `rho_a / (rho_a rho_b)` (no division of its own).
pub trait DiffusionTerm<R: Real>: Copy + Send + Sync {
    /// Name in output headers.
    const NAME: &'static str;
    /// Adds this pair's contribution to `drho` \[kg/(m^3 s)\].
    fn add<L: Lanes<R = R>>(&self, a: &Own<L>, pr: &Pair<L>, drho: &mut L);
    /// Adds this pair's contribution to b's `drho` (a fluid pair: b's mass is a's).
    fn add_back<L: Lanes<R = R>>(&self, a: &Own<L>, pr: &Pair<L>, drho: &mut L);
}

/// No density diffusion: adds nothing (and compiles to nothing).
#[derive(Clone, Copy, Debug)]
pub struct NoDiffusion;

impl<R: Real> DiffusionTerm<R> for NoDiffusion {
    const NAME: &'static str = "none";
    #[inline(always)]
    fn add<L: Lanes<R = R>>(&self, _: &Own<L>, _: &Pair<L>, _: &mut L) {}
    #[inline(always)]
    fn add_back<L: Lanes<R = R>>(&self, _: &Own<L>, _: &Pair<L>, _: &mut L) {}
}

/// The pair's diffusive flux into a for a density difference `d_rho` \[kg/m^3\]: `-coef V_b d_rho
/// F |r_ab|^2 / (|r_ab|^2 + eta^2)` with `coef = 2 delta h c_s`.
#[inline(always)]
fn diffusion_flux<L: Lanes>(coef: L::R, a: &Own<L>, pr: &Pair<L>, d_rho: L) -> L {
    flux_with_volume(coef, pr.m_b * a.rho * pr.inv.inv_rho_ab, pr, d_rho)
}

/// The same flux into b (`V_a = m_a / rho_a` = `m_b rho_b / (rho_a rho_b)`, the density
/// difference seen from b; `r_ba . grad_b W = r_ab . grad_a W`).
#[inline(always)]
fn diffusion_flux_back<L: Lanes>(coef: L::R, pr: &Pair<L>, d_rho: L) -> L {
    flux_with_volume(coef, pr.m_b * pr.rho_b * pr.inv.inv_rho_ab, pr, d_rho)
}

#[inline(always)]
fn flux_with_volume<L: Lanes>(coef: L::R, v: L, pr: &Pair<L>, d_rho: L) -> L {
    let zero = L::splat(L::R::ZERO);
    zero - L::splat(coef) * v * d_rho * pr.f * pr.r2 * pr.inv.inv_d2
}

/// Molteni & Colagrossi (2009, Comput. Phys. Commun. 180) density diffusion: `rho^H_ab = 0`,
/// the whole density difference diffuses (the hydrostatic gradient included, which a truncated
/// neighbourhood at the free surface does not cancel).
#[derive(Clone, Copy, Debug)]
pub struct MolteniDiffusion<R> {
    /// 2 delta h c_s \[m^2/s\].
    pub coef: R,
}

impl<R: Real> DiffusionTerm<R> for MolteniDiffusion<R> {
    const NAME: &'static str = "molteni";
    #[inline(always)]
    fn add<L: Lanes<R = R>>(&self, a: &Own<L>, pr: &Pair<L>, drho: &mut L) {
        *drho = *drho + diffusion_flux(self.coef, a, pr, pr.rho_b - a.rho);
    }
    #[inline(always)]
    fn add_back<L: Lanes<R = R>>(&self, a: &Own<L>, pr: &Pair<L>, drho: &mut L) {
        *drho = *drho + diffusion_flux_back(self.coef, pr, a.rho - pr.rho_b);
    }
}

/// Fourtakas et al. (2019, Comput. Fluids 190) density diffusion, as DualSPHysics uses it: the
/// hydrostatic part of the density difference is taken out,
/// `rho^H_ab = rho0 ((1 + rho0 g y_ab / B)^(1/7) - 1)` with `y_ab = y_a - y_b` (the hydrostatic
/// density of b less that of a), here to second order in `x = rho0 g y_ab / B`:
/// `rho0 (x/7 - 3 x^2/49)` (the next term is 13 x^2/49 of the first: below 3e-5 for
/// |y_ab| < 2h in the shipped scenes, where x < 0.01).
#[derive(Clone, Copy, Debug)]
pub struct FourtakasDiffusion<R> {
    /// 2 delta h c_s \[m^2/s\].
    pub coef: R,
    /// rho0 g / B \[1/m\].
    pub x_per_m: R,
    /// rho0 / 7 \[kg/m^3\].
    pub k1: R,
    /// 3 rho0 / 49 \[kg/m^3\].
    pub k2: R,
}

impl<R: Real> DiffusionTerm<R> for FourtakasDiffusion<R> {
    const NAME: &'static str = "fourtakas";
    #[inline(always)]
    fn add<L: Lanes<R = R>>(&self, a: &Own<L>, pr: &Pair<L>, drho: &mut L) {
        let x = L::splat(self.x_per_m) * pr.ry;
        let rho_h = x * (L::splat(self.k1) - L::splat(self.k2) * x);
        *drho = *drho + diffusion_flux(self.coef, a, pr, pr.rho_b - a.rho - rho_h);
    }
    #[inline(always)]
    fn add_back<L: Lanes<R = R>>(&self, a: &Own<L>, pr: &Pair<L>, drho: &mut L) {
        // y_ba = -y_ab.
        let x = L::splat(R::ZERO) - L::splat(self.x_per_m) * pr.ry;
        let rho_h = x * (L::splat(self.k1) - L::splat(self.k2) * x);
        *drho = *drho + diffusion_flux_back(self.coef, pr, a.rho - pr.rho_b - rho_h);
    }
}
