//! Figures of merit computed from a run: hydrostatic errors, gauge amplitudes and wave speeds.
//!
//! Definitions (they are what `summary.csv` reports):
//! - `pressure_rms_error_rel`: RMS over fluid particles of `P - rho0 g (D - y)`, divided by
//!   `rho0 g D` (the incompressible reference).
//! - `pressure_rms_error_rel_wc`: the same against the weakly compressible equilibrium of the
//!   same mass under the Tait equation (docs/refdata/README.md section 3): the bed pressure is the
//!   weight of the column, `g M`, and `dP/dy = -rho(P) g` integrates in closed form to
//!   `(1 + P/B)^(6/7) = (1 + gM/B)^(6/7) - 6 g rho0 y / (7 B)`.
//! - Crest: the largest eta of a gauge series; its time is refined by the parabola through the
//!   largest sample and its two neighbours.
//! - Zero down-crossing: the first time after the crest at which eta goes from > 0 to <= 0,
//!   linearly interpolated between the two samples.
//! - `wave_speed_peaks = 0.4 m / (t_crest(WG8) - t_crest(WG4))`, and likewise from the zero
//!   down-crossings; `phase_speed_wg4 = sqrt(g (D + A4))` (Truong 2012, SPEC 3.5).
//! - Gauge RMS difference against a reference run (`gauge_rms_vs_finest` of `sph sweep`):
//!   `sqrt(mean over gauges g and sample times t of (eta_g(t) - eta_ref_g(t))^2)` over the
//!   run's sample times inside the reference's time range, with the reference series
//!   interpolated linearly at each (two runs at different dx sample at slightly different
//!   times: a sample is taken by the first step at or after each multiple of the interval).

/// Closed-form weakly compressible equilibrium pressure \[Pa\] at height y \[m\] above the bed of
/// a column of mass `mass` per unit area \[kg/m^2\], Tait stiffness `b` \[Pa\], `rho0`, `g`.
pub fn wc_equilibrium_pressure(y: f64, mass: f64, b: f64, rho0: f64, g: f64) -> f64 {
    let e = 6.0 / 7.0;
    let s = (1.0 + g * mass / b).powf(e) - 6.0 * g * rho0 * y / (7.0 * b);
    if s <= 0.0 {
        return 0.0;
    }
    b * (s.powf(1.0 / e) - 1.0)
}

/// RMS of `(p_i - reference(y_i)) / scale`.
pub fn rms_rel(y: &[f64], p: &[f64], reference: impl Fn(f64) -> f64, scale: f64) -> f64 {
    if y.is_empty() {
        return 0.0;
    }
    let s: f64 = y
        .iter()
        .zip(p)
        .map(|(&y, &p)| ((p - reference(y)) / scale).powi(2))
        .sum();
    (s / y.len() as f64).sqrt()
}

/// Crest of a series: (time \[s\], height) with parabolic refinement of the time, or `None`
/// for an empty series.
pub fn crest(t: &[f64], eta: &[f64]) -> Option<(f64, f64)> {
    let (k, &a) = eta
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if k == 0 || k + 1 >= eta.len() {
        return Some((t[k], a));
    }
    let (ym, y0, yp) = (eta[k - 1], eta[k], eta[k + 1]);
    let den = ym - 2.0 * y0 + yp;
    let dt = 0.5 * (t[k + 1] - t[k - 1]);
    let shift = if den < 0.0 {
        0.5 * (ym - yp) / den
    } else {
        0.0
    };
    Some((t[k] + shift.clamp(-1.0, 1.0) * dt, a))
}

/// The first zero down-crossing after `t_after` \[s\], linearly interpolated.
pub fn zero_down_crossing(t: &[f64], eta: &[f64], t_after: f64) -> Option<f64> {
    for k in 1..eta.len() {
        if t[k - 1] < t_after {
            continue;
        }
        let (a, b) = (eta[k - 1], eta[k]);
        if a > 0.0 && b <= 0.0 {
            return Some(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b));
        }
    }
    None
}

