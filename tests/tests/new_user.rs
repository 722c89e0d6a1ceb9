//! What a new user meets first, through the command line: outputs that load as documented
//! (gauges.csv's header on its first line, summary.json with typed values), snapshots at an
//! interval, a help and a key table that list every case key, the resolved case before a run,
//! the run's log in its folder, the shipped cases by name, messages that say where a value
//! came from, and `sph measure`.

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

fn sph(args: &[&str]) -> Output {
    Command::new(sph_tests::sph_binary())
        .args(args)
        .output()
        .expect("sph runs")
}

fn ok(args: &[&str]) -> Output {
    let o = sph(args);
    assert!(
        o.status.success(),
        "sph {args:?}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The default scene made small: 1,000 particles, a tenth of a second.
const SMALL: [&str; 4] = ["--dx", "0.03", "--t-end", "0.1"];

fn small_run(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "--out", out.to_str().unwrap()];
    args.extend(SMALL);
    args.extend(extra);
    ok(&args)
}

#[test]
fn gauges_csv_starts_with_its_header_and_summary_json_is_typed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    small_run(&out, &["--quiet"]);
    // As pandas.read_csv reads it: the first line is the header.
    let mut r = csv::Reader::from_path(out.join("gauges.csv")).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(head[0], "t");
    assert_eq!(
        head[1..],
        (1..=8).map(|k| format!("WG{k}")).collect::<Vec<_>>()[..]
    );
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert!(rows.len() > 5);
    for row in &rows {
        for cell in row {
            cell.parse::<f64>()
                .unwrap_or_else(|_| panic!("`{cell}` is not a number"));
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(json["steps"].is_u64(), "{json}");
    assert_eq!(json["dx"].as_f64(), Some(0.03));
    assert!(json["amplitude_wg1"].is_f64());
    assert_eq!(json["case"], "fault_rupture");
    assert_eq!(json["gauge_level"], "initial");
    assert_eq!(json["gauge_eta"], "eta = y_surface(t) - y_surface(0)");
    assert_eq!(json["effects"]["shepard"], 10);
    assert_eq!(json["effects"]["hydrostatic_ghosts"], true);
    // summary.csv is still written, with the same keys in the same order.
    let csv_keys: Vec<String> = csv::Reader::from_path(out.join("summary.csv"))
        .unwrap()
        .records()
        .map(|r| r.unwrap()[0].to_string())
        .collect();
    let json_keys: Vec<String> = json.as_object().unwrap().keys().cloned().collect();
    assert_eq!(csv_keys, json_keys);
    let resolved = fs::read_to_string(out.join("case.resolved.toml")).unwrap();
    assert!(resolved.contains("level = \"initial\""), "{resolved}");
}

/// The rows of `snapshot_times.csv`: (stem, t).
fn snapshot_index(out: &Path) -> Vec<(String, f64)> {
    csv::Reader::from_path(out.join("snapshot_times.csv"))
        .unwrap()
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[0].to_string(), r[1].parse().unwrap())
        })
        .collect()
}

#[test]
fn snapshots_at_an_interval_start_at_t_zero_and_keep_the_list() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    small_run(
        &out,
        &[
            "--quiet",
            "--set",
            "run.snapshot_every=0.05",
            "--set",
            "run.snapshots=[0.07]",
        ],
    );
    let stems: Vec<String> = snapshot_index(&out).into_iter().map(|r| r.0).collect();
    assert_eq!(
        stems,
        [
            "snapshot_t0.000",
            "snapshot_t0.050",
            "snapshot_t0.070",
            "snapshot_t0.100"
        ]
    );
    assert_eq!(snapshot_index(&out)[0].1, 0.0, "the first frame is t = 0");
    let pvd = fs::read_to_string(out.join("snapshots.pvd")).unwrap();
    assert_eq!(pvd.matches("_fluid.vtp").count(), 4);
    let resolved = fs::read_to_string(out.join("case.resolved.toml")).unwrap();
    assert!(resolved.contains("snapshot_every = 0.05"), "{resolved}");
    // A bad interval names its key and the bound.
    let o = sph(&[
        "run",
        "--dx",
        "0.03",
        "--set",
        "run.snapshot_every=0",
        "--out",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("run.snapshot_every") && err.contains(">= 0.001 s"),
        "{err}"
    );
}
