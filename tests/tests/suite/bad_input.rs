//! Bad input through the real `sph` binary: exit status 2, a message on stderr that names the
//! file and the key (or line), no panic, and nothing written to the output folder.
//!
//! Every bad case file is a full copy of `cases/fault_rupture.toml` with one line changed, and
//! the shipped `plate_displacement.csv` is copied beside it unless the test is about the CSV.

use sph_tests::cases_dir;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tempfile::TempDir;

/// A refusal is a check of the input: it takes milliseconds. A run that was not refused is
/// killed after this long (so a regression fails instead of hanging).
const TIMEOUT: Duration = Duration::from_secs(300);

/// The `sph` binary of the profile these tests run under.
fn sph() -> &'static Path {
    sph_tests::sph_binary()
}

/// What a refused run left behind.
struct Refusal {
    stderr: String,
    elapsed: Duration,
}

/// What a run of `sph` that should be refused did: its exit status, stdout and stderr, and a
/// description for failure messages. Checks the part of the contract common to every refusal:
/// no panic, status 2, nothing on stdout, no output folder `DIR/out`.
struct Outcome {
    stderr: String,
    elapsed: Duration,
    ctx: String,
}

/// Runs `sph SUB ARGS... --out DIR/out [EXTRA_ARGS]` with a guard against a hang and checks the
/// common contract (see [`Outcome`]).
fn refused_by(dir: &Path, sub: &str, args: &[&str], tail: &[&str]) -> Outcome {
    let out = dir.join("out");
    let (so, se) = (dir.join("stdout.txt"), dir.join("stderr.txt"));
    // Build (once) before the clock starts: the guard below is against a hang, not a timing.
    let bin = sph();
    let start = Instant::now();
    let mut child = Command::new(bin)
        .arg(sub)
        .args(args)
        .arg("--out")
        .arg(&out)
        .args(tail)
        .stdin(Stdio::null())
        .stdout(fs::File::create(&so).unwrap())
        .stderr(fs::File::create(&se).unwrap())
        .spawn()
        .expect("sph starts");
    let status = sph_tests::wait_or_kill(&mut child, start, TIMEOUT, Duration::from_millis(5))
        .unwrap_or_else(|| {
            panic!("sph {sub} {args:?} still running after {TIMEOUT:?}: not refused")
        });
    let elapsed = start.elapsed();
    let stdout = fs::read_to_string(&so).unwrap();
    let stderr = fs::read_to_string(&se).unwrap();
    let ctx = format!("sph {sub} {args:?}\nstatus {status}\nstderr:\n{stderr}\nstdout:\n{stdout}");
    assert!(!stderr.contains("panicked"), "panic: {ctx}");
    assert_eq!(status.code(), Some(2), "exit status: {ctx}");
    assert!(stdout.trim().is_empty(), "something on stdout: {ctx}");
    assert!(!out.exists(), "{} was created: {ctx}", out.display());
    Outcome {
        stderr,
        elapsed,
        ctx,
    }
}

/// Checks that a refusal's message is `error: FILE...: KEY: ...`, naming `file` and (unless
/// empty) `key`, and holds every string of `extra`.
fn names(o: Outcome, file: &str, key: &str, extra: &[&str]) -> Refusal {
    let Outcome {
        stderr,
        elapsed,
        ctx,
    } = o;
    assert!(
        stderr.starts_with(&format!("error: {file}")),
        "stderr does not name the file `{file}`: {ctx}"
    );
    if !key.is_empty() {
        let k = format!(": {key}: ");
        assert!(stderr.contains(&k), "stderr does not name `{key}`: {ctx}");
    }
    for n in extra {
        assert!(stderr.contains(n), "stderr does not say `{n}`: {ctx}");
    }
    Refusal { stderr, elapsed }
}

/// Runs `sph run ARGS... --out DIR/out --quiet` and checks the contract of a refusal: status 2,
/// no panic, nothing on stdout, no output folder, and a message `error: FILE...: KEY: ...` on
/// stderr that names `file` and (unless empty) `key`, and holds every string of `extra`.
fn refused(dir: &Path, args: &[&str], file: &str, key: &str, extra: &[&str]) -> Refusal {
    names(refused_by(dir, "run", args, &["--quiet"]), file, key, extra)
}

/// As [`refused`] for `sph sweep ARGS... --out DIR/out`.
fn sweep_refused(dir: &Path, args: &[&str], file: &str, key: &str, extra: &[&str]) -> Refusal {
    names(refused_by(dir, "sweep", args, &[]), file, key, extra)
}

