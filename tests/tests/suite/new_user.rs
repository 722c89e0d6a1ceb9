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

/// The keys of docs/reference/cases.md's key table (`provenance.*` aside).
fn documented_keys() -> Vec<String> {
    let doc =
        fs::read_to_string(sph_tests::workspace_root().join("docs/reference/cases.md")).unwrap();
    let table = doc
        .split("## Keys")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .unwrap();
    let mut keys = Vec::new();
    for row in table.lines().filter(|l| l.starts_with("| `")) {
        let cell = row.split('|').nth(1).unwrap();
        for k in cell.split(',') {
            let k = k.trim().trim_matches('`').to_string();
            if k != "provenance.*" {
                keys.push(k);
            }
        }
    }
    keys
}

#[test]
fn the_help_and_the_docs_list_every_key_of_the_schema() {
    let mut schema: Vec<String> = sph_host::case::schema::KEYS
        .iter()
        .map(|k| k.key.to_string())
        .collect();
    let mut doc = documented_keys();
    schema.sort();
    doc.sort();
    assert_eq!(
        doc, schema,
        "docs/reference/cases.md's key table against the schema"
    );
    let help = String::from_utf8(ok(&["run", "--help"]).stdout).unwrap();
    // The keys the README uses, and every other.
    for k in sph_host::case::schema::KEYS {
        assert!(
            help.contains(&format!("  {} ", k.key)),
            "--help lacks {}",
            k.key
        );
    }
    for k in [
        "shepard.method",
        "walls.edge_image",
        "gauges.level",
        "initial.wave",
    ] {
        assert!(help.contains(k), "{k}");
    }
}

#[test]
fn config_show_prints_the_resolved_case_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let o = ok(&["config", "show", "still_water", "--dx", "0.02"]);
    let text = String::from_utf8(o.stdout).unwrap();
    // A case file like any other, with the override and the default speed of sound.
    let case = sph_host::case::parse_case("shown.toml", &text, None, &[]).unwrap();
    assert_eq!(case.dx(), 0.02);
    assert!(text.contains("c_s = "), "{text}");
    assert!(text.contains("# shepard.method = shepard"), "{text}");
    assert!(text.contains("# run.max_estimated_steps = 1e7"), "{text}");
    // Nothing was run or written.
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    let o = sph(&["config", "show", "still_water", "--set", "cfl=2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("(--set cfl=2): cfl:"));
}

#[test]
fn the_run_log_keeps_what_the_run_printed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = small_run(&out, &[]);
    let log = fs::read_to_string(out.join("run.log")).unwrap();
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(log.starts_with("$ "), "{log}");
    // The start-up note with the effective spacing (--dx), not the default's.
    assert!(
        log.contains("No case given") && log.contains("dx = 0.03 m"),
        "{log}"
    );
    assert!(
        log.contains("warning: run.snapshots: no snapshot at 1"),
        "{log}"
    );
    assert!(log.contains("progress: t = "), "{log}");
    for line in stdout.lines() {
        assert!(log.contains(line), "run.log lacks `{line}`");
    }
    assert!(log.trim_end().ends_with("exit status: 0"), "{log}");
    // With --quiet the terminal gets the hash alone; the log still has the progress.
    let q = dir.path().join("quiet");
    small_run(&q, &["--quiet"]);
    let log = fs::read_to_string(q.join("run.log")).unwrap();
    assert!(
        log.contains("progress: t = ") && log.contains("state-hash: "),
        "{log}"
    );
}

