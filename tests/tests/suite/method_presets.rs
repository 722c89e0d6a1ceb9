//! Method presets (`method = "wana2019" | "accurate"`): the paper's cases run as before under
//! the paper's preset, which is their numerics; a preset fills only what a case and `--set`
//! leave out; a bad method is refused naming the key; `sph new` starts on `accurate`.

use sph_host::case::catalog::CASES;
use sph_host::case::method;
use sph_host::case::origin::key_lines;
use sph_host::case::parse_case;
use sph_kernel::DensityFilter;
use std::process::Command;

/// The scene a case text resolves to, as text (every field of the kernel's configuration).
fn scene_of(name: &str, text: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let case = parse_case(name, text, Some(&sph_tests::cases_dir()), &sets)
        .unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
    format!("{:?}", case.scene_config().unwrap())
}

/// `text` without the lines that set any of `keys`.
fn without(text: &str, keys: &[&str]) -> String {
    let drop: Vec<usize> = key_lines(text)
        .into_iter()
        .filter(|(k, _)| keys.contains(&k.as_str()))
        .map(|(_, l)| l)
        .collect();
    text.lines()
        .enumerate()
        .filter(|(i, _)| !drop.contains(&(i + 1)))
        .map(|(_, l)| format!("{l}\n"))
        .collect()
}

#[test]
fn the_paper_cases_name_wana2019_and_it_is_their_numerics() {
    let wana = method::find("wana2019").unwrap();
    let keys: Vec<&str> = wana.values.iter().map(|(k, _)| *k).collect();
    let mut named = 0;
    for c in CASES {
        let table: toml::Table = c.text.parse().unwrap();
        if table.get("method").and_then(|m| m.as_str()) != Some("wana2019") {
            continue;
        }
        named += 1;
        let as_shipped = scene_of(c.name, c.text, &[]);
        // The label changes nothing: the case writes the preset's values or leaves the defaults.
        assert_eq!(
            as_shipped,
            scene_of(c.name, &without(c.text, &["method"]), &[]),
            "{}: method = \"wana2019\" changes the scene",
            c.name
        );
        // The preset alone gives the same numerics, where the case keeps to them (the dummy
        // ramp case writes its own walls).
        let own: Vec<&str> = key_lines(c.text)
            .iter()
            .filter(|(k, _)| k.starts_with("walls.method"))
            .filter(|_| c.name.contains("dummy"))
            .map(|_| "walls.method")
            .collect();
        let dropped: Vec<&str> = keys.iter().copied().filter(|k| !own.contains(k)).collect();
        assert_eq!(
            as_shipped,
            scene_of(c.name, &without(c.text, &dropped), &[]),
            "{}: the preset is not the numerics the case writes",
            c.name
        );
    }
    assert!(named >= 4, "the paper's cases name the preset ({named})");
}

const MINIMAL: &str = r#"
name = "m"
kind = "still_water"
method = "accurate"
dx = 0.02
[tank]
length = 1.0
height = 0.4
[fluid]
depth = 0.2
[run]
t_end = 0.1
"#;

#[test]
fn accurate_fills_what_the_case_leaves_out_and_yields_to_what_it_writes() {
    let c = parse_case("m.toml", MINIMAL, None, &[]).unwrap();
    assert_eq!(c.method, Some("accurate"));
    let cfg = c.scene_config().unwrap();
    assert_eq!(cfg.h_over_dx, 2.0);
    assert_eq!(cfg.density_filter, DensityFilter::Mls);
    assert_eq!(cfg.shepard_period, Some(10));
    let set = parse_case("m.toml", MINIMAL, None, &["h_over_dx=1.7".into()]).unwrap();
    let cfg = set.scene_config().unwrap();
    assert_eq!(cfg.h_over_dx, 1.7);
    assert_eq!(cfg.density_filter, DensityFilter::Mls);
    let written = MINIMAL.replace("dx = 0.02\n", "dx = 0.02\nh_over_dx = 1.5\n");
    let cfg_w = parse_case("m.toml", &written, None, &[]).unwrap();
    assert_eq!(cfg_w.scene_config().unwrap().h_over_dx, 1.5);
    // Without a method nothing is filled in: the defaults of the key table.
    let none = parse_case("m.toml", &without(MINIMAL, &["method"]), None, &[]).unwrap();
    assert_eq!(none.method, None);
    assert_ne!(none.scene_config().unwrap().h_over_dx, 2.0);
}