/// A command-line usage error caught by clap (`sph run ARGS... --out DIR/out --quiet`): the
/// same contract, with clap's message `error: invalid value 'V' for '--OPT <OPT>'` naming
/// `option`.
fn usage_refused(dir: &Path, args: &[&str], option: &str) {
    let o = refused_by(dir, "run", args, &["--quiet"]);
    assert!(
        o.stderr.starts_with("error: ") && o.stderr.contains(&format!("'{option} <")),
        "stderr does not name the option `{option}`: {}",
        o.ctx
    );
}

/// The shipped case file's text.
fn shipped_case() -> String {
    fs::read_to_string(cases_dir().join("fault_rupture.toml")).unwrap()
}

/// The shipped displacement CSV's text.
fn shipped_csv() -> String {
    fs::read_to_string(cases_dir().join("plate_displacement.csv")).unwrap()
}

/// `text` with the one line that sets `key` (`key = ...`, comments kept out) replaced by
/// `new`. Returns the new text and the line's number (1-based).
fn with_line(text: &str, key: &str, new: &str) -> (String, usize) {
    let is_key = |l: &str| {
        let l = l.trim_start();
        l.strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with('='))
    };
    let hits: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| is_key(l))
        .map(|(k, _)| k)
        .collect();
    assert_eq!(hits.len(), 1, "`{key} =` is not on exactly one line");
    let lines: Vec<&str> = text
        .lines()
        .enumerate()
        .map(|(k, l)| if k == hits[0] { new } else { l })
        .collect();
    (lines.join("\n") + "\n", hits[0] + 1)
}

/// A temporary folder holding `case.toml` with `text` and, if `csv` is given, the motion CSV
/// `plate_displacement.csv` beside it. Returns the folder and the case path as a string.
fn folder(text: &str, csv: Option<&str>) -> (TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    fs::write(&case, text).unwrap();
    if let Some(csv) = csv {
        fs::write(dir.path().join("plate_displacement.csv"), csv).unwrap();
    }
    let case = case.to_str().expect("UTF-8 temp path").to_string();
    (dir, case)
}

/// A copy of the shipped case with one line changed, CSV beside it.
fn edited_case(key: &str, new: &str) -> (TempDir, String, usize) {
    let (text, line) = with_line(&shipped_case(), key, new);
    let (dir, case) = folder(&text, Some(&shipped_csv()));
    (dir, case, line)
}

#[test]
fn the_shipped_case_copied_to_a_folder_is_accepted_as_far_as_the_run() {
    // The control for every test below: an unchanged copy is not refused (it starts the
    // run: it is killed at once by a zero step limit).
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    let out = dir.path().join("out");
    let o = Command::new(sph())
        .args(["run", &case, "--set", "run.max_steps=0", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(out.join("summary.csv").is_file());
}

#[test]
fn a_plate_outside_the_tank_is_refused() {
    // tank.length = 5.5 m.
    let (dir, case, _) = edited_case("x1", "x1 = 6.0");
    refused(dir.path(), &[&case], &case, "plate.x1", &[]);
    let (dir, case, _) = edited_case("x0", "x0 = 5.6");
    refused(dir.path(), &[&case], &case, "plate.x0", &[]);
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "tank.length=0.5"],
        &case,
        "plate.x1",
        &[],
    );
}

#[test]
fn a_gauge_outside_the_tank_is_refused() {
    let (dir, case, _) = edited_case("x", "x = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 5.6]");
    refused(dir.path(), &[&case], &case, "gauges", &[]);
    let (dir, case, _) = edited_case("x", "x = [-0.1, 0.7]");
    refused(dir.path(), &[&case], &case, "gauges", &[]);
}

#[test]
fn a_zero_or_negative_dx_is_refused() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    for dx in ["0", "0.0", "-0.01", "-0"] {
        let opt = format!("--dx={dx}");
        refused(dir.path(), &[&case, &opt], "command line", "--dx", &[]);
        let set = format!("dx={dx}");
        refused(dir.path(), &[&case, "--set", &set], &case, "dx", &[]);
    }
    let (dir, case, _) = edited_case("dx", "dx = 0.0");
    refused(dir.path(), &[&case], &case, "dx", &[]);
}

#[test]
fn water_deeper_than_the_tank_is_refused() {
    // tank.height = 0.6 m.
    for depth in ["0.7", "0.6"] {
        let (dir, case, _) = edited_case("depth", &format!("depth = {depth}"));
        refused(dir.path(), &[&case], &case, "fluid.depth", &[]);
    }
}

#[test]
fn a_missing_displacement_csv_is_refused() {
    let (dir, case) = folder(&shipped_case(), None);
    refused(
        dir.path(),
        &[&case],
        &case,
        "plate.motion",
        &["plate_displacement.csv"],
    );
}

