//! What the gauges' eta is measured against (`gauges.level`), named in every gauge output, and
//! the still-water drift and detector offset in the summary; the density filter's case key
//! (`shepard.method`).

use sph_host::case::parse_case;
use sph_host::run::{run_case, RunOptions};
use std::path::Path;

/// A small still tank (0.5 m by 0.2 m deep, dx = 0.02) with three gauges, to 0.3 s.
const CASE: &str = r#"
name = "still_gauges"
kind = "still_water"
dx = 0.02
h_over_dx = 1.5
[tank]
length = 0.5
height = 0.4
[fluid]
depth = 0.2
[viscosity]
model = "laminar"
nu = 1.0e-6
[xsph]
eps = 0.5
[shepard]
period = 10
[gauges]
x = [0.125, 0.25, 0.375]
interval = 0.05
[run]
t_end = 0.3
"#;

/// Runs CASE with `overrides` into `out`: the summary.
fn run(out: &Path, overrides: &[&str]) -> std::collections::BTreeMap<String, String> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = parse_case("still_gauges.toml", CASE, None, &o).expect("the case parses");
    let opts = RunOptions {
        force: true,
        ..RunOptions::quiet(out.to_path_buf())
    };
    let s = run_case(&case, &opts).expect("the run succeeds");
    s.summary.into_iter().collect()
}

/// The rows of `gauges.csv` after its header line, which is its first line (pandas reads the
/// file as it is), and the definition of eta the run recorded beside it (`gauge_eta` in
/// `summary.csv` and `summary.json`).
fn gauges(out: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,WG1,WG2,WG3"),
        "the header comes first"
    );
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let eta = summary
        .lines()
        .find_map(|l| l.strip_prefix("gauge_eta,"))
        .expect("summary.csv has gauge_eta")
        .trim_matches('"')
        .to_string();
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(
        json.contains(&format!("\"gauge_eta\": \"{eta}\"")),
        "{json}"
    );
    let resolved = std::fs::read_to_string(out.join("case.resolved.toml")).unwrap();
    let level = summary
        .lines()
        .find_map(|l| l.strip_prefix("gauge_level,"))
        .unwrap();
    assert!(
        resolved.contains(&format!("level = \"{level}\"")),
        "case.resolved.toml names the level: {resolved}"
    );
    (eta, rows)
}

#[test]
fn gauge_outputs_name_their_level_and_depth_keeps_the_detector_offset() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("initial"), dir.path().join("depth"));
    let sa = run(&a, &[]);
    let sb = run(&b, &["gauges.level=\"depth\""]);
    assert_eq!(sa["gauge_level"], "initial");
    assert_eq!(sb["gauge_level"], "depth");
    let (ca, ra) = gauges(&a);
    let (cb, rb) = gauges(&b);
    assert_eq!(ca, "eta = y_surface(t) - y_surface(0)");
    assert_eq!(cb, "eta = y_surface(t) - D, D = 0.2 m");
    for name in ["gauges.svg", "gauges_stacked.svg"] {
        let svg = std::fs::read_to_string(b.join(name)).unwrap();
        assert!(svg.contains("eta = y_surface(t) - D"), "{name} names eta");
    }
    // Same run, other reference: eta(depth) - eta(initial) is each gauge's detector offset
    // (its level at t = 0 against D), which the summary reports (about -h/2).
    assert_eq!(ra.len(), rb.len());
    for g in 1..=3 {
        let off: f64 = sb[&format!("gauge_offset_wg{g}")].parse().unwrap();
        assert!((-0.02..-0.01).contains(&off), "WG{g} offset {off} m");
        assert_eq!(ra[0][g], 0.0, "initial: the first row is zero");
        for (x, y) in ra.iter().zip(&rb) {
            assert!(
                (y[g] - x[g] - off).abs() < 1e-8,
                "WG{g} at t = {}: {} vs {} + {off}",
                x[0],
                y[g],
                x[g]
            );
        }
        // The still drift: the last sample's change from t = 0, in both runs alike.
        let d: f64 = sa[&format!("gauge_still_drift_wg{g}")].parse().unwrap();
        let last = ra.last().unwrap();
        assert!((d - last[g]).abs() < 1e-9, "WG{g} drift {d} vs {}", last[g]);
        assert_eq!(sa["gauge_still_drift_t"], format!("{:.6}", last[0]));
    }
}

#[test]
fn gauge_level_and_filter_method_values_are_checked() {
    let bad = |set: &str, key: &str| {
        let e = parse_case("c.toml", CASE, None, &[set.to_string()])
            .and_then(|c| c.scene_config().map(|_| ()))
            .unwrap_err();
        assert_eq!(e.key, key, "{set}: {e}");
    };
    bad("gauges.level=\"surface\"", "gauges.level");
    bad("shepard.method=\"average\"", "shepard.method");
    for ok in ["shepard.method=\"mls\"", "shepard.method=\"shepard\""] {
        let c = parse_case("c.toml", CASE, None, &[ok.to_string()]).unwrap();
        c.scene_config().expect("a valid filter");
    }
}

#[test]
fn the_particle_detector_reads_the_particles_surface_and_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("density"), dir.path().join("particles"));
    let sa = run(&a, &["gauges.level=\"depth\""]);
    let sb = run(
        &b,
        &["gauges.level=\"depth\"", "gauges.detector=\"particles\""],
    );
    assert!(
        !sa.contains_key("gauge_detector"),
        "the default is not named"
    );
    assert_eq!(sb["gauge_detector"], "particles");
    let (ca, _) = gauges(&a);
    let (cb, rb) = gauges(&b);
    assert_eq!(ca, "eta = y_surface(t) - D, D = 0.2 m");
    assert_eq!(
        cb,
        "eta = y_surface(t) - D, D = 0.2 m; gauges.detector = particles: \
         highest particle within 3 dx/4, + dx/2"
    );
    for g in 1..=3 {
        // The lattice's top particle stands dx/2 below D: the particles' surface is D at t = 0
        // (read at the end of the first step: measured -7e-8 m, 2026-12-17), where the density
        // detector reads about h/2 = 0.015 m lower.
        assert!(rb[0][g].abs() < 1e-6, "WG{g} at t = 0: {}", rb[0][g]);
        let off: f64 = sa[&format!("gauge_offset_wg{g}")].parse().unwrap();
        assert!(
            (-0.02..-0.01).contains(&off),
            "WG{g} density offset {off} m"
        );
        // Still water: the top particles stay within a tenth of a spacing of their rows.
        for r in &rb {
            assert!(r[g].abs() < 0.002, "WG{g} at t = {}: {} m", r[0], r[g]);
        }
    }
}
