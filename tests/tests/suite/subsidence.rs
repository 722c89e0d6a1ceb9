//! A plate that sinks below the bed (signed displacements): the pit's walls (SPEC 2.2
//! mirrored, docs/reference/physics.md). `cases/subsidence.toml`'s leading trough against
//! linear theory (docs/refdata/uplift/subsidence_linear.csv, refdata README section 2.5) in the
//! band the uplift's crest keeps at this resolution, and beside the same case's uplift; a pit
//! at rest holds still water, with ghost and with dummy walls.

use sph_host::case::load_case;
use sph_host::run::{run_case, RunOptions};
use sph_kernel::{EdgeImage, PlateConfig, Sequential, WallMethod};
use sph_tests::{run, still_water, workspace_root};
use std::path::Path;

/// Runs a shipped case with `sets` into `out`: the gauge rows (t, WG1, ...).
fn gauges(case: &str, out: &Path, sets: &[&str]) -> Vec<Vec<f64>> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let case = load_case(&workspace_root().join("cases").join(case), &sets).unwrap();
    let opts = RunOptions {
        force: true,
        ..RunOptions::quiet(out.to_path_buf())
    };
    run_case(&case, &opts).expect("the run succeeds");
    let text = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect()
}

/// The rows of a reference CSV of numbers (`#` comments and the header skipped).
fn table(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// Gauge `g` of `wave` less the still control `still`, times `sign`: its lowest value and
/// its time, and the highest value before that time.
fn trough(wave: &[Vec<f64>], still: &[Vec<f64>], g: usize, sign: f64) -> (f64, f64, f64) {
    let net: Vec<(f64, f64)> = wave
        .iter()
        .zip(still)
        .map(|(a, b)| (a[0], sign * (a[g] - b[g])))
        .collect();
    let k = (0..net.len())
        .min_by(|&a, &b| net[a].1.total_cmp(&net[b].1))
        .unwrap();
    let before = net[..k].iter().map(|p| p.1).fold(0.0, f64::max);
    (net[k].1, net[k].0, before)
}

#[test]
fn a_subsiding_plates_leading_trough_follows_linear_theory() {
    let dir = tempfile::tempdir().unwrap();
    let wave = gauges("subsidence.toml", &dir.path().join("wave"), &[]);
    let still = gauges(
        "subsidence.toml",
        &dir.path().join("still"),
        &["plate.enabled=false"],
    );
    // The uplift it mirrors: cases/propagation.toml at the same gauges and duration.
    let up = gauges(
        "propagation.toml",
        &dir.path().join("up"),
        &["gauges.x=[0.3, 0.4, 0.6, 0.8]", "run.t_end=1.5"],
    );
    assert_eq!(wave.len(), still.len());
    assert_eq!(up.len(), still.len());
    // Linear theory's leading trough at each gauge (`--negative`: eta_peak is its depth).
    let metrics =
        table(&workspace_root().join("docs/refdata/uplift/subsidence_linear_metrics.csv"));
    let series = table(&workspace_root().join("docs/refdata/uplift/subsidence_linear.csv"));
    assert_eq!(metrics.len(), 4);
    for (g, m) in metrics.iter().enumerate() {
        let (lin, t_lin) = (-m[2], m[3]);
        // The reference itself: the series' lowest value is the metrics' trough.
        let low = series.iter().map(|r| r[2 + g]).fold(f64::MAX, f64::min);
        assert!(
            lin < 0.0 && (low - lin).abs() < 0.05 * lin.abs(),
            "{low} {lin}"
        );
        let (sph, t_sph, before) = trough(&wave, &still, g + 1, 1.0);
        let (crest, t_crest, _) = trough(&up, &still, g + 1, -1.0);
        let (crest, ratio) = (-crest, sph / lin);
        eprintln!(
            "WG{}: trough {sph:.5} m at {t_sph:.3} s, linear {lin:.5} m at {t_lin:.3} s \
             ({ratio:.3}); the uplift's crest {crest:.5} m at {t_crest:.3} s ({:.3})",
            g + 1,
            crest / -lin
        );
        // The band of the uplift's crest against linear theory at 10 particles per depth,
        // the control subtracted (docs/reports/validation.md, "Propagation": 0.73-0.90 from 1
        // to 15 depths), with room above.
        assert!(
            (0.75..=1.05).contains(&ratio),
            "WG{}: trough {sph} m against linear {lin} m ({ratio:.3}), expected 0.75-1.05",
            g + 1
        );
        // At linear theory's time: the uplift's half-height arrivals are early by up to
        // 33 ms at these distances; the trough's time is read to a 5 ms sample.
        assert!(
            (t_sph - t_lin).abs() <= 0.04,
            "WG{}: trough at {t_sph} s, linear theory {t_lin} s",
            g + 1
        );
        // A depression first: nothing like a crest ahead of it.
        assert!(
            before < 0.2 * sph.abs(),
            "WG{}: {before} m of rise before the trough",
            g + 1
        );
        // The mirror of the uplift: the same wave upside down, within 15 %.
        assert!(
            (0.85..=1.15).contains(&(sph.abs() / crest)),
            "WG{}: trough {sph} m, the uplift's crest {crest} m",
            g + 1
        );
    }
}

/// Runs still water over a pit `depth` deep (a plate at rest below the bed, 0.3-0.7 m) for
/// 1 s at dx = 0.02: the largest speed from 0.25 s on and where, the lowest height above the
/// floor, and the safety net's reflections.
fn pit_at_rest(walls: WallMethod, image: EdgeImage, depth: f64) -> (f64, (f64, f64), f64, u64) {
    let motion = [(0.0, -depth), (10.0, -depth)];
    let cfg = sph_kernel::SceneConfig {
        walls,
        edge_image: image,
        plate: Some(PlateConfig {
            x0: 0.3,
            x1: 0.7,
            motion: &motion,
        }),
        ..still_water(0.02)
    };
    let flat = sph_kernel::Scene::<f64>::new(&still_water(0.02)).unwrap();
    let (mut worst, mut at, mut lowest) = (0.0_f64, (0.0, 0.0), f64::MAX);
    let mut state = (0, 0);
    run::<f64, _>(&cfg, 1.0, u64::MAX, &Sequential, |sim| {
        let f = sim.fluid();
        for i in 0..sim.n_fluid() {
            let (x, y) = (f.x[i], f.y[i]);
            let floor = if x > 0.3 && x < 0.7 { -depth } else { 0.0 };
            lowest = lowest.min(y - floor);
            let u = f.vx[i].hypot(f.vy[i]);
            if sim.time() >= 0.25 && u > worst {
                (worst, at) = (u, (x, y));
            }
        }
        state = (sim.wall_reflections(), sim.n_fluid());
    })
    .unwrap();
    // The pit is full of water at the start: two rows of 20 particles more than the flat tank.
    assert_eq!(state.1, flat.sizes.fluid + 40, "{} particles", state.1);
    (worst, at, lowest, state.0)
}

#[test]
fn still_water_over_a_pit_stays_still() {
    // As beside a raised plate (edge_image.rs): at rest with the chamfer image at the rims and
    // with dummy walls; the image through the rim point turns with its particle round the
    // rim and starts a swirl there, as through a raised plate's edge point.
    for (walls, image) in [
        (WallMethod::Ghost, EdgeImage::Chamfer),
        (WallMethod::Dummy, EdgeImage::Point),
        (WallMethod::Ghost, EdgeImage::Point),
    ] {
        let (worst, at, lowest, reflections) = pit_at_rest(walls, image, 0.04);
        eprintln!(
            "{walls:?}, {image:?}: max speed {worst:.4} m/s at {at:?}, lowest {lowest:.4} m \
             above the floor, {reflections} reflections"
        );
        assert!(
            lowest > 0.0,
            "{walls:?}: a particle {lowest} m from the floor"
        );
        if (walls, image) == (WallMethod::Ghost, EdgeImage::Point) {
            let near_rim = (at.0 - 0.7).abs().min((at.0 - 0.3).abs()) < 0.1 && at.1 < 0.1;
            assert!(
                worst >= 0.1 && near_rim,
                "point image: {worst} m/s at {at:?}"
            );
        } else {
            assert!(worst <= 0.05, "{walls:?}, {image:?}: {worst} m/s at {at:?}");
            assert_eq!(
                reflections, 0,
                "{walls:?}: no particle needed the safety net"
            );
        }
    }
    // A pit floor below the water's depth is refused, naming the key.
    let motion = [(0.0, 0.0), (1.0, -0.3)];
    let cfg = sph_kernel::SceneConfig {
        plate: Some(PlateConfig {
            x0: 0.3,
            x1: 0.7,
            motion: &motion,
        }),
        ..still_water(0.02)
    };
    let e = sph_kernel::Scene::<f64>::new(&cfg).unwrap_err();
    assert_eq!(e.key, "plate.motion");
}

#[test]
fn a_plate_that_sinks_and_then_rises_past_the_bed_runs_through_both_walls() {
    // One record through both signs: down 0.03 m, up to 0.03 m above the bed (crossing it at
    // 0.5 s, 0.3 m/s), back to the bed, with ghost and with dummy walls. The kernel refuses a
    // particle below the solid under it, so a run that ends is one where none went through
    // the pit's walls or the plate's.
    let motion = [
        (0.0, 0.0),
        (0.1, 0.0),
        (0.3, -0.03),
        (0.5, 0.0),
        (0.7, 0.03),
        (0.9, 0.0),
    ];
    for (walls, edge_image) in [
        (WallMethod::Ghost, EdgeImage::Chamfer),
        (WallMethod::Dummy, EdgeImage::Point),
    ] {
        let cfg = sph_kernel::SceneConfig {
            walls,
            edge_image,
            plate: Some(PlateConfig {
                x0: 0.3,
                x1: 0.7,
                motion: &motion,
            }),
            ..still_water(0.02)
        };
        let (mut top_min, mut top_max, mut fastest) = (0.0_f64, 0.0_f64, 0.0_f64);
        let mut reflections = 0;
        run::<f64, _>(&cfg, 1.0, u64::MAX, &Sequential, |sim| {
            let s = sim.plate_state().unwrap();
            (top_min, top_max) = (top_min.min(s.top), top_max.max(s.top));
            let f = sim.fluid();
            for i in 0..sim.n_fluid() {
                fastest = fastest.max(f.vx[i].hypot(f.vy[i]));
            }
            reflections = sim.wall_reflections();
        })
        .unwrap_or_else(|e| panic!("{walls:?}: {e}"));
        eprintln!(
            "{walls:?}: top {top_min:.4} to {top_max:.4} m, fastest {fastest:.3} m/s, \
             {reflections} reflections"
        );
        // Measured (2026-12-22): ghost walls 1.15 m/s at most and 78 reflections by the safety
        // net, dummy walls 0.49 m/s and 6, while the plate reverses at its knots (a jump of
        // 0.3 m/s in its velocity).
        assert!(top_min < -0.029 && top_max > 0.029, "{top_min} {top_max}");
        assert!(fastest.is_finite(), "{walls:?}: {fastest} m/s");
    }
}