/// The shipped CSV with data row `row` (0-based, after the header) changed by `edit`; the
/// row's line number (1-based).
fn csv_with_row(row: usize, edit: impl Fn(&str, &str) -> String) -> (String, usize) {
    let text = shipped_csv();
    let lines: Vec<&str> = text.lines().collect();
    let header = lines
        .iter()
        .position(|l| l.trim() == "t,displacement")
        .expect("header");
    let k = header + 1 + row;
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    out[k] = edit(lines[k - 1], lines[k]);
    (out.join("\n") + "\n", k + 1)
}

#[test]
fn a_non_numeric_csv_cell_is_refused_naming_the_line() {
    let (csv, line) = csv_with_row(4, |_, this| {
        let t = this.split(',').next().unwrap();
        format!("{t},abc")
    });
    let (dir, case) = folder(&shipped_case(), Some(&csv));
    let name = dir.path().join("plate_displacement.csv");
    let r = refused(
        dir.path(),
        &[&case],
        name.to_str().unwrap(),
        &format!("line {line}"),
        &["abc"],
    );
    println!("{}", r.stderr.trim());
}

#[test]
fn a_csv_time_that_does_not_increase_is_refused_naming_the_line() {
    // Row 6 gets the time of row 5 (equal), then row 6 goes back in time.
    for back in [false, true] {
        let (csv, line) = csv_with_row(6, |prev, this| {
            let t_prev: f64 = prev.split(',').next().unwrap().parse().unwrap();
            let d = this.split(',').nth(1).unwrap();
            let t = if back { t_prev - 0.001 } else { t_prev };
            format!("{t},{d}")
        });
        let (dir, case) = folder(&shipped_case(), Some(&csv));
        let name = dir.path().join("plate_displacement.csv");
        let r = refused(
            dir.path(),
            &[&case],
            name.to_str().unwrap(),
            &format!("line {line}"),
            &[],
        );
        println!("{}", r.stderr.trim());
    }
}

#[test]
fn a_csv_with_fewer_than_two_rows_is_refused() {
    for csv in ["t,displacement\n0.0,0.0\n", "t,displacement\n", ""] {
        let (dir, case) = folder(&shipped_case(), Some(csv));
        let name = dir.path().join("plate_displacement.csv");
        refused(dir.path(), &[&case], name.to_str().unwrap(), "", &[]);
    }
}

#[test]
fn an_unknown_key_is_refused() {
    // A typo in the file, and one in --set: never a silent default.
    let (dir, case, _) = edited_case("length", "lenght = 5.5");
    refused(dir.path(), &[&case], &case, "tank.lenght", &[]);
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "tank.lenght=3.0"],
        &case,
        "tank.lenght",
        &[],
    );
    refused(
        dir.path(),
        &[&case, "--set", "viscosty.nu=1e-6"],
        &case,
        "viscosty",
        &[],
    );
}

#[test]
fn a_string_for_a_number_is_refused() {
    let (dir, case, _) = edited_case("dx", "dx = \"0.006\"");
    refused(dir.path(), &[&case], &case, "dx", &[]);
    let (dir, case, _) = edited_case("length", "length = \"long\"");
    refused(dir.path(), &[&case], &case, "tank.length", &[]);
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "fluid.depth=deep"],
        &case,
        "fluid.depth",
        &[],
    );
}

#[test]
fn a_toml_syntax_error_is_refused_naming_the_line() {
    let (dir, case, line) = edited_case("cfl", "cfl = = 0.2");
    refused(dir.path(), &[&case], &case, &format!("line {line}"), &[]);
    let (dir, case, line) = edited_case("name", "name = \"fault_rupture");
    refused(dir.path(), &[&case], &case, &format!("line {line}"), &[]);
}

#[test]
fn a_toml_error_at_the_start_of_a_line_names_that_line() {
    // A second `dx` (a realistic slip: a finer spacing added under the old one), and a line
    // that starts with the bad character. Both spans begin in column 1 of their line.
    let text = shipped_case();
    let (_, dx_line) = with_line(&text, "dx", "dx = 0.006");
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(dx_line, "dx = 0.003");
    let (dir, case) = folder(&(lines.join("\n") + "\n"), Some(&shipped_csv()));
    let line = dx_line + 1; // the second dx
    refused(
        dir.path(),
        &[&case],
        &case,
        &format!("line {line}"),
        &["duplicate"],
    );
    let (text, line) = with_line(&text, "cfl", "=cfl");
    let (dir, case) = folder(&text, Some(&shipped_csv()));
    refused(dir.path(), &[&case], &case, &format!("line {line}"), &[]);
}

#[test]
fn an_empty_case_file_is_refused() {
    let (dir, case) = folder("", Some(&shipped_csv()));
    refused(dir.path(), &[&case], &case, "", &["`name`"]);
}

