//! Wendland C2 ("quintic") kernel in 2D, SPEC 1.1 (paper eq. P2).
//!
//! ```text
//! q = r/h,  W(r,h) = a_D (1 - q/2)^4 (2q + 1)  for 0 <= q <= 2, else 0,   a_D = 7 / (4 pi h^2)
//! dW/dr = -(5 a_D / h) q (1 - q/2)^3
//! grad_a W_ab = (dW/dr) (r_a - r_b) / |r_a - r_b|
//! ```
//! The gradient is computed as `F(r) (r_a - r_b)` with `F = (dW/dr)/r = -(5 a_D/h^2)(1 - q/2)^3`,
//! which needs no division by `r` and is therefore finite (and the gradient zero) at `r = 0`.
//! Support radius `2h`; units: `h` in m, `W` in 1/m^2, `F` in 1/m^4.

use crate::arith::Arith;
use crate::simd::{Lanes, One};

/// The Wendland C2 kernel for one smoothing length, with its constants precomputed.
#[derive(Clone, Copy, Debug)]
pub struct WendlandC2<R> {
    /// Smoothing length h \[m\].
    pub h: R,
    /// Support radius squared, (2h)^2 \[m^2\]: pairs with `r^2 >= support2` do not interact.
    pub support2: R,
    inv_h: R,
    /// Normalisation a_D = 7/(4 pi h^2) \[1/m^2\].
    a_d: R,
    /// -5 a_D / h^2 \[1/m^4\].
    grad_coef: R,
    /// The regularisation of the pair denominators `|r_ab|^2 + eta^2`, `eta^2 = 0.01 h^2`
    /// \[m^2\] (SPEC 1.3).
    pub eta2: R,
}

impl<R: Arith> WendlandC2<R> {
    /// The kernel for smoothing length `h` (> 0). π and the constants are evaluated in f64.
    pub fn new(h: f64) -> Self {
        let a_d = 7.0 / (4.0 * core::f64::consts::PI * h * h);
        WendlandC2 {
            h: R::from_f64(h),
            support2: R::from_f64(4.0 * h * h),
            inv_h: R::from_f64(1.0 / h),
            a_d: R::from_f64(a_d),
            grad_coef: R::from_f64(-5.0 * a_d / (h * h)),
            eta2: R::from_f64(0.01 * h * h),
        }
    }

    /// `1/h` \[1/m\].
    #[inline(always)]
    pub fn inv_h(&self) -> R {
        self.inv_h
    }

    /// `t = 1 - q/2` and `F` on lanes ([`WendlandC2::t_and_f`] is its one-lane case).
    #[inline(always)]
    pub fn t_and_f_lanes<L: Lanes<R = R>>(&self, q: L) -> (L, L) {
        let t = L::splat(R::ONE) - q * L::splat(R::from_f64(0.5));
        (t, L::splat(self.grad_coef) * (t * t * t))
    }

    /// `W` from `q` and `t` on lanes ([`WendlandC2::w_qt`] is its one-lane case).
    #[inline(always)]
    pub fn w_qt_lanes<L: Lanes<R = R>>(&self, q: L, t: L) -> L {
        let t2 = t * t;
        L::splat(self.a_d) * (t2 * t2) * (q + q + L::splat(R::ONE))
    }

    /// `W` at distance `r` (for `r >= 2h` it is zero).
    #[inline]
    pub fn w(&self, r: R) -> R {
        let q = r * self.inv_h;
        let two = R::ONE + R::ONE;
        if q >= two {
            return R::ZERO;
        }
        let t = R::ONE - q / two;
        let t2 = t * t;
        self.a_d * (t2 * t2) * (two * q + R::ONE)
    }

    /// `W` and the gradient factor `F = (dW/dr)/r` at distance `r < 2h` (caller checks the support).
    #[inline]
    pub fn w_and_f(&self, r: R) -> (R, R) {
        let q = r * self.inv_h;
        let two = R::ONE + R::ONE;
        let t = R::ONE - q / two;
        let t3 = t * t * t;
        (
            self.a_d * (t3 * t) * (two * q + R::ONE),
            self.grad_coef * t3,
        )
    }

    /// `W` from `q = r/h` and `t = 1 - q/2` already computed for the gradient.
    #[inline]
    pub fn w_qt(&self, q: R, t: R) -> R {
        self.w_qt_lanes(One(q), One(t)).0
    }

    /// `q = r/h`.
    #[inline]
    pub fn q(&self, r: R) -> R {
        r * self.inv_h
    }

