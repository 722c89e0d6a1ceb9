//! The fixed-point backend: [`Fx`], a saturating wrapper around `fixed::types::I32F32`, for
//! targets without an FPU. Integer arithmetic gives the same bits on every platform and build.
//!
//! Format: 32 integer bits and 32 fraction bits: range +-2.1e9, resolution 2.3e-10. The scenes'
//! values fit without rescaling: positions and velocities (metres, m/s) are far inside the
//! range, density ~1e3 and pressure ~1e4 Pa too; the largest constant is the kernel's gradient
//! coefficient 5 a_D / h^2 = 35/(4 pi h^4), 5.5e7 at h = 15 mm and 2.1e9 at h = 4.7 mm. So the
//! fixed backend needs h >= ~5 mm (dx >= ~3.5 mm at h/dx = 1.5); [`crate::Scene::new`] refuses
//! a scene whose constants the backend cannot hold to 0.1 %. The smallest constant in use,
//! the Morris regularisation 0.01 h^2 (2e-6 at h = 15 mm), has ~1e4 steps of resolution, and the
//! kinematic viscosity 1e-6 m^2/s about 4,300: the viscous term is the least accurate one.
//!
//! Overflow saturates instead of wrapping or panicking, and a saturated value counts as not
//! finite ([`crate::Arith::is_finite`]), so an overflow stops the run like a NaN would (exit 3).
//! Division by zero saturates too. `sqrt` is the crate's integer square root (a negative
//! argument gives 0).

use crate::real::{Arith, Real};
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use fixed::types::I32F32;

/// A saturating I32F32 fixed-point number.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
pub struct Fx(pub I32F32);

impl Add for Fx {
    type Output = Fx;
    #[inline]
    fn add(self, o: Fx) -> Fx {
        Fx(self.0.saturating_add(o.0))
    }
}
impl Sub for Fx {
    type Output = Fx;
    #[inline]
    fn sub(self, o: Fx) -> Fx {
        Fx(self.0.saturating_sub(o.0))
    }
}
impl Mul for Fx {
    type Output = Fx;
    #[inline]
    fn mul(self, o: Fx) -> Fx {
        Fx(self.0.saturating_mul(o.0))
    }
}
impl Div for Fx {
    type Output = Fx;
    #[inline]
    fn div(self, o: Fx) -> Fx {
        match self.0.checked_div(o.0) {
            Some(v) => Fx(v),
            None if (self.0 < I32F32::ZERO) != (o.0 < I32F32::ZERO) => Fx(I32F32::MIN),
            None => Fx(I32F32::MAX),
        }
    }
}
impl Neg for Fx {
    type Output = Fx;
    #[inline]
    fn neg(self) -> Fx {
        Fx(self.0.saturating_neg())
    }
}
impl AddAssign for Fx {
    #[inline]
    fn add_assign(&mut self, o: Fx) {
        *self = *self + o;
    }
}
impl SubAssign for Fx {
    #[inline]
    fn sub_assign(&mut self, o: Fx) {
        *self = *self - o;
    }
}

impl Arith for Fx {
    const ZERO: Self = Fx(I32F32::ZERO);
    const ONE: Self = Fx(I32F32::ONE);
    const BYTES: usize = 8;
    const NAME: &'static str = "fixed";
    // rho_a rho_b (rho_a + rho_b) ~ 2e9 is at the end of the I32F32 range.
    const ONE_DIVISION: bool = false;
    fn from_f64(v: f64) -> Self {
        if v.is_nan() {
            Fx(I32F32::MAX)
        } else {
            Fx(I32F32::saturating_from_num(v))
        }
    }
    fn to_f64(self) -> f64 {
        self.0.to_num::<f64>()
    }
    #[inline]
    fn sqrt(self) -> Self {
        Fx(self.0.checked_sqrt().unwrap_or(I32F32::ZERO))
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.0 != I32F32::MAX && self.0 != I32F32::MIN
    }
    fn write_le_bytes(self, out: &mut [u8]) {
        out[..8].copy_from_slice(&self.0.to_bits().to_le_bytes());
    }
    fn read_le_bytes(bytes: &[u8]) -> Self {
        let mut b = [0u8; 8];
        b.copy_from_slice(&bytes[..8]);
        Fx(I32F32::from_bits(i64::from_le_bytes(b)))
    }
}

/// No vector path: the pair loop runs on the scalar lanes.
impl Real for Fx {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturates_and_reports_overflow_as_not_finite() {
        let big = Fx::from_f64(2.0e9);
        assert!(!(big * big).is_finite());
        assert!(!(Fx::ONE / Fx::ZERO).is_finite());
        assert!(!(-Fx::ONE / Fx::ZERO).is_finite());
        assert!(!Fx::from_f64(f64::NAN).is_finite());
        assert!(Fx::from_f64(1.5).is_finite());
        assert_eq!(Fx::from_f64(-4.0).sqrt(), Fx::ZERO);
    }

    #[test]
    fn arithmetic_is_close_to_f64() {
        let (a, b) = (1.2345678, 0.000321);
        let (fa, fb) = (Fx::from_f64(a), Fx::from_f64(b));
        assert!(((fa * fb).to_f64() - a * b).abs() < 1e-9);
        // b carries a relative rounding of about 1e-6 (resolution 2.3e-10).
        assert!(((fa / fb).to_f64() - a / b).abs() < 1e-5 * (a / b));
        assert!((Fx::from_f64(2.0).sqrt().to_f64() - core::f64::consts::SQRT_2).abs() < 1e-9);
        let mut bytes = [0u8; 8];
        fa.write_le_bytes(&mut bytes);
        assert_eq!(Fx::read_le_bytes(&bytes), fa);
    }
}