#[test]
fn a_directory_as_the_case_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    fs::create_dir(&case).unwrap();
    let case = case.to_str().unwrap();
    refused(dir.path(), &[case], case, "", &["directory"]);
}

#[test]
fn binary_garbage_is_refused() {
    // Not UTF-8 (a fixed pseudo-random stream with 0xff bytes), and UTF-8 with control bytes.
    let mut x: u32 = 12345;
    let bytes: Vec<u8> = (0..4096)
        .map(|k| {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            if k % 97 == 0 {
                0xff
            } else {
                (x >> 16) as u8
            }
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    fs::write(&case, &bytes).unwrap();
    let case = case.to_str().unwrap();
    refused(dir.path(), &[case], case, "", &[]);
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    fs::write(&case, b"name = \"x\"\ndx = \x00\x01\x02\x7f\n").unwrap();
    let case = case.to_str().unwrap();
    refused(dir.path(), &[case], case, "line 2", &[]);
}

#[test]
fn a_non_finite_value_is_refused() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    for (set, key) in [
        ("cfl=nan", "cfl"),
        ("cfl=inf", "cfl"),
        ("dx=nan", "dx"),
        ("tank.length=inf", "tank.length"),
        ("fluid.depth=nan", "fluid.depth"),
        ("viscosity.nu=inf", "viscosity.nu"),
        ("gravity=-inf", "gravity"),
        ("gauges.x=[0.6, nan]", "gauges"),
        ("run.t_end=inf", "run.t_end"),
    ] {
        refused(dir.path(), &[&case, "--set", set], &case, key, &[]);
    }
    for dx in ["NaN", "inf"] {
        refused(
            dir.path(),
            &[&case, "--dx", dx],
            "command line",
            "--dx",
            &[],
        );
    }
    refused(
        dir.path(),
        &[&case, "--t-end", "nan"],
        "command line",
        "--t-end",
        &[],
    );
    let (dir, case, _) = edited_case("cfl", "cfl = nan");
    refused(dir.path(), &[&case], &case, "cfl", &[]);
}

#[test]
fn a_dx_too_fine_for_memory_is_refused_before_allocating() {
    // 5.5 m x 0.3 m at dx = 1e-5 m: 1.65e10 particles. Refused by a check of the sizes, in
    // about the time it takes to start the process.
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    for args in [
        vec![case.as_str(), "--dx", "1e-5"],
        vec![case.as_str(), "--set", "dx=1e-5"],
        vec![case.as_str(), "--dx", "1e-9"],
    ] {
        let r = refused(dir.path(), &args, &case, "dx", &[]);
        println!("{args:?}: refused in {:?}: {}", r.elapsed, r.stderr.trim());
        // Refused by the size checks (particle count or memory), which run before anything
        // is allocated; no timing is asserted (the machine is shared).
        assert!(
            r.stderr.contains("at most 1e8 particles")
                || r.stderr.contains("at most 5e7 cells")
                || r.stderr.contains("GiB"),
            "not refused by a size check: {}",
            r.stderr
        );
    }
}

#[test]
fn an_absurdly_fine_dx_is_refused_not_a_panic() {
    // The lattice counts saturate at usize::MAX and their product wraps to 1, the grid's cell
    // count wraps too, so the scene passes the size checks and Simulation::new indexes past
    // its one-particle buffer.
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    for dx in ["1e-20", "1e-300", "5e-324"] {
        refused(dir.path(), &[&case, "--dx", dx], &case, "dx", &[]);
    }
}

#[test]
fn an_output_path_that_is_a_file_is_refused_and_left_alone() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    let file = dir.path().join("not_a_dir");
    fs::write(&file, "keep me").unwrap();
    let o = Command::new(sph())
        .args(["run", &case, "--quiet", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--out") && stderr.contains("not_a_dir"),
        "{stderr}"
    );
    assert_eq!(fs::read_to_string(&file).unwrap(), "keep me");
}

#[test]
fn an_array_where_a_number_is_expected_is_refused() {
    let (dir, case, _) = edited_case("cfl", "cfl = [0.2]");
    refused(dir.path(), &[&case], &case, "cfl", &["sequence"]);
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "tank.length=[5.5]"],
        &case,
        "tank.length",
        &[],
    );
}

#[test]
fn a_number_where_an_array_is_expected_is_refused() {
    let (dir, case, _) = edited_case("x", "x = 0.7");
    refused(dir.path(), &[&case], &case, "gauges.x", &["sequence"]);
    let (dir, case, _) = edited_case("snapshots", "snapshots = 1.0");
    refused(dir.path(), &[&case], &case, "run.snapshots", &["sequence"]);
}

