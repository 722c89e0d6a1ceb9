//! From fuzzer integers to finite f64 in sensible ranges (plus exact special values), so that
//! the targets explore real edge cases instead of NaN noise.

/// `u` mapped linearly onto `[lo, hi]` (both ends reachable).
pub fn range(u: u32, lo: f64, hi: f64) -> f64 {
    let t = u as f64 / u32::MAX as f64;
    let v = lo + (hi - lo) * t;
    v.clamp(lo.min(hi), hi.max(lo))
}

/// `u` mapped log-uniformly onto `[lo, hi]` (`0 < lo < hi`).
pub fn log_range(u: u32, lo: f64, hi: f64) -> f64 {
    let t = u as f64 / u32::MAX as f64;
    (lo.ln() + (hi.ln() - lo.ln()) * t).exp().clamp(lo, hi)
}

/// `v` moved by `k` units in the last place (towards +inf for k > 0).
pub fn ulps(v: f64, k: i32) -> f64 {
    let mut v = v;
    if k > 0 {
        for _ in 0..k {
            v = v.next_up();
        }
    } else {
        for _ in 0..(-k) {
            v = v.next_down();
        }
    }
    v
}

/// A small signed ulp count in -4..=4 from a byte.
pub fn small_ulps(b: u8) -> i32 {
    (b % 9) as i32 - 4
}

/// One of the non-finite values (for the "must not panic" paths).
pub fn non_finite(b: u8) -> f64 {
    match b % 3 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        _ => f64::NEG_INFINITY,
    }
}

/// Picks `specials[i]` for small selector values, otherwise `fallback`.
pub fn special_or(sel: u8, specials: &[f64], fallback: f64) -> f64 {
    let i = sel as usize;
    if i < specials.len() {
        specials[i]
    } else {
        fallback
    }
}
