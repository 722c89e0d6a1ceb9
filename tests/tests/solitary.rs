//! The solitary-wave initial condition (`[initial] wave = "solitary"`, cases/solitary.toml):
//! at 10 particles per depth the crest keeps its height and travels at the solitary wave's
//! celerity over the first depths; the case keys are checked; the resolved case repeats the run.

use sph_host::case::{load_case, parse_case};
use sph_host::run::{run_case, RunOptions};
use sph_tests::workspace_root;
use std::path::{Path, PathBuf};

fn opts(out: PathBuf) -> RunOptions {
    RunOptions {
        out,
        threads: 1,
        quiet: true,
        force: true,
        write_files: true,
        checkpoint_every: None,
        resume: None,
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
        .skip(2)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (outcome.state_hash, rows)
}

/// Crest (time, height) of gauge `g` in `wave` less the still control `still`.
fn crest(wave: &[Vec<f64>], still: &[Vec<f64>], g: usize) -> (f64, f64) {
    let net: Vec<f64> = wave.iter().zip(still).map(|(a, b)| a[g] - b[g]).collect();
    let k = (0..net.len())
        .max_by(|&a, &b| net[a].total_cmp(&net[b]))
        .unwrap();
    assert!(
        k > 0 && k + 1 < net.len(),
        "WG{g}: the crest inside the record"
    );
    let (ym, y0, yp) = (net[k - 1], net[k], net[k + 1]);
    let s = 0.5 * (ym - yp) / (ym - 2.0 * y0 + yp);
    let dt = wave[1][0] - wave[0][0];
    (wave[k][0] + s * dt, y0)
}

#[test]
fn a_coarse_solitary_wave_keeps_its_crest_and_celerity_over_six_depths() {
    let dir = tempfile::tempdir().unwrap();
    // Gauges 2, 4 and 6 depths on from the crest's start (x0 = 0.6 m); the crest passes the last
    // at about 0.56 s.
    let sets = ["gauges.x=[0.8, 1.0, 1.2]", "run.t_end=0.7"];
    let (_, wave) = run(&dir.path().join("wave"), &sets);
    let still_sets = [sets[0], sets[1], "initial.wave=\"none\""];
    let (_, still) = run(&dir.path().join("still"), &still_sets);
    assert_eq!(wave.len(), still.len());
    let (a, d, g) = (0.015, 0.1, 9.81);
    let crests: Vec<(f64, f64)> = (1..=3).map(|k| crest(&wave, &still, k)).collect();
    for (k, &(t, h)) in crests.iter().enumerate() {
        // Measured (2026-12-17): 0.83, 0.80, 0.79 A.
        assert!(
            (0.70 * a..=1.0 * a).contains(&h),
            "WG{}: crest {h} m at {t} s, expected 0.70-1.0 A",
            k + 1
        );
    }
    let c = 0.4 / (crests[2].0 - crests[0].0);
    let c_ref = (g * (d + a)).sqrt();
    // Measured (2026-12-17): 1.040 c_ref... see docs/validation.md.
    assert!(
        (c / c_ref - 1.0).abs() < 0.03,
        "celerity {c} m/s against sqrt(g (D + A)) = {c_ref} m/s"
    );
    // At rest it would be a still tank (the control), at c = sqrt(g D) far slower: the test
    // tells the two apart.
    assert!(c > 1.02 * (g * d).sqrt(), "faster than sqrt(g D): {c} m/s");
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