#[test]
fn a_string_in_an_array_of_numbers_is_refused_naming_the_element() {
    let (dir, case, _) = edited_case("x", "x = [0.6, \"0.7\"]");
    refused(dir.path(), &[&case], &case, "gauges.x[1]", &[]);
    let (dir, case, _) = edited_case("snapshots", "snapshots = [\"1.0\"]");
    refused(dir.path(), &[&case], &case, "run.snapshots[0]", &[]);
}

#[test]
fn a_wrong_type_for_a_boolean_or_a_file_name_is_refused() {
    let (dir, case, _) = edited_case("hydrostatic_correction", "hydrostatic_correction = \"yes\"");
    refused(
        dir.path(),
        &[&case],
        &case,
        "walls.hydrostatic_correction",
        &["boolean"],
    );
    let (dir, case, _) = edited_case("motion", "motion = 3");
    refused(dir.path(), &[&case], &case, "plate.motion", &["string"]);
}

#[test]
fn a_zero_or_negative_viscosity_is_refused() {
    for nu in ["0.0", "-1.0e-6"] {
        let (dir, case, _) = edited_case("nu", &format!("nu = {nu}"));
        refused(dir.path(), &[&case], &case, "viscosity.nu", &[]);
    }
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    for alpha in ["0", "-0.05"] {
        let a = format!("viscosity.alpha={alpha}");
        refused(
            dir.path(),
            &[&case, "--set", "viscosity.model=artificial", "--set", &a],
            &case,
            "viscosity.alpha",
            &[],
        );
    }
}

#[test]
fn artificial_viscosity_without_alpha_is_refused() {
    let (dir, case, _) = edited_case("model", "model = \"artificial\"");
    refused(
        dir.path(),
        &[&case],
        &case,
        "viscosity.alpha",
        &["required"],
    );
}

#[test]
fn an_unknown_precision_is_refused() {
    let (dir, case, _) = edited_case("precision", "precision = \"f16\"");
    refused(dir.path(), &[&case], &case, "precision", &["f16"]);
}

#[test]
fn an_unknown_viscosity_model_is_refused() {
    let (dir, case, _) = edited_case("model", "model = \"turbulent\"");
    refused(dir.path(), &[&case], &case, "viscosity.model", &["laminar"]);
}

#[test]
fn an_unknown_wall_method_is_refused() {
    // `method =` is on two lines (the numerics preset and the walls'): edit the walls'.
    let text = shipped_case().replacen("method = \"ghost\"", "method = \"magic\"", 1);
    assert_ne!(text, shipped_case());
    let (dir, case) = folder(&text, Some(&shipped_csv()));
    refused(dir.path(), &[&case], &case, "walls.method", &["ghost"]);
}

#[test]
fn an_unknown_integrator_scheme_is_refused() {
    let (dir, case, _) = edited_case("scheme", "scheme = \"rk4\"");
    refused(
        dir.path(),
        &[&case],
        &case,
        "integrator.scheme",
        &["verlet"],
    );
    let (dir, case, _) = edited_case("euler_every", "euler_every = 0");
    refused(dir.path(), &[&case], &case, "integrator.euler_every", &[]);
}

#[test]
fn an_unknown_kind_is_refused() {
    let (dir, case, _) = edited_case("kind", "kind = \"tsunami\"");
    refused(dir.path(), &[&case], &case, "kind", &["fault_rupture"]);
}

#[test]
fn an_unusable_case_name_is_refused() {
    // The name is the default output folder out/NAME/ and a cell of summary.csv: an empty
    // name would write into out/ itself, `../x` outside it.
    for name in ["\"\"", "\"..\"", "\"../elsewhere\"", "\"a,b\""] {
        let (dir, case, _) = edited_case("name", &format!("name = {name}"));
        refused(dir.path(), &[&case], &case, "name", &[]);
    }
}

#[test]
fn a_set_without_an_equals_sign_or_a_key_is_refused() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "dx"],
        "--set",
        "dx",
        &["KEY=VALUE"],
    );
    refused(
        dir.path(),
        &[&case, "--set", "=0.01"],
        "--set",
        "=0.01",
        &[],
    );
    refused(
        dir.path(),
        &[&case, "--set", "tank.=3"],
        "--set",
        "tank.",
        &[],
    );
}

#[test]
fn a_set_below_a_key_that_is_not_a_table_is_refused() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "dx.fine=0.01"],
        "--set",
        "dx.fine",
        &["not a table"],
    );
}

#[test]
fn a_set_with_an_unparsable_value_is_refused() {
    // Not TOML: taken as a string, which a number key refuses.
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    for v in ["dx=[0.01", "dx=", "dx=0.01.5", "cfl=0,2"] {
        let key = v.split('=').next().unwrap();
        refused(dir.path(), &[&case, "--set", v], &case, key, &[]);
    }
}