fn sph(args: &[&str]) -> std::process::Output {
    Command::new(sph_tests::sph_binary())
        .args(args)
        .output()
        .expect("sph runs")
}

#[test]
fn a_bad_method_is_refused_and_the_resolved_case_names_the_preset() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("m.toml");
    std::fs::write(&case, MINIMAL).unwrap();
    let c = case.to_str().unwrap();
    let o = sph(&["config", "show", c, "--set", "method=\"fast\""]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("method") && e.contains("wana2019") && e.contains("accurate"),
        "{e}"
    );
    let o = sph(&["config", "show", c]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(shown.contains("method = \"accurate\""), "{shown}");
    assert!(shown.contains("h_over_dx = 2.0"), "{shown}");
}

#[test]
fn sph_new_starts_on_the_accurate_preset() {
    let dir = tempfile::tempdir().unwrap();
    let new = dir.path().join("mine");
    let o = sph(&["new", new.to_str().unwrap(), "--from", "fault_rupture"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let case = new.join("fault_rupture.toml");
    let text = std::fs::read_to_string(&case).unwrap();
    assert!(text.contains("method = \"accurate\""), "{text}");
    let o = sph(&["config", "show", case.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(shown.contains("h_over_dx = 2.0"), "{shown}");
    assert!(shown.contains("method = \"mls\""), "{shown}");
    // Back to the paper's numerics with one key.
    let o = sph(&[
        "config",
        "show",
        case.to_str().unwrap(),
        "--set",
        "method=\"wana2019\"",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(shown.contains("h_over_dx = 1.5"), "{shown}");
}

#[test]
fn a_preset_named_over_keys_the_case_keeps_prints_a_note() {
    let propagation = sph_tests::cases_dir().join("propagation.toml");
    let p = propagation.to_str().unwrap();
    let o = sph(&["config", "show", p, "--set", "method=\"accurate\""]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = String::from_utf8_lossy(&o.stderr);
    let notes: Vec<&str> = e.lines().filter(|l| l.starts_with("note:")).collect();
    assert_eq!(notes.len(), 1, "{e}");
    assert!(
        notes[0].contains("\"accurate\"")
            && notes[0].contains("h_over_dx = 1.5 (the preset's 2.0)"),
        "{e}"
    );
    // shepard.period = 10 agrees with the preset; shepard.method is left to it.
    assert!(!notes[0].contains("shepard"), "{e}");
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(!shown.contains("note:"), "the note went to stdout: {shown}");
    assert!(shown.contains("h_over_dx = 1.5"), "{shown}");
    // The case as shipped keeps the paper's preset's values: no note; nor without a method,
    // nor for a case that writes the preset's own value.
    let dam_break = sph_tests::cases_dir().join("dam_break.toml");
    let dir = tempfile::tempdir().unwrap();
    let agrees = dir.path().join("m.toml");
    std::fs::write(
        &agrees,
        MINIMAL.replace("dx = 0.02\n", "dx = 0.02\nh_over_dx = 2\n"),
    )
    .unwrap();
    for args in [
        vec!["config", "show", p],
        vec![
            "config",
            "show",
            dam_break.to_str().unwrap(),
            "--set",
            "h_over_dx=2.0",
        ],
        vec!["config", "show", agrees.to_str().unwrap()],
    ] {
        let o = sph(&args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!e.contains("note:"), "{args:?}: {e}");
    }
    // `sph run` shares the path: the note once, before the run (stopped early).
    let out = dir.path().join("run");
    let o = sph(&[
        "run",
        p,
        "--set",
        "method=\"accurate\"",
        "--set",
        "run.max_steps=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    let notes = e
        .lines()
        .filter(|l| l.contains("h_over_dx = 1.5 (the preset's 2.0)"));
    assert_eq!(notes.count(), 1, "{e}");
}
