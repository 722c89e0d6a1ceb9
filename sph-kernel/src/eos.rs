//! Tait equation of state, SPEC 1.4 (paper eqs. P6, P7).
//!
//! ```text
//! P = B ((rho/rho0)^gamma - 1),   B = c_s^2 rho0 / gamma,   gamma = 7
//! rho(y) = rho0 (1 + gamma g (H - y) / c_s^2)^(1/gamma)        (hydrostatic start)
//! ```
//! gamma = 7 is an integer, so the power is computed by multiplications in a fixed order
//! (`s2 = s*s; s4 = s2*s2; s7 = s4*s2*s`). The inverse (a density from a pressure) is needed for
//! ghost particles with the hydrostatic correction (SPEC 2.1); it is computed by two Newton steps
//! from a nearby density, with `+ - * /` only, so that every numeric backend can run it.
//! Units: rho in kg/m^3, P in Pa, c_s in m/s.

use crate::real::Real;

/// The Tait equation of state with gamma = 7.
#[derive(Clone, Copy, Debug)]
pub struct Tait<R> {
    /// Reference density rho0 \[kg/m^3\].
    pub rho0: R,
    /// Numerical speed of sound c_s \[m/s\].
    pub c_s: R,
    /// Stiffness B = c_s^2 rho0 / 7 \[Pa\].
    pub b: R,
    inv_rho0: R,
    inv_b: R,
}

/// The adiabatic exponent of water in the Tait equation.
pub const GAMMA: u32 = 7;

impl<R: Real> Tait<R> {
    /// The equation of state for `rho0` \[kg/m^3\] and `c_s` \[m/s\].
    pub fn new(rho0: f64, c_s: f64) -> Self {
        let b = c_s * c_s * rho0 / GAMMA as f64;
        Tait {
            rho0: R::from_f64(rho0),
            c_s: R::from_f64(c_s),
            b: R::from_f64(b),
            inv_rho0: R::from_f64(1.0 / rho0),
            inv_b: R::from_f64(1.0 / b),
        }
    }

    /// `(rho/rho0)^7` by multiplications.
    #[inline]
    fn ratio7(s: R) -> R {
        let s2 = s * s;
        let s4 = s2 * s2;
        s4 * s2 * s
    }

    /// Pressure P \[Pa\] from density rho \[kg/m^3\].
    #[inline]
    pub fn pressure(&self, rho: R) -> R {
        self.b * (Self::ratio7(rho * self.inv_rho0) - R::ONE)
    }

    /// Density whose pressure is `p`, found by two Newton steps on `s^7 = 1 + p/B` starting
    /// from `rho_near` (a density within a few percent of the answer: the relative error after
    /// two steps is about the fourth power of the starting one).
    #[inline]
    pub fn density_near(&self, p: R, rho_near: R) -> R {
        let target = R::ONE + p * self.inv_b;
        let seven = R::from_u32(GAMMA);
        let mut s = rho_near * self.inv_rho0;
        for _ in 0..2 {
            let s2 = s * s;
            let s6 = s2 * s2 * s2;
            s = s - (s6 * s - target) / (seven * s6);
        }
        s * self.rho0
    }

    /// Hydrostatic start (consistent form of P7): the density at depth `depth` = H - y \[m\]
    /// under gravity `g` \[m/s^2\], evaluated in f64 with libm (once, when a scene is built).
    pub fn hydrostatic_density(rho0: f64, c_s: f64, g: f64, depth: f64) -> f64 {
        rho0 * libm::pow(
            1.0 + GAMMA as f64 * g * depth / (c_s * c_s),
            1.0 / GAMMA as f64,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydrostatic_start_gives_hydrostatic_pressure() {
        let (rho0, g, h) = (1000.0, 9.81, 0.3);
        let c_s = 10.0 * libm::sqrt(g * h);
        let eos = Tait::<f64>::new(rho0, c_s);
        for k in 0..=30 {
            let y = h * k as f64 / 30.0;
            let rho = Tait::<f64>::hydrostatic_density(rho0, c_s, g, h - y);
            let p = eos.pressure(rho);
            let exact = rho0 * g * (h - y);
            // Rounding: B ~ 4e4 Pa times a few ulps of (rho/rho0)^7.
            assert!((p - exact).abs() < 1e-9 * eos.b, "y {y}: {p} vs {exact}");
        }
    }

    #[test]
    fn density_near_inverts_pressure() {
        let eos = Tait::<f64>::new(1000.0, 17.2);
        for rho in [990.0, 1000.0, 1003.7, 1009.7, 1030.0] {
            let p = eos.pressure(rho);
            let back = eos.density_near(p + 50.0, rho);
            assert!((eos.pressure(back) - (p + 50.0)).abs() < 1e-8, "{rho}");
        }
    }

    #[test]
    fn pressure_is_zero_at_rho0() {
        let eos = Tait::<f32>::new(1000.0, 17.2);
        assert_eq!(eos.pressure(1000.0), 0.0);
    }
}
