//! Pair terms of the neighbour loop, each a small function whose body reads like its formula.
//!
//! Continuity (SPEC 1.2) and the pressure gradient (SPEC 1.3) are always on. Viscosity and XSPH
//! are generic term types with a zero-sized "off" type, so a term that a scene leaves out is
//! absent from the machine code of the loop (see [`crate::forces`] for the dispatch).
//!
//! Notation: `a` is the particle whose rates are summed, `b` the neighbour,
//! `r_ab = r_a - r_b`, `u_ab = u_a - u_b`, `grad_a W_ab = F(r) r_ab` (see [`crate::wendland`]).

use crate::real::Real;
use crate::wendland::WendlandC2;

/// What the pair loop knows of particle `a`.
#[derive(Clone, Copy, Debug)]
pub struct Own<R> {
    /// Density \[kg/m^3\].
    pub rho: R,
    /// Pressure \[Pa\].
    pub p: R,
    /// Velocity \[m/s\].
    pub vx: R,
    /// Velocity \[m/s\].
    pub vy: R,
}

/// One interacting pair (a, b) with `r_ab < 2h`.
#[derive(Clone, Copy, Debug)]
pub struct Pair<R> {
    /// r_ab, x \[m\].
    pub rx: R,
    /// r_ab, y \[m\].
    pub ry: R,
    /// |r_ab|^2 \[m^2\].
    pub r2: R,
    /// q = |r_ab|/h.
    pub q: R,
    /// t = 1 - q/2.
    pub t: R,
    /// Gradient factor F \[1/m^4\]: grad_a W_ab = F r_ab.
    pub f: R,
    /// Mass of b \[kg/m\].
    pub m_b: R,
    /// Density of b \[kg/m^3\].
    pub rho_b: R,
    /// Pressure of b \[Pa\].
    pub p_b: R,
    /// u_ab, x \[m/s\].
    pub ux: R,
    /// u_ab, y \[m/s\].
    pub uy: R,
}

/// A viscous acceleration term added to du_a/dt.
pub trait ViscosityTerm<R: Real>: Copy + Send + Sync {
    /// Name in output headers.
    const NAME: &'static str;
    /// Adds this pair's contribution to `acc` \[m/s^2\].
    fn add(&self, a: &Own<R>, pr: &Pair<R>, acc: &mut (R, R));
}

/// No viscosity: adds nothing (and compiles to nothing).
#[derive(Clone, Copy, Debug)]
pub struct NoViscosity;

impl<R: Real> ViscosityTerm<R> for NoViscosity {
    const NAME: &'static str = "none";
    #[inline(always)]
    fn add(&self, _: &Own<R>, _: &Pair<R>, _: &mut (R, R)) {}
}

/// Morris, Fox & Zhu (1997) laminar viscosity, SPEC 1.3:
/// `visc_a = sum_b m_b (mu_a + mu_b) (r_ab . grad_a W_ab) / (rho_a rho_b (|r_ab|^2 + eta^2)) u_ab`
/// with `mu = rho nu`, so `(mu_a + mu_b)/(rho_a rho_b) = nu (rho_a + rho_b)/(rho_a rho_b)`.
#[derive(Clone, Copy, Debug)]
pub struct MorrisViscosity<R> {
    /// Kinematic viscosity nu \[m^2/s\].
    pub nu: R,
    /// eta^2 = 0.01 h^2 \[m^2\].
    pub eta2: R,
}

impl<R: Real> ViscosityTerm<R> for MorrisViscosity<R> {
    const NAME: &'static str = "laminar";
    #[inline(always)]
    fn add(&self, a: &Own<R>, pr: &Pair<R>, acc: &mut (R, R)) {
        let mu_term = self.nu * (a.rho + pr.rho_b) / (a.rho * pr.rho_b);
        let r_dot_grad = pr.f * pr.r2;
        let s = pr.m_b * mu_term * r_dot_grad / (pr.r2 + self.eta2);
        acc.0 += s * pr.ux;
        acc.1 += s * pr.uy;
    }
}