#[test]
fn a_non_numeric_option_value_is_a_usage_error_naming_the_option() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    usage_refused(dir.path(), &[&case, "--dx", "abc"], "--dx");
    usage_refused(dir.path(), &[&case, "--dx", ""], "--dx");
    usage_refused(dir.path(), &[&case, "--t-end", "soon"], "--t-end");
    usage_refused(dir.path(), &[&case, "--threads", "two"], "--threads");
    usage_refused(dir.path(), &[&case, "--threads", "1.5"], "--threads");
    usage_refused(
        dir.path(),
        &[&case, "--checkpoint-every", "often"],
        "--checkpoint-every",
    );
}

#[test]
fn a_negative_option_value_as_a_separate_word_names_the_option() {
    // `--dx -0.01` (not `--dx=-0.01`): clap took `-0` for a flag and never named --dx.
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--dx", "-0.01"],
        "command line",
        "--dx",
        &["-0.01"],
    );
    refused(
        dir.path(),
        &[&case, "--t-end", "-1"],
        "command line",
        "--t-end",
        &[],
    );
    usage_refused(dir.path(), &[&case, "--threads", "-1"], "--threads");
    usage_refused(
        dir.path(),
        &[&case, "--checkpoint-every", "-5"],
        "--checkpoint-every",
    );
}

#[test]
fn zero_threads_or_a_zero_checkpoint_period_is_refused() {
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--threads", "0"],
        "command line",
        "--threads",
        &[],
    );
    refused(
        dir.path(),
        &[&case, "--checkpoint-every", "0"],
        "command line",
        "--checkpoint-every",
        &[],
    );
}

#[test]
fn a_float_too_large_for_f64_is_refused_naming_the_line() {
    // TOML refuses 1e400 (it overflows f64) as a syntax error of its line.
    let (dir, case, line) = edited_case("dx", "dx = 1e400");
    refused(
        dir.path(),
        &[&case],
        &case,
        &format!("line {line}"),
        &["overflow"],
    );
    let (dir, case, line) = edited_case("t_end", "t_end = 1e400");
    refused(dir.path(), &[&case], &case, &format!("line {line}"), &[]);
    // From --set it is not TOML, so it is a string, which dx refuses.
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(dir.path(), &[&case, "--set", "dx=1e400"], &case, "dx", &[]);
}

#[test]
fn an_integer_too_large_is_refused() {
    // Beyond i64: a TOML error of the line; beyond u32: the key's range.
    let (dir, case, line) = edited_case("euler_every", "euler_every = 99999999999999999999999");
    refused(dir.path(), &[&case], &case, &format!("line {line}"), &[]);
    let (dir, case, _) = edited_case("period", "period = 99999999999");
    refused(dir.path(), &[&case], &case, "shepard.period", &["u32"]);
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "run.max_steps=99999999999999999999999"],
        &case,
        "run.max_steps",
        &[],
    );
}

#[test]
fn a_huge_tank_is_refused_by_the_size_check() {
    for length in ["1e30", "1e308"] {
        let (dir, case, _) = edited_case("length", &format!("length = {length}"));
        refused(dir.path(), &[&case], &case, "dx", &["5e7 cells"]);
    }
}

#[test]
fn a_nan_or_inf_in_the_csv_is_refused_naming_the_line() {
    for (col, v) in [
        (1, "nan"),
        (1, "inf"),
        (1, "1e400"),
        (0, "NaN"),
        (0, "-inf"),
    ] {
        let (csv, line) = csv_with_row(3, |_, this| {
            let mut cells: Vec<&str> = this.split(',').collect();
            cells[col] = v;
            cells.join(",")
        });
        let (dir, case) = folder(&shipped_case(), Some(&csv));
        let name = dir.path().join("plate_displacement.csv");
        refused(
            dir.path(),
            &[&case],
            name.to_str().unwrap(),
            &format!("line {line}"),
            &["finite"],
        );
    }
}

#[test]
fn binary_garbage_in_the_csv_is_refused() {
    // Not UTF-8: the case names the CSV through plate.motion.
    let mut bytes = b"t,displacement\n0.0,0.0\n".to_vec();
    bytes.extend((0..2048u32).map(|k| (k.wrapping_mul(2_654_435_761) >> 24) as u8 | 0x80));
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    fs::write(&case, shipped_case()).unwrap();
    fs::write(dir.path().join("plate_displacement.csv"), &bytes).unwrap();
    let case = case.to_str().unwrap();
    refused(
        dir.path(),
        &[case],
        case,
        "plate.motion",
        &["plate_displacement.csv", "UTF-8"],
    );
    // UTF-8 with control bytes in a cell: the line of the cell.
    let (dir, case) = folder(
        &shipped_case(),
        Some("t,displacement\n0.0,0.0\n1.0,\u{0}\u{1}\u{7f}\n"),
    );
    let name = dir.path().join("plate_displacement.csv");
    refused(dir.path(), &[&case], name.to_str().unwrap(), "line 3", &[]);
}

