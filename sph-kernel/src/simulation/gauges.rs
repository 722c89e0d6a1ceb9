//! Step 3: the gauges' free-surface heights, when a sample is due.

use super::{GaugeSample, Simulation};
use crate::boundary::Walls;
use crate::real::Real;
use heapless::Vec;

impl<'a, R: Real> Simulation<'a, R> {
    /// Step 3: samples the gauges when `t` has reached the next sample time
    /// (`k * interval`, k = 0, 1, ...). Uses the grid of the state at `t`.
    pub(super) fn sample_gauges(&mut self, walls: &Walls<R>) -> bool {
        self.sample = None;
        if self.scene.gauges.is_empty() {
            return false;
        }
        let (interval, t) = (self.scene.gauge_interval, self.t);
        let beyond = |k: u64| interval * R::from_f64(k as f64) > t;
        if beyond(self.next_sample) {
            return false; // not due yet
        }
        // The next sample is the first k with `interval * k > t`. That test is monotone in k,
        // so bisection finds the same k as counting up one interval at a time, in at most 64
        // tests however far behind the schedule is (a restored checkpoint can put t anywhere).
        let (mut lo, mut hi) = (self.next_sample, u64::MAX);
        if beyond(hi) {
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if beyond(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
        }
        self.next_sample = hi;
        let sample = self.measure_gauges(walls);
        self.sample = Some(sample);
        true
    }

    pub(super) fn measure_gauges(&self, walls: &Walls<R>) -> GaugeSample<R> {
        let nb = self.neighbourhood();
        let mut y = Vec::new();
        for &x in &self.scene.gauges {
            let _ = y.push(self.gauge_height(&nb, walls, x));
        }
        GaugeSample { t: self.t, y }
    }
}
