//! Time series: linear interpolation between samples, under a rule each caller names.

/// Which formula [`interpolate`] evaluates between the samples around `x`. The two round
/// differently and treat repeated times and non-finite values differently; each caller keeps
/// the one its published numbers were made with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lerp {
    /// `v0 + w (v1 - v0)`, `w = (x - t0) / (t1 - t0)`, between the last sample before `x` and
    /// the first at or after it; at a sample time its value (the first of repeated times);
    /// `None` for a result that is not finite (next to a non-finite value). The dam-break
    /// fronts against the reference data.
    Weight,
    /// `v0 + (v1 - v0) (x - t0) / (t1 - t0)`, between the last sample at or before `x` and the
    /// next; at the last time the last value (the last of repeated times); non-finite values
    /// pass through. Gauge series against a reference series.
    Slope,
}

/// `v` at `x` by linear interpolation of the series `(t, v)` (`t` increasing, the shorter of
/// the two decides the length), by `rule`; `None` outside `[t_first, t_last]`.
pub fn interpolate(t: &[f64], v: &[f64], x: f64, rule: Lerp) -> Option<f64> {
    let n = t.len().min(v.len());
    if n == 0 || !(x >= t[0] && x <= t[n - 1]) {
        return None;
    }
    let (t, v) = (&t[..n], &v[..n]);
    match rule {
        Lerp::Weight => {
            let k = t.partition_point(|&s| s < x);
            let r = if k == 0 || t[k] == x {
                v[k]
            } else {
                let w = (x - t[k - 1]) / (t[k] - t[k - 1]);
                v[k - 1] + w * (v[k] - v[k - 1])
            };
            r.is_finite().then_some(r)
        }
        Lerp::Slope => {
            // x >= t[0], so k >= 1.
            let k = t.partition_point(|&s| s <= x);
            if k == n {
                return Some(v[n - 1]);
            }
            let (t0, t1) = (t[k - 1], t[k]);
            Some(v[k - 1] + (v[k] - v[k - 1]) * (x - t0) / (t1 - t0))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rules_agree_inside_and_differ_where_documented() {
        let t = [0.0, 1.0, 2.0];
        let v = [0.0, 10.0, 30.0];
        for rule in [Lerp::Weight, Lerp::Slope] {
            assert_eq!(interpolate(&t, &v, 0.5, rule), Some(5.0));
            assert_eq!(interpolate(&t, &v, 2.0, rule), Some(30.0));
            assert_eq!(interpolate(&t, &v, 0.0, rule), Some(0.0));
            assert_eq!(interpolate(&t, &v, 2.5, rule), None);
            assert_eq!(interpolate(&t, &v, -0.1, rule), None);
            assert_eq!(interpolate(&[], &[], 0.0, rule), None);
        }
        // Repeated times: the first sample's value, or the last one's.
        let (t, v) = ([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 5.0, 5.0]);
        assert_eq!(interpolate(&t, &v, 1.0, Lerp::Weight), Some(1.0));
        assert_eq!(interpolate(&t, &v, 1.0, Lerp::Slope), Some(5.0));
        // Next to a non-finite value.
        let v = [0.0, f64::NAN, 1.0];
        assert_eq!(interpolate(&[0.0, 1.0, 2.0], &v, 0.5, Lerp::Weight), None);
        assert!(interpolate(&[0.0, 1.0, 2.0], &v, 0.5, Lerp::Slope).is_some_and(f64::is_nan));
    }
}