#[test]
fn a_directory_as_the_csv_is_refused() {
    let (dir, case) = folder(&shipped_case(), None);
    fs::create_dir(dir.path().join("plate_displacement.csv")).unwrap();
    refused(
        dir.path(),
        &[&case],
        &case,
        "plate.motion",
        &["plate_displacement.csv", "directory"],
    );
}

#[test]
fn a_csv_with_a_wrong_header_or_column_count_is_refused_naming_the_line() {
    for (csv, line) in [
        ("time,disp\n0,0\n1,0\n", 1),
        ("t,displacement\n0,0,0\n1,0\n", 2),
        ("t,displacement\n0,0\n1\n", 3),
    ] {
        let (dir, case) = folder(&shipped_case(), Some(csv));
        let name = dir.path().join("plate_displacement.csv");
        refused(
            dir.path(),
            &[&case],
            name.to_str().unwrap(),
            &format!("line {line}"),
            &[],
        );
    }
}

#[test]
fn a_csv_displacement_out_of_range_is_refused() {
    // A pit deeper than the water (the shipped case's depth is 0.3 m), and a rise through the
    // water surface.
    for csv in [
        "t,displacement\n0,0\n1,-0.5\n",
        "t,displacement\n0,0\n1,0.5\n",
    ] {
        let (dir, case) = folder(&shipped_case(), Some(csv));
        refused(dir.path(), &[&case], &case, "plate.motion", &[]);
    }
}

#[test]
fn a_negative_shepard_period_is_refused() {
    let (dir, case, _) = edited_case("period", "period = -10");
    refused(dir.path(), &[&case], &case, "shepard.period", &[]);
    let (dir, case, _) = edited_case("period", "period = 2.5");
    refused(dir.path(), &[&case], &case, "shepard.period", &[]);
}

#[test]
fn a_cfl_of_zero_or_above_one_is_refused() {
    for cfl in ["0.0", "-0.2", "1.01", "5"] {
        let (dir, case, _) = edited_case("cfl", &format!("cfl = {cfl}"));
        refused(dir.path(), &[&case], &case, "cfl", &["(0, 1]"]);
    }
}

#[test]
fn h_over_dx_out_of_range_is_refused() {
    for h in ["0.0", "0.5", "3.5", "-1.5"] {
        let (dir, case, _) = edited_case("h_over_dx", &format!("h_over_dx = {h}"));
        refused(dir.path(), &[&case], &case, "h_over_dx", &[]);
    }
}

#[test]
fn inverted_or_malformed_density_bounds_are_refused() {
    for b in ["[1.25, 0.8]", "[0.8, 0.9]", "[0.0, 1.25]", "[0.8]", "0.8"] {
        let (dir, case, _) =
            edited_case("gravity", &format!("gravity = 9.81\ndensity_bounds = {b}"));
        refused(dir.path(), &[&case], &case, "density_bounds", &[]);
    }
}

#[test]
fn a_plate_with_x1_not_above_x0_is_refused() {
    let (dir, case, _) = edited_case("x1", "x1 = 0.0");
    refused(dir.path(), &[&case], &case, "plate.x1", &[]);
    let (dir, case) = folder(&shipped_case(), Some(&shipped_csv()));
    refused(
        dir.path(),
        &[&case, "--set", "plate.x0=0.4", "--set", "plate.x1=0.3"],
        &case,
        "plate.x1",
        &[],
    );
}

#[test]
fn a_zero_tank_is_refused() {
    let (dir, case, _) = edited_case("length", "length = 0.0");
    refused(dir.path(), &[&case], &case, "tank.length", &[]);
    let (dir, case, _) = edited_case("height", "height = 0.0");
    refused(dir.path(), &[&case], &case, "tank.height", &[]);
    let (dir, case, _) = edited_case("length", "length = -5.5");
    refused(dir.path(), &[&case], &case, "tank.length", &[]);
}

#[test]
fn a_zero_gauge_interval_is_refused() {
    for i in ["0.0", "-0.01", "1e-9"] {
        let (dir, case, _) = edited_case("interval", &format!("interval = {i}"));
        refused(dir.path(), &[&case], &case, "gauges.interval", &[]);
    }
}

#[test]
fn a_zero_or_negative_end_time_is_refused() {
    for t in ["0.0", "-1.0"] {
        let (dir, case, _) = edited_case("t_end", &format!("t_end = {t}"));
        refused(dir.path(), &[&case], &case, "run.t_end", &[]);
    }
}

