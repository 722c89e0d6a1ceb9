//! The arithmetic every physics function is written against, apart from the vector paths.
//!
//! The physics uses only `+ - * /`, `sqrt`, comparisons and conversions, so that a type without
//! transcendental functions (a fixed-point number from the `fixed` crate, for targets without an
//! FPU) can implement [`Arith`] without touching the physics. Transcendental functions (the 1/7th
//! power of the hydrostatic start, π) are evaluated once in f64 with `libm` when a scene is
//! built, then converted with [`Arith::from_f64`].
//!
//! Bit reproducibility: `+ - * /` and `sqrt` are correctly rounded in IEEE 754, so they give the
//! same bits in debug, release and `-C target-cpu=native` builds on every platform. Nothing here
//! uses `mul_add`, `powi` or `powf`, whose results depend on the build and the C library.
//!
//! This module imports nothing of the kernel: the lane types ([`crate::simd`]) are written
//! against [`Arith`], and [`crate::real::Real`] adds to it the choice of lanes.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// The arithmetic of a real number type (implemented for `f64`, `f32` and [`crate::Fx`]).
pub trait Arith:
    Copy
    + Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Send
    + Sync
    + 'static
{
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
    /// Number of bytes written by [`Arith::write_le_bytes`].
    const BYTES: usize;
    /// Short name used in output headers (`f64`, `f32`, ...).
    const NAME: &'static str;
    /// The pair loop may form the product of a pair's denominators and divide once
    /// ([`crate::terms::Factors`]): true for floating point, false where the product would
    /// leave the type's range (fixed point).
    const ONE_DIVISION: bool = true;

    /// Converts from f64 (rounding to nearest). Used only when a scene is built.
    fn from_f64(v: f64) -> Self;
    /// Converts to f64 (for reports and output; exact for f32 and f64).
    fn to_f64(self) -> f64;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// `true` unless NaN or infinite.
    fn is_finite(self) -> bool;
    /// Writes the exact bits, little endian, into `out[..Self::BYTES]`.
    fn write_le_bytes(self, out: &mut [u8]);
    /// Reads back what [`Arith::write_le_bytes`] wrote.
    fn read_le_bytes(bytes: &[u8]) -> Self;

    /// The floor of a non-negative finite value as an index, `None` if negative, not finite or
    /// too large for `u32`.
    #[inline]
    fn to_index(self) -> Option<u32> {
        if !self.is_finite() || self < Self::ZERO {
            return None;
        }
        let v = self.to_f64();
        if v >= 4_294_967_295.0 {
            None
        } else {
            // Truncation of a non-negative value is its floor.
            Some(v as u32)
        }
    }

    /// The larger of two values (exact, so max-reductions are order independent).
    #[inline]
    fn max(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }
    /// The smaller of two values.
    #[inline]
    fn min(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// Absolute value.
    #[inline]
    fn abs(self) -> Self {
        if self < Self::ZERO {
            -self
        } else {
            self
        }
    }
    /// The value from a small integer.
    #[inline]
    fn from_u32(v: u32) -> Self {
        Self::from_f64(v as f64)
    }
}

/// Hardware square root on x86_64: `sqrtsd` is correctly rounded (IEEE 754), so it gives the
/// same bits as libm's software square root, several times faster (measured: a pair loop was
/// 1.7x slower with libm's software sqrt, 10x slower with its `arch` inline assembly under
/// `-C target-cpu=native`).
///
/// This is the kernel's one audited `unsafe` outside `simd.rs`: `_mm_sqrt_sd` requires SSE2,
/// and it is compiled only where the target enables SSE2 (every hosted x86_64 target does; a
/// soft-float target such as `x86_64-unknown-none` does not, and may run where the SSE
/// registers are not saved), so the call can never execute without it. Elsewhere libm's
/// software square root, correctly rounded too, gives the same bits. Miri interprets the
/// intrinsic.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[allow(unsafe_code)]
#[inline]
fn sqrt_f64(x: f64) -> f64 {
    use core::arch::x86_64::{_mm_cvtsd_f64, _mm_set_sd, _mm_sqrt_sd};
    // SAFETY: compiled only when the target enables SSE2 (the `cfg` above), so the whole
    // program already runs only on CPUs that have it; the intrinsic has no memory operands.
    unsafe {
        let v = _mm_set_sd(x);
        _mm_cvtsd_f64(_mm_sqrt_sd(v, v))
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
#[inline]
fn sqrt_f64(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Hardware single-precision square root on x86_64 with SSE (see [`sqrt_f64`] for the
/// argument; SSE2 implies SSE).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[allow(unsafe_code)]
#[inline]
fn sqrt_f32(x: f32) -> f32 {
    use core::arch::x86_64::{_mm_cvtss_f32, _mm_set_ss, _mm_sqrt_ss};
    // SAFETY: compiled only when the target enables SSE2, which implies SSE; no memory
    // operands.
    unsafe { _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(x))) }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
#[inline]
fn sqrt_f32(x: f32) -> f32 {
    libm::sqrtf(x)
}

impl Arith for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const BYTES: usize = 8;
    const NAME: &'static str = "f64";
    #[inline]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        sqrt_f64(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn write_le_bytes(self, out: &mut [u8]) {
        out[..8].copy_from_slice(&self.to_bits().to_le_bytes());
    }
    fn read_le_bytes(bytes: &[u8]) -> Self {
        let mut b = [0u8; 8];
        b.copy_from_slice(&bytes[..8]);
        f64::from_bits(u64::from_le_bytes(b))
    }
}

impl Arith for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const BYTES: usize = 4;
    const NAME: &'static str = "f32";
    #[inline]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn sqrt(self) -> Self {
        sqrt_f32(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    fn write_le_bytes(self, out: &mut [u8]) {
        out[..4].copy_from_slice(&self.to_bits().to_le_bytes());
    }
    fn read_le_bytes(bytes: &[u8]) -> Self {
        let mut b = [0u8; 4];
        b.copy_from_slice(&bytes[..4]);
        f32::from_bits(u32::from_le_bytes(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hardware_sqrt_matches_libm_bits() {
        let mut x = 1.0e-300_f64;
        while x < 1.0e300 {
            assert_eq!(
                Arith::sqrt(x).to_bits(),
                libm::sqrt(x).to_bits(),
                "x = {x:e}"
            );
            let y = x as f32;
            if y.is_finite() && y > 0.0 {
                assert_eq!(Arith::sqrt(y).to_bits(), libm::sqrtf(y).to_bits());
            }
            x *= 1.37;
        }
    }

    #[test]
    fn to_index_is_floor_and_rejects_bad_values() {
        assert_eq!(2.999_f64.to_index(), Some(2));
        assert_eq!(3.0_f64.to_index(), Some(3));
        assert_eq!((-0.1_f64).to_index(), None);
        assert_eq!(f64::NAN.to_index(), None);
        assert_eq!(f64::INFINITY.to_index(), None);
        assert_eq!(1e12_f64.to_index(), None);
    }
}
