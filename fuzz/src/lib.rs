//! Shared pieces of the fuzz targets: turning fuzzer bytes into values in sensible ranges, and
//! the invariant checks themselves (so that a reproduction in `regressions/` calls the very
//! same check as the target that found it).
//!
//! Every check returns `Err(String)` describing the violated invariant; the fuzz targets turn
//! that into a panic (which libFuzzer reports as a crash).

#![allow(clippy::too_many_arguments)]

pub mod case;
pub mod checkpoint;
pub mod ghosts;
pub mod grid;
pub mod num;
pub mod step;

/// `Err(format!(...))` unless `cond`.
#[macro_export]
macro_rules! ensure {
    ($cond:expr, $($arg:tt)*) => {
        if !$cond {
            return Err(format!($($arg)*));
        }
    };
}
