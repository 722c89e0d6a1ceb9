//! A still tank's free surface stays where it is (docs/reports/validation.md, "Still water").
//!
//! Shepard's filter (SPEC 1.5) is a weighted mean of the densities around a particle; at the
//! free surface those lie below it, where the hydrostatic density is higher, so each filter
//! raises the top row's density and pressure. The top row lifts away from the row below and
//! the density-threshold gauges read the gap as a falling level (about -3 mm/s at 10
//! particles per depth, proportional to the filter's frequency). The first-order MLS filter
//! (`shepard.method = "mls"`) keeps the hydrostatic density exactly and the level holds.
//!
//! The delta-SPH density diffusion of Molteni & Colagrossi behaves like Shepard's filter there;
//! the variant of Fourtakas et al. does not.
//!
//! A 0.5 m tank, 0.2 m deep, dx = 0.02 (10 particles per depth), 2 s: small enough for CI.

use sph_kernel::{Arith, DensityDiffusion, DensityFilter, SceneConfig, Sequential};
use sph_tests::run;

const GAUGES: [f64; 3] = [0.125, 0.25, 0.375];
const DX: f64 = 0.02;

/// The tank with the given filter (every 10 steps, as in every shipped case).
fn tank(filter: DensityFilter) -> SceneConfig<'static> {
    SceneConfig {
        tank_length: 0.5,
        tank_height: 0.4,
        fluid_x1: 0.5,
        depth: 0.2,
        dx: DX,
        h_over_dx: 1.5,
        gauges: &GAUGES,
        gauge_interval: 0.1,
        density_filter: filter,
        ..SceneConfig::default()
    }
}

/// Runs 2 s: each gauge's level change from t = 0 \[m\] at the last sample, and the top
/// particle row's mean gap to the second row over dx at the end.
fn drift_and_gap(filter: DensityFilter) -> (Vec<f64>, f64) {
    drift_and_gap_of(&tank(filter))
}

fn drift_and_gap_of(cfg: &SceneConfig<'_>) -> (Vec<f64>, f64) {
    let (mut first, mut last) = (None::<Vec<f64>>, Vec::new());
    let mut rows = None;
    let mut gap = 0.0;
    run::<f64, _>(cfg, 2.0, u64::MAX, &Sequential, |sim| {
        let f = sim.fluid();
        // The lattice's rows by particle number, from the first step (the particles have
        // moved by micrometres).
        let rows = rows.get_or_insert_with(|| {
            let mut r = vec![0usize; f.id.len()];
            let top = f.y.iter().cloned().fold(f64::MIN, f64::max);
            for s in 0..f.id.len() {
                r[f.id[s] as usize] = ((top - f.y[s]) / DX + 0.5) as usize;
            }
            r
        });
        let mean_y = |row: usize| {
            let ys: Vec<f64> = (0..f.id.len())
                .filter(|&s| rows[f.id[s] as usize] == row)
                .map(|s| f.y[s])
                .collect();
            ys.iter().sum::<f64>() / ys.len() as f64
        };
        gap = (mean_y(0) - mean_y(1)) / DX;
        if let Some(s) = sim.gauge_sample() {
            let y: Vec<f64> = s.y.iter().map(|v| v.to_f64()).collect();
            first.get_or_insert_with(|| y.clone());
            last = y;
        }
    })
    .unwrap();
    let first = first.expect("gauge samples");
    let drift = last.iter().zip(&first).map(|(a, b)| a - b).collect();
    (drift, gap)
}

#[test]
fn still_water_level_holds_with_the_mls_filter() {
    let (drift, gap) = drift_and_gap(DensityFilter::Mls);
    println!("MLS: drift {drift:?} m, top-row gap {gap:.4} dx");
    // Measured 2026-12-17: +0.05 mm at every gauge, gap 0.997 dx (Shepard: -5.6 mm, 1.21 dx).
    for (k, d) in drift.iter().enumerate() {
        assert!(
            d.abs() < 0.2e-3,
            "WG{}: the still level moved by {:.3} mm in 2 s",
            k + 1,
            d * 1e3
        );
    }
    assert!(
        (gap - 1.0).abs() < 0.01,
        "the top row's gap to the second is {gap:.4} dx"
    );
}

/// The cause, shown: with Shepard's filter the top row lifts away and the gauges fall.
#[test]
fn shepard_filter_lifts_the_top_row_and_the_gauges_fall() {
    let (drift, gap) = drift_and_gap(DensityFilter::Shepard);
    println!("Shepard: drift {drift:?} m, top-row gap {gap:.4} dx");
    assert!(gap > 1.1, "the top row's gap is {gap:.4} dx");
    for (k, d) in drift.iter().enumerate() {
        assert!(
            *d < -3e-3,
            "WG{}: the level fell by only {:.3} mm",
            k + 1,
            d * 1e3
        );
    }
}

/// Density diffusion instead of a filter: Molteni & Colagrossi's term diffuses the hydrostatic
/// gradient at the surface as Shepard's filter averages it, and the level falls as fast;
/// Fourtakas et al.'s takes the hydrostatic part out and the level holds to a fraction of a
/// millimetre (measured 2026-12-17: Molteni -5.6 mm, gap 1.21 dx; Fourtakas +0.54 mm, gap
/// 0.974 dx).
#[test]
fn fourtakas_diffusion_keeps_the_surface_where_molteni_lifts_the_top_row() {
    let with = |d| SceneConfig {
        shepard_period: None,
        density_diffusion: d,
        ..tank(DensityFilter::Shepard)
    };
    let (drift, gap) = drift_and_gap_of(&with(DensityDiffusion::Molteni { delta: 0.1 }));
    println!("Molteni: drift {drift:?} m, top-row gap {gap:.4} dx");
    assert!(gap > 1.1, "Molteni: the top row's gap is {gap:.4} dx");
    assert!(drift.iter().all(|&d| d < -3e-3), "Molteni: {drift:?}");
    let (drift, gap) = drift_and_gap_of(&with(DensityDiffusion::Fourtakas { delta: 0.1 }));
    println!("Fourtakas: drift {drift:?} m, top-row gap {gap:.4} dx");
    assert!(
        (0.95..1.01).contains(&gap),
        "Fourtakas: the top row's gap is {gap:.4} dx"
    );
    assert!(
        drift.iter().all(|&d| d.abs() < 1e-3),
        "Fourtakas: {drift:?}"
    );
}
