//! Prescribed motion of the bed plate, SPEC 3.2.
//!
//! The plate's vertical displacement d(t) \[m\] is a time series `(t_k, d_k)` with strictly
//! increasing times, interpolated linearly. The plate's velocity \[m/s\] is the slope of the
//! segment that contains t (`t_k <= t < t_{k+1}`), so position and velocity come from the same
//! series. Before the first point and after the last the plate is at rest at the end value.
//!
//! A plate moved by an embedding program instead (two-way coupling) is a [`PlateSegment`]: its
//! top at one time and its velocity, held over the next step. The table evaluates its own
//! segments with the same code ([`PlateMotion::segment`]), so a caller that gives the table's
//! segment gets the table's bits.

use crate::error::SceneError;
use crate::real::Real;
use heapless::Vec;

/// Most points a displacement series can hold (fixed capacity: no allocation).
pub const MAX_MOTION_POINTS: usize = 1024;

/// The plate's state at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateState<R> {
    /// Height of the plate's top above the bed \[m\].
    pub top: R,
    /// Vertical velocity of the plate \[m/s\].
    pub v: R,
}

/// One straight piece of the plate's path: the top `top0` \[m\] at time `t0` \[s\] and the
/// velocity `v` \[m/s\], so that `top(t) = top0 + v (t - t0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateSegment<R> {
    /// Time at which the top is `top0` \[s\].
    pub t0: R,
    /// Height of the plate's top above the bed at `t0` \[m\].
    pub top0: R,
    /// Vertical velocity \[m/s\].
    pub v: R,
}

impl<R: Real> PlateSegment<R> {
    /// Top and velocity at time `t` \[s\].
    pub fn state(&self, t: R) -> PlateState<R> {
        PlateState {
            top: self.top0 + self.v * (t - self.t0),
            v: self.v,
        }
    }
}

/// A piecewise-linear displacement series.
#[derive(Clone, Debug)]
pub struct PlateMotion<R> {
    t: Vec<R, MAX_MOTION_POINTS>,
    d: Vec<R, MAX_MOTION_POINTS>,
    /// Segment slopes, `(d_{k+1} - d_k) / (t_{k+1} - t_k)`, computed once.
    slope: Vec<R, MAX_MOTION_POINTS>,
}