#[test]
fn a_negative_snapshot_time_is_refused() {
    let (dir, case, _) = edited_case("snapshots", "snapshots = [1.0, -0.5]");
    refused(dir.path(), &[&case], &case, "run.snapshots", &[]);
    let (dir, case, _) = edited_case("snapshots", "snapshots = [nan]");
    refused(dir.path(), &[&case], &case, "run.snapshots", &[]);
}

/// A temporary folder with a copy of `cases/still_water.toml` and the sweep file `sweep.toml`
/// holding `text`. Returns the folder and the sweep path as a string.
fn sweep_folder(text: &str) -> (TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    fs::copy(
        cases_dir().join("still_water.toml"),
        dir.path().join("still_water.toml"),
    )
    .unwrap();
    let sweep = dir.path().join("sweep.toml");
    fs::write(&sweep, text).unwrap();
    let sweep = sweep.to_str().expect("UTF-8 temp path").to_string();
    (dir, sweep)
}

const SWEEP_HEAD: &str = "base = \"still_water.toml\"\nset = [\"run.t_end=0.01\"]\n";

#[test]
fn a_sweep_with_an_unknown_key_is_refused() {
    let (dir, sweep) = sweep_folder(&format!("{SWEEP_HEAD}jobs = 2\n[grid]\ndx = [0.03]\n"));
    sweep_refused(
        dir.path(),
        &[&sweep],
        &sweep,
        "jobs",
        &["base, set or grid"],
    );
    // A grid key the case does not know: charged to the grid key of the sweep file.
    let (dir, sweep) = sweep_folder(&format!("{SWEEP_HEAD}[grid]\n\"tank.lenght\" = [1.0]\n"));
    sweep_refused(
        dir.path(),
        &[&sweep],
        &sweep,
        "grid.tank.lenght",
        &["lenght"],
    );
}

#[test]
fn a_sweep_grid_value_of_the_wrong_type_is_refused() {
    for (grid, key) in [
        ("dx = [\"fine\"]", "grid.dx"),
        ("dx = [[0.03]]", "grid.dx"),
        ("\"shepard.period\" = [-1]", "grid.shepard.period"),
        ("dx = 0.03", "grid.dx"),
        ("dx = []", "grid.dx"),
    ] {
        let (dir, sweep) = sweep_folder(&format!("{SWEEP_HEAD}[grid]\n{grid}\n"));
        sweep_refused(dir.path(), &[&sweep], &sweep, key, &[]);
    }
    let (dir, sweep) = sweep_folder(&format!("{SWEEP_HEAD}grid = 3\n"));
    sweep_refused(dir.path(), &[&sweep], &sweep, "grid", &[]);
}

#[test]
fn a_sweep_with_a_bad_set_or_base_is_refused() {
    for (text, key) in [
        (
            "base = \"still_water.toml\"\nset = \"run.t_end=0.01\"\n[grid]\ndx = [0.03]\n",
            "set",
        ),
        (
            "base = \"still_water.toml\"\nset = [\"run.t_end=-1\"]\n[grid]\ndx = [0.03]\n",
            "set",
        ),
        ("base = 3\n[grid]\ndx = [0.03]\n", "base"),
        ("[grid]\ndx = [0.03]\n", "base"),
    ] {
        let (dir, sweep) = sweep_folder(text);
        sweep_refused(dir.path(), &[&sweep], &sweep, key, &[]);
    }
}

#[test]
fn a_sweep_syntax_error_is_refused_naming_the_line() {
    let (dir, sweep) = sweep_folder(&format!("{SWEEP_HEAD}[grid\ndx = [0.03]\n"));
    sweep_refused(dir.path(), &[&sweep], &sweep, "line 3", &["TOML"]);
    let (dir, sweep) = sweep_folder(&format!("{SWEEP_HEAD}[grid]\ndx = [0.03,\n"));
    sweep_refused(dir.path(), &[&sweep], &sweep, "line 4", &[]);
}

#[test]
fn an_empty_or_binary_sweep_file_is_refused() {
    let (dir, sweep) = sweep_folder("");
    sweep_refused(dir.path(), &[&sweep], &sweep, "base", &["missing"]);
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.toml");
    fs::write(&sweep, [0xffu8, 0xfe, 0x00, 0x80, 0x81]).unwrap();
    let sweep = sweep.to_str().unwrap();
    sweep_refused(dir.path(), &[sweep], sweep, "", &["UTF-8"]);
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.toml");
    fs::create_dir(&sweep).unwrap();
    let sweep = sweep.to_str().unwrap();
    sweep_refused(dir.path(), &[sweep], sweep, "", &["directory"]);
}
