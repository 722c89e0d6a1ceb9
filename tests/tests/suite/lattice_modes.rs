//! Why h/dx = 1.3 grows a column mode in a still tank, and h/dx = 1.5 a bed mode at 40
//! particles per depth: the square lattice is unstable to shear under pressure at those
//! smoothing lengths (`sph_host::analysis::lattice`, docs/reports/validation.md "Why some h/dx grow a lattice
//! mode").
//!
//! The analysis of the infinite lattice says which h/dx are unstable, at which wavenumber and
//! how fast; a small still tank at h/dx = 1.3 grows that mode at that rate, and at h/dx = 2,
//! where the analysis finds no unstable mode, nothing grows.

use sph_host::analysis::lattice::{self, Lattice, ShearModes};
use sph_kernel::{Arith, SceneConfig, Sequential};
use sph_tests::run;

/// p/(rho0 c^2) at the bed of a still tank with the default sound speed, 10 sqrt(g D).
const LAMBDA: f64 = 0.01;

/// A shear mode: `k` along a lattice axis, the displacement across it.
fn is_axis_shear(m: &lattice::Mode) -> bool {
    let (k, p) = (m.k, m.polarisation);
    let along = if k[0].abs() > k[1].abs() { 0 } else { 1 };
    k[1 - along].abs() < 1e-12 && p[along].abs() < 1e-6
}

#[test]
fn the_square_lattice_is_unstable_to_shear_at_1_3_and_1_5_but_not_at_2() {
    let m13 = Lattice::Square.scan(1.3, LAMBDA, 20);
    assert!(m13.stiffness < -0.02, "{m13:?}");
    assert!(is_axis_shear(&m13), "{m13:?}");
    // The Nyquist wavenumber: neighbouring columns (or rows) move in opposite directions.
    assert!(
        (m13.k[0].abs().max(m13.k[1]) - 1.0).abs() < 1e-12,
        "{m13:?}"
    );

    let m15 = Lattice::Square.scan(1.5, LAMBDA, 20);
    assert!(m15.stiffness < -0.003, "{m15:?}");
    assert!(is_axis_shear(&m15), "{m15:?}");
    // A wavelength of about four rows (rows 1 and 3 of a pair of waves move oppositely).
    let k = m15.k[0].abs().max(m15.k[1]);
    assert!((0.35..=0.55).contains(&k), "{m15:?}");

    // h/dx = 2: the lattice sums' error is positive for every mode (stiffness ~0 only in
    // the long-wave limit).
    let m20 = Lattice::Square.scan(2.0, LAMBDA, 20);
    assert!(m20.stiffness > -1e-4, "{m20:?}");
    assert!(m13.stiffness < 100.0 * m20.stiffness.min(-1e-6));

    // The same area per particle on a triangular lattice is stable at h/dx = 1.3.
    let t13 = Lattice::Triangular.scan(1.3, LAMBDA, 20);
    assert!(t13.stiffness > -1e-4, "{t13:?}");
}

/// A still tank 0.5 m long and 0.2 m deep at 20 particles per depth and `h_over_dx`, 1.5 s:
/// the rows' and columns' shear amplitudes (m/s) and their largest wavenumbers every 20 steps.
fn shear_series(h_over_dx: f64) -> (Vec<f64>, Vec<lattice::ShearSample>) {
    let c = SceneConfig {
        tank_length: 0.5,
        tank_height: 0.4,
        fluid_x1: 0.5,
        depth: 0.2,
        dx: 0.01,
        h_over_dx,
        ..SceneConfig::default()
    };
    let (mut t, mut s) = (Vec::new(), Vec::new());
    let mut modes = None;
    run::<f64, _>(&c, 1.5, 1_000_000, &Sequential, |sim| {
        let f = sim.fluid();
        let m = modes.get_or_insert_with(|| ShearModes::new(f.id, f.x, f.y, c.dx));
        if sim.steps() % 20 == 0 {
            t.push(sim.time().to_f64());
            s.push(m.sample(f.id, f.vx, f.vy));
        }
    })
    .expect("the still tank runs");
    (t, s)
}

#[test]
fn a_still_tank_at_1_3_grows_the_nyquist_column_mode_at_the_predicted_rate() {
    let (t, s) = shear_series(1.3);
    let mode = Lattice::Square.scan(1.3, LAMBDA, 20);
    // The analysis at the bed's pressure g D (the fastest anywhere in the tank) and at the
    // depth's mean g D / 2, with XSPH's eps = 0.5.
    let bed = Lattice::Square.growth_rate(1.3, &mode, 9.81 * 0.2, 0.01, 0.5);
    let mean = bed / 2f64.sqrt();
    let rows = lattice::e_folding_rate(&t, &s.iter().map(|m| m.rows).collect::<Vec<_>>());
    let cols = lattice::e_folding_rate(&t, &s.iter().map(|m| m.cols).collect::<Vec<_>>());
    // Measured 2026-12-17: rows 23.3 /s, columns 17.2 /s, against 26.5 (bed) and 18.7 (mean).
    for (what, r) in [("rows", rows), ("columns", cols)] {
        assert!(
            r > 0.8 * mean && r < 1.1 * bed,
            "{what} grow at {r:.2} /s, the analysis gives {mean:.2} .. {bed:.2} /s"
        );
    }
    // The columns' mode is the Nyquist one: neighbouring columns move oppositely.
    let last = s.last().unwrap();
    assert!(last.cols > 1e-8, "the mode grew: {last:?}");
    assert!(last.cols_k >= 0.9, "{last:?}");
}

#[test]
fn a_still_tank_at_2_grows_nothing() {
    let (_, s) = shear_series(2.0);
    let most = s.iter().fold(0.0f64, |a, m| a.max(m.rows).max(m.cols));
    // Measured 2026-12-17: below 1e-9 m/s; the same tank at 1.3 reaches 1e-5 m/s by 1.5 s.
    assert!(most < 1e-7, "the largest shear amplitude {most:e} m/s");
}