#[test]
fn shipped_cases_run_by_name_from_anywhere_and_copy_into_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let here = |args: &[&str]| {
        let o = Command::new(sph_tests::sph_binary())
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8(o.stdout).unwrap()
    };
    let list = here(&["cases"]);
    for e in fs::read_dir(sph_tests::cases_dir()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        if let Some(stem) = name.strip_suffix(".toml") {
            assert!(
                list.lines().any(|l| l.starts_with(stem)),
                "{stem} in\n{list}"
            );
        }
    }
    let hash = |s: String| s.lines().last().unwrap().to_string();
    let small = ["--dx", "0.03", "--t-end", "0.05", "--quiet", "--out"];
    let by_name = hash(here(
        &[&["run", "fault_rupture"][..], &small, &["a"]].concat(),
    ));
    let as_readme = hash(here(
        &[&["run", "cases/fault_rupture.toml"][..], &small, &["b"]].concat(),
    ));
    here(&["new", "mine", "--from", "fault_rupture"]);
    assert!(dir.path().join("mine/plate_displacement.csv").is_file());
    // The copy starts on the accurate preset; one key takes it back to the paper's numerics.
    let paper = ["--set", "method=\"wana2019\""];
    let copy = hash(here(
        &[
            &["run", "mine/fault_rupture.toml"][..],
            &paper,
            &small,
            &["c"],
        ]
        .concat(),
    ));
    let repo = sph_tests::cases_dir().join("fault_rupture.toml");
    let repo = hash(here(
        &[&["run", repo.to_str().unwrap()][..], &small, &["d"]].concat(),
    ));
    assert_eq!(by_name, repo);
    assert_eq!(as_readme, repo);
    assert_eq!(copy, repo);
    // A folder that is not empty is refused; so is an unknown name.
    let o = Command::new(sph_tests::sph_binary())
        .args(["new", "mine"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = sph(&["run", "no_such_case"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("still_water"));
}

#[test]
fn messages_name_where_the_value_came_from_and_the_bound() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = sph(&[
        "run",
        sph_tests::cases_dir()
            .join("propagation.toml")
            .to_str()
            .unwrap(),
        "--dx",
        "0.02",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    for part in [
        "(--dx 0.02): dx:",
        "tank.height = 0.2 m is less than 8 h = 0.24",
        "expected dx < 0.01666",
    ] {
        assert!(err.contains(part), "`{part}` in {err}");
    }
    // A value from the file: its line.
    let text = fs::read_to_string(sph_tests::cases_dir().join("still_water.toml")).unwrap();
    let line = text.lines().position(|l| l.starts_with("cfl =")).unwrap() + 1;
    let case = dir.path().join("bad.toml");
    fs::write(&case, text.replace("cfl = 0.2 ", "cfl = 1.5 ")).unwrap();
    let o = sph(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("bad.toml line {line}: cfl:")),
        "{err}"
    );
    assert!(!out.exists());
}

/// The bodies of an SVG's `<text>` elements whose attributes contain `attr`.
fn texts<'a>(svg: &'a str, attr: &str) -> Vec<&'a str> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|t| {
            let (head, rest) = t.split_once('>')?;
            head.contains(attr)
                .then(|| rest.split("</text>").next().unwrap_or(""))
        })
        .collect()
}

#[test]
fn pictures_keep_units_label_what_they_draw_and_drop_no_point_silently() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    small_run(&a, &["--quiet", "--set", "run.snapshots=[0.05]"]);
    let mut args = vec!["run", "--quiet", "--out", b.to_str().unwrap()];
    args.extend(["--dx", "0.04", "--t-end", "0.1"]);
    ok(&args);
    // Gauge panels: every vertical label keeps its unit, however long the definition of eta.
    let svg = fs::read_to_string(a.join("gauges.svg")).unwrap();
    let y_labels = texts(&svg, "rotate(-90");
    assert_eq!(y_labels.len(), 8, "{svg}");
    for l in y_labels {
        assert!(l.ends_with("[m]"), "y label `{l}`");
    }
    // The vertical velocity: a diverging map (white at zero) over a range symmetric about 0.
    let vy = fs::read_to_string(a.join("snapshot_t0.050_vy.svg")).unwrap();
    assert!(
        vy.contains("stop-color=\"#f7f7f7\"") && vy.contains("#053061"),
        "diverging map"
    );
    let bar: Vec<&str> = texts(&vy, "text-anchor=\"start\"")
        .into_iter()
        .filter(|t| t.parse::<f64>().is_ok())
        .collect();
    let (lo, hi) = (bar[0], bar[bar.len() - 1]);
    assert_eq!(
        lo.parse::<f64>().unwrap(),
        -hi.parse::<f64>().unwrap(),
        "{bar:?}"
    );
    // sph compare: the curves are named by the settings in which the runs differ.
    let out = dir.path().join("c.svg");
    ok(&[
        "compare",
        out.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    let c = fs::read_to_string(&out).unwrap();
    assert!(c.contains("dx=0.03") && c.contains("dx=0.04"), "{c}");
    // sph pareto: each marker labelled with its point's settings; the front's entry only for
    // a drawn line; the point of error 0 (the reference) said, not silently dropped.
    let sweep = dir.path().join("sweep.csv");
    fs::write(
        &sweep,
        "point,dx,status,wall_s,err\n0,0.02,ok,1.5,0.1\n1,0.01,ok,6,0.04\n2,0.005,ok,30,0\n",
    )
    .unwrap();
    let p = dir.path().join("p.svg");
    let spec = format!("{}:err:still water", sweep.display());
    let o = ok(&["pareto", p.to_str().unwrap(), "--sweep", &spec]);
    let svg = fs::read_to_string(&p).unwrap();
    for label in ["dx=0.02", "dx=0.01", "Pareto front", "1 not drawn: error 0"] {
        assert!(svg.contains(label), "{label} in {svg}");
    }
    assert!(
        !svg.contains("dx=0.005"),
        "a point not drawn has no legend entry"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("dx=0.005"));
    fs::write(&sweep, "point,dx,status,wall_s,err\n0,0.02,ok,1.5,0.1\n").unwrap();
    ok(&["pareto", p.to_str().unwrap(), "--sweep", &spec]);
    let svg = fs::read_to_string(&p).unwrap();
    assert!(
        !svg.contains("Pareto front"),
        "one point draws no front line"
    );
}