/// Monaghan's artificial viscosity (alpha form, no beta term), SPEC 1.3:
/// `Pi_ab = -alpha c_s h (u_ab . r_ab) / (rho_bar_ab (|r_ab|^2 + eta^2))` for approaching pairs
/// (`u_ab . r_ab < 0`), else 0; `visc_a = -sum_b m_b Pi_ab grad_a W_ab`.
#[derive(Clone, Copy, Debug)]
pub struct ArtificialViscosity<R> {
    /// alpha c_s h \[m^2/s\].
    pub alpha_c_h: R,
    /// eta^2 = 0.01 h^2 \[m^2\].
    pub eta2: R,
}

impl<R: Real> ViscosityTerm<R> for ArtificialViscosity<R> {
    const NAME: &'static str = "artificial";
    #[inline(always)]
    fn add(&self, a: &Own<R>, pr: &Pair<R>, acc: &mut (R, R)) {
        let ur = pr.ux * pr.rx + pr.uy * pr.ry;
        if ur < R::ZERO {
            let two = R::ONE + R::ONE;
            let rho_bar = (a.rho + pr.rho_b) / two;
            let pi_ab = -self.alpha_c_h * ur / (rho_bar * (pr.r2 + self.eta2));
            let s = pr.m_b * pi_ab * pr.f;
            acc.0 -= s * pr.rx;
            acc.1 -= s * pr.ry;
        }
    }
}

/// The XSPH velocity correction, SPEC 1.6:
/// `sum_b (m_b / rho_bar_ab) (u_b - u_a) W_ab` (the caller multiplies by eps).
pub trait XsphTerm<R: Real>: Copy + Send + Sync {
    /// Name in output headers.
    const NAME: &'static str;
    /// Adds this pair's contribution to `sum` \[m/s\].
    fn add(&self, k: &WendlandC2<R>, a: &Own<R>, pr: &Pair<R>, sum: &mut (R, R));
}

/// No XSPH.
#[derive(Clone, Copy, Debug)]
pub struct NoXsph;

impl<R: Real> XsphTerm<R> for NoXsph {
    const NAME: &'static str = "off";
    #[inline(always)]
    fn add(&self, _: &WendlandC2<R>, _: &Own<R>, _: &Pair<R>, _: &mut (R, R)) {}
}

/// XSPH on.
#[derive(Clone, Copy, Debug)]
pub struct Xsph;

impl<R: Real> XsphTerm<R> for Xsph {
    const NAME: &'static str = "xsph";
    #[inline(always)]
    fn add(&self, k: &WendlandC2<R>, a: &Own<R>, pr: &Pair<R>, sum: &mut (R, R)) {
        let two = R::ONE + R::ONE;
        let s = pr.m_b * two / (a.rho + pr.rho_b) * k.w_qt(pr.q, pr.t);
        // u_b - u_a = -u_ab
        sum.0 -= s * pr.ux;
        sum.1 -= s * pr.uy;
    }
}

/// Continuity, SPEC 1.2: `d rho_a/dt += m_b u_ab . grad_a W_ab`.
#[inline(always)]
pub fn continuity<R: Real>(pr: &Pair<R>) -> R {
    pr.m_b * pr.f * (pr.ux * pr.rx + pr.uy * pr.ry)
}

/// Pressure gradient, SPEC 1.3: `du_a/dt -= m_b (P_a + P_b)/(rho_a rho_b) grad_a W_ab`.
#[inline(always)]
pub fn pressure<R: Real>(a: &Own<R>, pr: &Pair<R>, acc: &mut (R, R)) {
    let s = pr.m_b * (a.p + pr.p_b) / (a.rho * pr.rho_b) * pr.f;
    acc.0 -= s * pr.rx;
    acc.1 -= s * pr.ry;
}