/// Linear interpolation of the series `(t, v)` (times increasing) at `x`, `None` outside
/// `[t[0], t[last]]`. Exact at the sample times.
pub fn interpolate(t: &[f64], v: &[f64], x: f64) -> Option<f64> {
    let last = t.len().checked_sub(1)?;
    if !(x >= t[0] && x <= t[last]) {
        return None;
    }
    let k = t.partition_point(|&ti| ti <= x);
    if k == 0 || k > last {
        return Some(v[k.min(last)]);
    }
    let (t0, t1) = (t[k - 1], t[k]);
    Some(v[k - 1] + (v[k] - v[k - 1]) * (x - t0) / (t1 - t0))
}

/// RMS over all gauges and the sample times of `t` inside the reference's time range of
/// `eta - eta_ref` (the reference interpolated linearly at those times). `eta[g]` is gauge g's
/// series. `None` when the gauge counts differ or no sample time is common.
pub fn gauge_rms_difference(
    t: &[f64],
    eta: &[Vec<f64>],
    t_ref: &[f64],
    eta_ref: &[Vec<f64>],
) -> Option<f64> {
    if eta.len() != eta_ref.len() || eta.is_empty() {
        return None;
    }
    let (mut sum, mut count) = (0.0, 0usize);
    for (e, r) in eta.iter().zip(eta_ref) {
        for (&ti, &ei) in t.iter().zip(e) {
            if let Some(ri) = interpolate(t_ref, r, ti) {
                sum += (ei - ri) * (ei - ri);
                count += 1;
            }
        }
    }
    (count > 0).then(|| (sum / count as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wc_equilibrium_matches_refdata_figures() {
        // docs/refdata/README.md section 3: H0 = 0.3 m, c0 = 10 sqrt(g H0): the surface drops
        // 1.46 mm and mid-depth pressure is 0.73 % below rho0 g (H0 - y).
        let (rho0, g, h0): (f64, f64, f64) = (1000.0, 9.81, 0.3);
        let c = 10.0 * (g * h0).sqrt();
        let b = c * c * rho0 / 7.0;
        let mass = rho0 * h0;
        // Surface: where P = 0.
        let (mut lo, mut hi) = (0.2, 0.3);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if wc_equilibrium_pressure(mid, mass, b, rho0, g) > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!(
            ((h0 - lo) * 1000.0 - 1.46).abs() < 0.02,
            "drop {} mm",
            (h0 - lo) * 1000.0
        );
        let p_mid = wc_equilibrium_pressure(0.15, mass, b, rho0, g);
        let rel = 1.0 - p_mid / (rho0 * g * 0.15);
        assert!((rel * 100.0 - 0.73).abs() < 0.03, "{rel}");
        assert!((wc_equilibrium_pressure(0.0, mass, b, rho0, g) - g * mass).abs() < 1e-9);
    }

    #[test]
    fn crest_and_crossing() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        let eta: Vec<f64> = t
            .iter()
            .map(|&t| (-(t - 0.423) * (t - 0.423) * 50.0).exp() - 0.5)
            .collect();
        let (tc, a) = crest(&t, &eta).unwrap();
        assert!((tc - 0.423).abs() < 1e-3 && a > 0.49);
        let tz = zero_down_crossing(&t, &eta, tc).unwrap();
        let exact = 0.423 + (2.0_f64.ln() / 50.0).sqrt();
        assert!((tz - exact).abs() < 1e-3, "{tz} {exact}");
        assert_eq!(crest(&[], &[]), None);
    }

    #[test]
    fn gauge_rms_against_a_reference() {
        let t = [0.0, 0.01, 0.02, 0.03];
        let a = vec![vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 0.0, 0.0, 0.0]];
        assert_eq!(gauge_rms_difference(&t, &a, &t, &a), Some(0.0));
        // Shifted sample times: the reference line is interpolated exactly.
        let t2 = [0.005, 0.015, 0.025, 0.035];
        let b = vec![vec![0.5, 1.5, 2.5, 9.0], vec![1.0, 1.0, 1.0, 1.0]];
        // Three common times (0.035 is outside the reference); gauge 1 differs by 0, gauge 2 by 1.
        let r = gauge_rms_difference(&t2, &b, &t, &a).unwrap();
        assert!((r - (0.5_f64).sqrt()).abs() < 1e-12, "{r}");
        assert_eq!(gauge_rms_difference(&t, &a[..1], &t, &a), None);
        assert_eq!(interpolate(&t, &a[0], 0.03), Some(3.0));
        assert_eq!(interpolate(&t, &a[0], 0.031), None);
    }
}