    /// `t = 1 - q/2` and the gradient factor `F = -(5 a_D/h^2) t^3` for `q < 2`.
    #[inline]
    pub fn t_and_f(&self, q: R) -> (R, R) {
        let (t, f) = self.t_and_f_lanes(One(q));
        (t.0, f.0)
    }

    /// The gradient factor `F = (dW/dr)/r` at distance `r < 2h`.
    #[inline]
    pub fn f(&self, r: R) -> R {
        let two = R::ONE + R::ONE;
        let t = R::ONE - r * self.inv_h / two;
        self.grad_coef * (t * t * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sums of m/rho W and of m/rho grad W over a square lattice around a point.
    fn lattice_moments(h_over_dx: f64, offset: (f64, f64)) -> (f64, f64, f64) {
        let dx = 0.01;
        let k = WendlandC2::<f64>::new(h_over_dx * dx);
        let (mut s0, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for i in -10..=10 {
            for j in -10..=10 {
                let rx = offset.0 - i as f64 * dx;
                let ry = offset.1 - j as f64 * dx;
                let r = (rx * rx + ry * ry).sqrt();
                if r < 2.0 * k.h {
                    let (w, f) = k.w_and_f(r);
                    s0 += dx * dx * w;
                    gx += dx * dx * f * rx;
                    gy += dx * dx * f * ry;
                }
            }
        }
        (s0, gx, gy)
    }

    #[test]
    fn normalised_on_a_lattice() {
        for hdx in [1.3, 1.5, 2.0] {
            let (s0, _, _) = lattice_moments(hdx, (0.0, 0.0));
            // The lattice sum of Wendland C2 is within about 1% of 1 at h/dx = 1.3.
            assert!((s0 - 1.0).abs() < 1.5e-2, "h/dx {hdx}: sum W dV = {s0}");
        }
    }

    #[test]
    fn zero_first_moment_of_the_gradient_on_a_lattice() {
        // On a symmetric lattice the gradient sum vanishes to rounding.
        let (_, gx, gy) = lattice_moments(1.3, (0.0, 0.0));
        assert!(gx.abs() < 1e-10 && gy.abs() < 1e-10, "{gx} {gy}");
    }

    #[test]
    fn integral_of_w_is_one() {
        // Radial quadrature of 2 pi r W(r) dr over [0, 2h].
        let k = WendlandC2::<f64>::new(0.013);
        let n = 100_000;
        let dr = 2.0 * k.h / n as f64;
        let s: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                2.0 * core::f64::consts::PI * r * k.w(r) * dr
            })
            .sum();
        assert!((s - 1.0).abs() < 1e-8, "{s}");
    }

    #[test]
    fn gradient_is_antisymmetric_and_matches_dw_dr() {
        let k = WendlandC2::<f64>::new(0.013);
        let (ax, ay, bx, by) = (0.1, 0.2, 0.1093, 0.2121);
        // grad_a W_ab and grad_b W_ba, each from its own pair's geometry, through the loop's
        // path (q, then t and F): equal and opposite.
        let grad = |(xa, ya): (f64, f64), (xb, yb): (f64, f64)| {
            let (rx, ry) = (xa - xb, ya - yb);
            let (_, f) = k.t_and_f(k.q((rx * rx + ry * ry).sqrt()));
            (f * rx, f * ry)
        };
        let (gab, gba) = (grad((ax, ay), (bx, by)), grad((bx, by), (ax, ay)));
        assert_eq!((gab.0, gab.1), (-gba.0, -gba.1));
        // grad_a W_ab is the gradient of W(|r_a - r_b|) with respect to r_a: central
        // differences in x and in y.
        let w_at = |xa: f64, ya: f64| k.w(((xa - bx) * (xa - bx) + (ya - by) * (ya - by)).sqrt());
        let e = 1e-7;
        let fdx = (w_at(ax + e, ay) - w_at(ax - e, ay)) / (2.0 * e);
        let fdy = (w_at(ax, ay + e) - w_at(ax, ay - e)) / (2.0 * e);
        assert!((gab.0 - fdx).abs() < 1e-5 * fdx.abs(), "{} {fdx}", gab.0);
        assert!((gab.1 - fdy).abs() < 1e-5 * fdy.abs(), "{} {fdy}", gab.1);
        // F r is dW/dr: compare with a central difference.
        let (rx, ry) = (ax - bx, ay - by);
        let r: f64 = (rx * rx + ry * ry).sqrt();
        let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
        assert!(
            (k.f(r) * r - fd).abs() < 1e-5 * fd.abs(),
            "{} {fd}",
            k.f(r) * r
        );
        assert!(k.w(2.0 * k.h) < 1e-30 && k.f(2.0 * k.h).abs() < 1e-30);
        assert_eq!(k.w(3.0 * k.h), 0.0);
    }
}
