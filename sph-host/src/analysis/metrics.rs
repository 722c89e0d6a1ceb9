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
//! - Two steadier speeds, for a crest that is broad and carries small humps (the time of its
//!   maximum jumps between them): `wave_speed_half_height`, from the first time each gauge
//!   reaches half its own crest (the leading front, linearly interpolated), and
//!   `wave_speed_xcorr`, from the lag that best overlays the whole leading wave of WG4 on
//!   WG8: the lag maximising `sum_t eta4(t) eta8(t + lag)` over WG4's samples from 0.1 s
//!   before its half-height time to its first zero down-crossing after the crest, with `eta8`
//!   interpolated linearly, scanned every 0.1 ms and refined by a parabola.
//! - Gauge RMS difference against a reference run (`gauge_rms_vs_finest` of `sph sweep`):
//!   `sqrt(mean over gauges g and sample times t of (eta_g(t) - eta_ref_g(t))^2)` over the
//!   run's sample times inside the reference's time range, with the reference series
//!   interpolated linearly at each (two runs at different dx sample at slightly different
//!   times: a sample is taken by the first step at or after each multiple of the interval).

use crate::series::{interpolate, Lerp};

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
            if let Some(ri) = interpolate(t_ref, r, ti, Lerp::Slope) {
                sum += (ei - ri) * (ei - ri);
                count += 1;
            }
        }
    }
    (count > 0).then(|| (sum / count as f64).sqrt())
}

/// The first time after `t_after` \[s\] at which `eta` rises through `level`, linearly
/// interpolated.
pub fn up_crossing(t: &[f64], eta: &[f64], level: f64, t_after: f64) -> Option<f64> {
    (1..eta.len()).find_map(|k| {
        let (a, b) = (eta[k - 1], eta[k]);
        (t[k - 1] >= t_after && a < level && b >= level)
            .then(|| t[k - 1] + (t[k] - t[k - 1]) * (level - a) / (b - a))
    })
}

/// `eta` at time `x`, linear between samples; 0 outside the series.
fn at(t: &[f64], eta: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&v| v <= x);
    if k == 0 || k >= t.len() {
        return 0.0;
    }
    let (t0, t1) = (t[k - 1], t[k]);
    eta[k - 1] + (eta[k] - eta[k - 1]) * (x - t0) / (t1 - t0)
}

/// The lag \[s\] in `[0, max_lag]` maximising `sum eta_a(t) eta_b(t + lag)` over the samples
/// of `eta_a` with `t0 <= t <= t1` (both series on the times `t`), scanned every 0.1 ms and
/// refined by the parabola through the best lag and its neighbours; `None` without samples
/// in the window.
pub fn best_lag(
    t: &[f64],
    eta_a: &[f64],
    eta_b: &[f64],
    t0: f64,
    t1: f64,
    max_lag: f64,
) -> Option<f64> {
    let window: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= t0 && t[i] <= t1).collect();
    if window.is_empty() {
        return None;
    }
    let step = 1e-4;
    let n = (max_lag / step).floor() as usize;
    let score = |lag: f64| -> f64 {
        window
            .iter()
            .map(|&i| eta_a[i] * at(t, eta_b, t[i] + lag))
            .sum()
    };
    let scores: Vec<f64> = (0..=n).map(|j| score(j as f64 * step)).collect();
    let (j, _) = scores
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let mut lag = j as f64 * step;
    if j > 0 && j < n {
        let (m, c, p) = (scores[j - 1], scores[j], scores[j + 1]);
        let den = m - 2.0 * c + p;
        if den < 0.0 {
            lag += (0.5 * (m - p) / den).clamp(-1.0, 1.0) * step;
        }
    }
    Some(lag)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lag_of_a_delayed_humped_wave_is_found_where_its_crest_jumps() {
        // A broad crest with two humps whose heights differ between the gauges: the crests'
        // times jump from one hump to the other, the overlay of the whole wave does not.
        let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.01).collect();
        let wave = |t: f64, first: f64| {
            let g = |c: f64, w: f64| (-((t - c) / w) * ((t - c) / w)).exp();
            // A flat top (a super-Gaussian) with a hump near each end.
            let x = (t - 1.0) / 0.4;
            (-(x * x) * (x * x)).exp() + first * g(0.85, 0.05) + (0.08 - first) * g(1.15, 0.05)
        };
        let a: Vec<f64> = t.iter().map(|&t| wave(t, 0.06)).collect();
        let b: Vec<f64> = t.iter().map(|&t| wave(t - 0.2345, 0.02)).collect();
        let lag = best_lag(&t, &a, &b, 0.3, 1.7, 1.0).unwrap();
        assert!((lag - 0.2345).abs() < 0.01, "{lag}");
        let (ca, cb) = (crest(&t, &a).unwrap(), crest(&t, &b).unwrap());
        assert!(
            (cb.0 - ca.0 - 0.2345).abs() > 0.05,
            "the crests' times jump"
        );
        // The half-height front moves with the wave.
        let ha = up_crossing(&t, &a, 0.5 * ca.1, 0.0).unwrap();
        let hb = up_crossing(&t, &b, 0.5 * cb.1, 0.0).unwrap();
        assert!((hb - ha - 0.2345).abs() < 0.01, "{ha} {hb}");
    }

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
        assert_eq!(interpolate(&t, &a[0], 0.03, Lerp::Slope), Some(3.0));
        assert_eq!(interpolate(&t, &a[0], 0.031, Lerp::Slope), None);
    }
}
