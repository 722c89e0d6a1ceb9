//! The numeric type every physics function is written against: [`Arith`]'s arithmetic and
//! the lanes the pair loop runs on for the type.
//!
//! The arithmetic lives in [`crate::arith`], which imports nothing of the kernel, so that the
//! lane types of [`crate::simd`] can be written against it; this module joins the two.

pub use crate::arith::Arith;
use crate::simd::{Checked, OnLanes, One};

/// A real number type for the SPH kernel (implemented for `f64`, `f32` and [`crate::Fx`]).
pub trait Real: Arith {
    /// Runs `op` on the lanes of `path` for this type (the scalar lanes where the type has
    /// no vector path).
    #[inline]
    fn on_lanes<Op: OnLanes<Self>>(_path: Checked, op: Op) -> Op::Output {
        op.go::<One<Self>>()
    }
}

impl Real for f64 {
    #[inline]
    fn on_lanes<Op: OnLanes<f64>>(path: Checked, op: Op) -> Op::Output {
        crate::simd::run_f64(path, op)
    }
}

impl Real for f32 {
    #[inline]
    fn on_lanes<Op: OnLanes<f32>>(path: Checked, op: Op) -> Op::Output {
        crate::simd::run_f32(path, op)
    }
}
