//! SPEC 2.2 at the plate's edge, to the letter or not (`walls.edge_bed_regions`): while the
//! plate's top is less than 2h above the bed, the bed ghosts of the fluid beside the plate
//! (regions 4 and 5) are untagged by default, so the fluid over the plate (region 3) sees them
//! across the edge. The choice tags them; these tests show the visibility difference itself and
//! what it does to the paper's waves.

use sph_host::case::{parse_case, DEFAULT_CASE};
use sph_kernel::boundary::{region, EdgeRules, Ghost, Walls};
use sph_kernel::motion::PlateState;
use sph_kernel::{Scene, SceneConfig, Sequential};
use sph_tests::{cases_dir, Heap};

const H: f64 = 0.018;

fn walls(top: f64) -> Walls<f64> {
    Walls {
        length: 3.0,
        reach: 2.0 * H,
        plate: Some((0.0, 0.6, PlateState { top, v: 0.3 })),
        ramp: None,
    }
}

fn ghosts(w: &Walls<f64>, x: f64, y: f64, tagged: bool) -> Vec<Ghost<f64>> {
    let mut g = Vec::new();
    let rules = EdgeRules {
        bed_regions: tagged,
        ..EdgeRules::default()
    };
    w.ghosts_with(x, y, 0.1, -0.2, w.region(x, y), rules, |gh| g.push(gh));
    g
}

/// The ghosts of `of` within 2h of the particle at `at` that it may see (SPEC 2.2: tag 0 or its
/// own region).
fn seen(w: &Walls<f64>, at: (f64, f64), of: &[Ghost<f64>]) -> Vec<Ghost<f64>> {
    let reg = w.region(at.0, at.1);
    of.iter()
        .filter(|g| g.tag == region::NONE || g.tag == reg)
        .filter(|g| (g.x - at.0).hypot(g.y - at.1) < 2.0 * H)
        .copied()
        .collect()
}

#[test]
fn fluid_over_a_low_plate_sees_the_bed_ghosts_beside_it_only_by_default() {
    // The plate's top h/2 above the bed (below 2h): a region-3 particle just left of the edge, a
    // region-5 particle right of the face near the bed and a region-4 particle above the top.
    let top = 0.5 * H;
    let w = walls(top);
    let a3 = (0.6 - 0.2 * H, top + 0.3 * H);
    let p5 = (0.6 + 0.2 * H, 0.3 * top);
    let p4 = (0.6 + 0.5 * H, top + 0.2 * H);
    assert_eq!(w.region(a3.0, a3.1), region::TOP);
    assert_eq!(w.region(p5.0, p5.1), region::RIGHT_FACE);
    assert_eq!(w.region(p4.0, p4.1), region::RIGHT_DIAG);
    let bed = |g: &Ghost<f64>, p: (f64, f64)| g.x == p.0 && g.y == -p.1;
    for (name, p) in [("region 5", p5), ("region 4", p4)] {
        let shared = ghosts(&w, p.0, p.1, false);
        let tagged = ghosts(&w, p.0, p.1, true);
        // Default: the region-3 particle sees the bed ghost across the edge.
        let s = seen(&w, a3, &shared);
        assert!(
            s.iter().any(|g| bed(g, p)),
            "{name}: default, region 3 does not see the bed ghost: {shared:?}"
        );
        // SPEC 2.2 to the letter: it does not; regions 4 and 5 each see one copy.
        let s = seen(&w, a3, &tagged);
        assert!(
            !s.iter().any(|g| bed(g, p)),
            "{name}: tagged, region 3 sees {s:?}"
        );
        for q in [p5, p4] {
            let n = seen(&w, q, &tagged).iter().filter(|g| bed(g, p)).count();
            assert_eq!(n, 1, "{name}: the particle at {q:?} sees {n} copies");
            let n = seen(&w, q, &shared).iter().filter(|g| bed(g, p)).count();
            assert_eq!(
                n, 1,
                "{name}: default, the particle at {q:?} sees {n} copies"
            );
        }
    }
    // From 2h up nothing changes (the region-3 fluid cannot reach the bed's ghosts).
    let w = walls(2.0 * H);
    for p in [(0.61, 0.01), (0.62, 0.03), (0.6, 2.0 * H), (0.59, 0.05)] {
        assert_eq!(
            ghosts(&w, p.0, p.1, false),
            ghosts(&w, p.0, p.1, true),
            "{p:?}"
        );
    }
}

/// The gauge series (every sample, WG1..WG8) of the coarse paper scene, run to `t_end`.
fn gauges(tagged: bool, t_end: f64) -> Vec<Vec<f64>> {
    let overrides: Vec<String> = [
        "tank.length=3.0".to_string(),
        "dx=0.012".to_string(),
        format!("walls.edge_bed_regions={tagged}"),
    ]
    .to_vec();
    let case = parse_case(
        "fault_rupture",
        DEFAULT_CASE,
        Some(&cases_dir()),
        &overrides,
    )
    .expect("the shipped case parses");
    let cfg: SceneConfig<'_> = case.scene_config().expect("a valid scene");
    assert_eq!(cfg.edge_bed_regions, tagged);
    let scene = Scene::<f64>::new(&cfg).expect("a valid scene");
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    let mut out = Vec::new();
    while sim.time() < t_end {
        sim.step(&Sequential).expect("the coarse run steps");
        if let Some(s) = sim.gauge_sample() {
            out.push(s.y.to_vec());
        }
    }
    out
}

#[test]
fn the_paper_waves_change_by_about_one_percent_when_the_bed_ghosts_follow_spec_2_2() {
    // The coarse default (dx 0.012, 3 m tank) through the wave's passage of all eight gauges:
    // the plate is below 2h = 0.036 m from 1.09 s to about 1.18 s of its rise. Measured
    // (2026-12-17): every crest 0.6-1.5 % lower with the choice (WG1 0.02939 -> 0.02899 m),
    // the rms of the difference of the series 0.08-0.29 mm (0.70 mm at WG3, where one sample
    // at 1.96 s differs by 3.8 mm: a detector jump of a splash, about a third of dx).
    let t_end = 2.0;
    let (a, b) = (gauges(false, t_end), gauges(true, t_end));
    assert_eq!(a.len(), b.len());
    let crest = |v: &[Vec<f64>], g: usize| v.iter().map(|s| s[g] - v[0][g]).fold(0.0, f64::max);
    let wg1 = crest(&a, 0);
    assert!(wg1 > 0.02, "WG1 crest {wg1} m: the wave did not pass");
    let mut largest = 0.0_f64;
    for g in 0..a[0].len() {
        let (ca, cb) = (crest(&a, g), crest(&b, g));
        let rms = (a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x[g] - y[g]).powi(2))
            .sum::<f64>()
            / a.len() as f64)
            .sqrt();
        println!(
            "WG{}: crest {ca:.5} m (untagged) / {cb:.5} m (tagged, {:+.2} %), rms of the \
             difference {rms:.5} m ({:.2} % of the WG1 crest)",
            g + 1,
            100.0 * (cb / ca - 1.0),
            100.0 * rms / wg1
        );
        largest = largest.max((cb - ca).abs() / ca);
        // Small: each crest within 3 %, the series within 3 % of the crest in rms.
        assert!(
            (cb - ca).abs() < 0.03 * ca,
            "WG{}: {ca} against {cb} m",
            g + 1
        );
        assert!(rms < 0.03 * wg1, "WG{}: rms difference {rms} m", g + 1);
    }
    // But the choice is seen: it changes the crests, not only the noise.
    assert!(largest > 0.002, "largest crest change {largest}");
}
