//! The solitary-wave initial condition (`[initial] wave = "solitary"`, cases/solitary.toml):
//! at 10 particles per depth the crest keeps its height and travels at the solitary wave's
//! celerity over fourteen depths; the case keys are checked; the resolved case repeats the run.

use sph_host::case::{load_case, parse_case};
use sph_host::run::{run_case, RunOptions};
use sph_tests::workspace_root;
use std::path::{Path, PathBuf};

fn opts(out: PathBuf) -> RunOptions {
    RunOptions {
        force: true,
        ..RunOptions::quiet(out)
    }
}

/// Runs cases/solitary.toml with `sets` into `out`: the gauge rows (t, WG1, ...).
fn run(out: &Path, sets: &[&str]) -> (String, Vec<Vec<f64>>) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let case = load_case(&workspace_root().join("cases/solitary.toml"), &sets).unwrap();
    let outcome = run_case(&case, &opts(out.to_path_buf())).expect("the run succeeds");
    let text = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (outcome.state_hash, rows)
}

/// Gauge `g` of `wave` less the still control `still`: the crest height and the midpoint of
/// the half-height up- and down-crossings around it (the crest time of the wave's shape).
fn crest(wave: &[Vec<f64>], still: &[Vec<f64>], g: usize) -> (f64, f64) {
    let t: Vec<f64> = wave.iter().map(|r| r[0]).collect();
    let net: Vec<f64> = wave.iter().zip(still).map(|(a, b)| a[g] - b[g]).collect();
    let k = (0..net.len())
        .max_by(|&a, &b| net[a].total_cmp(&net[b]))
        .unwrap();
    let half = 0.5 * net[k];
    let cross = |i: usize, j: usize| t[i] + (half - net[i]) / (net[j] - net[i]) * (t[j] - t[i]);
    let up = (1..=k)
        .rev()
        .find(|&i| net[i - 1] < half)
        .map(|i| cross(i - 1, i));
    let down = (k..net.len() - 1)
        .find(|&i| net[i + 1] < half)
        .map(|i| cross(i, i + 1));
    let (Some(up), Some(down)) = (up, down) else {
        panic!("WG{g}: the wave's half-height crossings inside the record");
    };
    (0.5 * (up + down), net[k])
}

#[test]
fn a_coarse_solitary_wave_keeps_its_crest_and_celerity_over_fourteen_depths() {
    let dir = tempfile::tempdir().unwrap();
    // Gauges 4 to 14 depths on from the crest's start (x0 = 0.6 m); the crest passes the last
    // at about 1.3 s, half its height 0.25 s later.
    let xs = [1.0, 1.2, 1.4, 1.6, 1.8, 2.0];
    let sets = ["gauges.x=[1.0, 1.2, 1.4, 1.6, 1.8, 2.0]", "run.t_end=1.65"];
    let (_, wave) = run(&dir.path().join("wave"), &sets);
    let still_sets = [sets[0], sets[1], "initial.wave=\"none\""];
    let (_, still) = run(&dir.path().join("still"), &still_sets);
    assert_eq!(wave.len(), still.len());
    let (a, d, g) = (0.015, 0.1, 9.81);
    let crests: Vec<(f64, f64)> = (1..=xs.len()).map(|k| crest(&wave, &still, k)).collect();
    eprintln!("crests (t_mid, height): {crests:?}");
    for (k, &(t, h)) in crests.iter().enumerate() {
        // Measured (2026-12-17): see docs/reports/validation.md, "Solitary wave".
        assert!(
            (0.70 * a..=1.05 * a).contains(&h),
            "WG{}: crest {h} m at {t} s, expected 0.70-1.05 A",
            k + 1
        );
    }
    // The least-squares celerity through the crest times.
    let n = xs.len() as f64;
    let (mx, mt) = (
        xs.iter().sum::<f64>() / n,
        crests.iter().map(|c| c.0).sum::<f64>() / n,
    );
    let sxt: f64 = xs
        .iter()
        .zip(&crests)
        .map(|(x, c)| (x - mx) * (c.0 - mt))
        .sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    let c = sxx / sxt;
    let c_ref = (g * (d + a)).sqrt();
    eprintln!("celerity {c} m/s, sqrt(g (D + A)) = {c_ref} m/s");
    assert!(
        (c / c_ref - 1.0).abs() < 0.05,
        "celerity {c} m/s against sqrt(g (D + A)) = {c_ref} m/s"
    );
    // Water started at rest with the wave's surface would split into two waves of half the
    // height at about sqrt(g D): the band and the celerity tell the two apart.
    assert!(c > 1.03 * (g * d).sqrt(), "faster than sqrt(g D): {c} m/s");
}

#[test]
fn the_resolved_case_repeats_a_solitary_run() {
    let dir = tempfile::tempdir().unwrap();
    let sets = ["run.max_steps=30".to_string(), "dx=0.02".to_string()];
    let case = load_case(&workspace_root().join("cases/solitary.toml"), &sets).unwrap();
    let a = dir.path().join("a");
    let first = run_case(&case, &opts(a.clone())).unwrap();
    let r = load_case(&a.join("case.resolved.toml"), &[]).unwrap();
    assert_eq!(r.initial, case.initial);
    let again = run_case(&r, &opts(dir.path().join("b"))).unwrap();
    assert_eq!(first.state_hash, again.state_hash);
    assert_eq!(first.get("effects"), again.get("effects"));
    // Water at rest is another run.
    let sets = [
        sets[0].clone(),
        sets[1].clone(),
        "initial.wave=\"none\"".into(),
    ];
    let still = load_case(&workspace_root().join("cases/solitary.toml"), &sets).unwrap();
    let s = run_case(&still, &opts(dir.path().join("c"))).unwrap();
    assert_ne!(first.state_hash, s.state_hash);
    assert!(first.get("particles").unwrap() > s.get("particles").unwrap());
}

#[test]
fn initial_wave_keys_are_checked() {
    let text = std::fs::read_to_string(workspace_root().join("cases/solitary.toml")).unwrap();
    let bad = |set: &str, key: &str| {
        let e = parse_case("solitary.toml", &text, None, &[set.to_string()])
            .and_then(|c| c.scene_config().map(|_| ()))
            .unwrap_err();
        assert_eq!(e.key, key, "{set}: {e}");
    };
    bad("initial.wave=\"cnoidal\"", "initial.wave");
    bad("initial.amplitude=0.06", "initial.amplitude");
    bad("initial.amplitude=-0.01", "initial.amplitude");
    bad("initial.x0=3.5", "initial.x0");
    bad("gauges.level=\"initial\"", "gauges.level");
    bad("gauges.detector=\"threshold\"", "gauges.detector");
    let e = parse_case(
        "solitary.toml",
        &text.replace("amplitude = 0.015", ""),
        None,
        &[],
    )
    .unwrap_err();
    assert_eq!(e.key, "initial.amplitude");
    let e = parse_case(
        "solitary.toml",
        &text,
        None,
        &[
            "plate.x0=0.0".into(),
            "plate.x1=0.2".into(),
            "plate.enabled=true".into(),
        ],
    )
    .and_then(|c| c.scene_config().map(|_| ()))
    .unwrap_err();
    assert_eq!(e.key, "initial.wave", "{e}");
}