impl<R: Real> PlateMotion<R> {
    /// Builds the series from `(t [s], displacement [m])` points: at least two, times strictly
    /// increasing, every value finite.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, SceneError> {
        let err = |expected| SceneError {
            key: "plate.motion",
            expected,
        };
        if points.len() < 2 {
            return Err(err("at least two (t, displacement) points"));
        }
        if points.len() > MAX_MOTION_POINTS {
            return Err(err("at most 1024 points"));
        }
        let mut m = PlateMotion {
            t: Vec::new(),
            d: Vec::new(),
            slope: Vec::new(),
        };
        for (k, &(t, d)) in points.iter().enumerate() {
            if !t.is_finite() || !d.is_finite() {
                return Err(err("finite times and displacements"));
            }
            if k > 0 {
                let (t0, d0) = points[k - 1];
                if t <= t0 {
                    return Err(err("strictly increasing times"));
                }
                let _ = m.slope.push(R::from_f64((d - d0) / (t - t0)));
            }
            let _ = m.t.push(R::from_f64(t));
            let _ = m.d.push(R::from_f64(d));
        }
        Ok(m)
    }

    /// A plate that never moves, at displacement zero.
    pub fn at_rest() -> Self {
        let mut m = PlateMotion {
            t: Vec::new(),
            d: Vec::new(),
            slope: Vec::new(),
        };
        let _ = m.t.push(R::ZERO);
        let _ = m.d.push(R::ZERO);
        m
    }

    /// Largest displacement in the series \[m\].
    pub fn max_displacement(&self) -> R {
        self.d.iter().fold(R::ZERO, |a, &b| a.max(b))
    }

    /// Smallest displacement in the series \[m\].
    pub fn min_displacement(&self) -> R {
        self.d.iter().fold(self.d[0], |a, &b| a.min(b))
    }

    /// Top and velocity at time `t` \[s\].
    pub fn state(&self, t: R) -> PlateState<R> {
        self.segment(t).state(t)
    }

    /// The segment that contains `t` \[s\] (`t_k <= t < t_{k+1}`): `(t_k, d_k, slope_k)`;
    /// before the first point and from the last on, the plate at rest at the end value.
    pub fn segment(&self, t: R) -> PlateSegment<R> {
        let n = self.t.len();
        let rest = |k: usize| PlateSegment {
            t0: self.t[k],
            top0: self.d[k],
            v: R::ZERO,
        };
        if n < 2 || t < self.t[0] {
            return rest(0);
        }
        if t >= self.t[n - 1] {
            return rest(n - 1);
        }
        // Binary search for the segment k with t_k <= t < t_{k+1}.
        let (mut lo, mut hi) = (0usize, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.t[mid] <= t {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        PlateSegment {
            t0: self.t[lo],
            top0: self.d[lo],
            v: self.slope[lo],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_rests_outside() {
        let m = PlateMotion::<f64>::new(&[(1.0, 0.0), (2.0, 0.1), (3.0, 0.1)]).unwrap();
        assert_eq!(m.state(0.5), PlateState { top: 0.0, v: 0.0 });
        let s = m.state(1.5);
        assert!((s.top - 0.05).abs() < 1e-15 && (s.v - 0.1).abs() < 1e-15);
        assert_eq!(m.state(2.5).v, 0.0);
        assert_eq!(m.state(9.0), PlateState { top: 0.1, v: 0.0 });
    }

    #[test]
    fn every_segment_by_hand() {
        // Six points, five segments of different slopes (0.02, 0.04, 0, 0.06, -0.04 m/s).
        let pts = [
            (1.0, 0.0),
            (1.5, 0.01),
            (2.0, 0.03),
            (2.5, 0.03),
            (3.0, 0.06),
            (4.0, 0.02),
        ];
        let m = PlateMotion::<f64>::new(&pts).unwrap();
        // (t, top, v): a knot t_k belongs to the segment that starts there; before the first
        // and from the last point on, the plate rests at the end values.
        let table = [
            (0.5, 0.0, 0.0),
            (1.0, 0.0, 0.02),
            (1.25, 0.005, 0.02),
            (1.5, 0.01, 0.04),
            (1.75, 0.02, 0.04),
            (2.0, 0.03, 0.0),
            (2.25, 0.03, 0.0),
            (2.5, 0.03, 0.06),
            (2.75, 0.045, 0.06),
            (3.0, 0.06, -0.04),
            (3.5, 0.04, -0.04),
            (3.99, 0.0204, -0.04),
            (4.0, 0.02, 0.0),
            (7.0, 0.02, 0.0),
        ];
        for (t, top, v) in table {
            let s = m.state(t);
            assert!(
                (s.top - top).abs() <= 1e-15 && (s.v - v).abs() <= 1e-14,
                "t = {t}: {s:?}, expected top {top}, v {v}"
            );
        }
        assert_eq!(m.max_displacement(), 0.06);
        assert_eq!(m.min_displacement(), 0.0);
        // Extremes that are not at the ends, and a minimum above zero.
        let m = PlateMotion::<f64>::new(&[(0.0, 0.01), (1.0, -0.02), (2.0, 0.05), (3.0, 0.03)])
            .unwrap();
        assert_eq!((m.max_displacement(), m.min_displacement()), (0.05, -0.02));
        let m = PlateMotion::<f64>::new(&[(0.0, 0.02), (1.0, 0.05), (2.0, 0.04)]).unwrap();
        assert_eq!((m.max_displacement(), m.min_displacement()), (0.05, 0.02));
    }

    #[test]
    fn a_two_point_series_is_one_ramp() {
        let m = PlateMotion::<f64>::new(&[(1.0, 0.0), (2.0, 0.1)]).unwrap();
        let s = m.state(1.5);
        assert!(
            (s.top - 0.05).abs() < 1e-15 && (s.v - 0.1).abs() < 1e-15,
            "{s:?}"
        );
        assert_eq!(m.state(2.0), PlateState { top: 0.1, v: 0.0 });
    }

    #[test]
    fn a_plate_at_rest_stays_at_zero() {
        let m = PlateMotion::<f64>::at_rest();
        for t in [-1.0, 0.0, 0.5, 1e9] {
            assert_eq!(m.state(t), PlateState { top: 0.0, v: 0.0 });
        }
        assert_eq!((m.max_displacement(), m.min_displacement()), (0.0, 0.0));
    }

    #[test]
    fn rejects_bad_series() {
        assert!(PlateMotion::<f64>::new(&[(0.0, 0.0)]).is_err());
        assert!(PlateMotion::<f64>::new(&[(0.0, 0.0), (0.0, 1.0)]).is_err());
        assert!(PlateMotion::<f64>::new(&[(0.0, 0.0), (1.0, f64::NAN)]).is_err());
        assert!(PlateMotion::<f64>::new(&[(f64::INFINITY, 0.0), (1.0, 0.0)]).is_err());
        assert!(PlateMotion::<f64>::new(&[(0.0, 0.0), (1.0, 0.0), (0.5, 0.0)]).is_err());
        let mut long = [(0.0, 0.0); MAX_MOTION_POINTS + 1];
        for (k, p) in long.iter_mut().enumerate() {
            p.0 = k as f64;
        }
        assert!(PlateMotion::<f64>::new(&long).is_err());
        assert!(PlateMotion::<f64>::new(&long[..MAX_MOTION_POINTS]).is_ok());
    }
}
