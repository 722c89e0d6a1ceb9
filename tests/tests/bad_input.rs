//! Bad input through the real `sph` binary: exit status 2, a message on stderr that names the
//! file and the key (or line), no panic, and nothing written to the output folder.
//!
//! Every bad case file is a full copy of `cases/fault_rupture.toml` with one line changed, and
//! the shipped `plate_displacement.csv` is copied beside it unless the test is about the CSV.

use sph_tests::{cases_dir, workspace_root};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use tempfile::TempDir;

/// A refusal is a check of the input: it takes milliseconds. A run that was not refused is
/// killed after this long (so a regression fails instead of hanging).
const TIMEOUT: Duration = Duration::from_secs(300);

/// The `sph` binary of the profile these tests run under, built once.
fn sph() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let mut cmd = Command::new(env!("CARGO"));
        cmd.current_dir(workspace_root())
            .args(["build", "--quiet", "-p", "sph-host", "--bin", "sph"]);
        if !cfg!(debug_assertions) {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("cargo runs");
        assert!(status.success(), "cargo build -p sph-host failed: {status}");
        // This test binary is target/<profile>/deps/bad_input-<hash>; sph is in target/<profile>.
        let exe = std::env::current_exe().expect("test binary path");
        let dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("target/<profile>/deps");
        let bin = dir.join(format!("sph{}", std::env::consts::EXE_SUFFIX));
        assert!(bin.is_file(), "no sph binary at {}", bin.display());
        bin
    })
}

/// What a refused run left behind.
struct Refusal {
    stderr: String,
    elapsed: Duration,
}

/// Runs `sph run ARGS... --out DIR/out --quiet` and checks the contract of a refusal: status 2,
/// no panic, nothing on stdout, no output folder, and a message `error: FILE...: KEY: ...` on
/// stderr that names `file` and (unless empty) `key`, and holds every string of `extra`.
fn refused(dir: &Path, args: &[&str], file: &str, key: &str, extra: &[&str]) -> Refusal {
    let out = dir.join("out");
    let (so, se) = (dir.join("stdout.txt"), dir.join("stderr.txt"));
    // Build (once) before the clock starts: the guard below is against a hang, not a timing.
    let bin = sph();
    let start = Instant::now();
    let mut child = Command::new(bin)
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .stdin(Stdio::null())
        .stdout(fs::File::create(&so).unwrap())
        .stderr(fs::File::create(&se).unwrap())
        .spawn()
        .expect("sph starts");
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("sph run {args:?} still running after {TIMEOUT:?}: not refused");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let elapsed = start.elapsed();
    let stdout = fs::read_to_string(&so).unwrap();
    let stderr = fs::read_to_string(&se).unwrap();
    let ctx = format!("sph run {args:?}\nstatus {status}\nstderr:\n{stderr}\nstdout:\n{stdout}");
    assert!(!stderr.contains("panicked"), "panic: {ctx}");
    assert_eq!(status.code(), Some(2), "exit status: {ctx}");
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
    assert!(stdout.trim().is_empty(), "something on stdout: {ctx}");
    assert!(!out.exists(), "{} was created: {ctx}", out.display());
    Refusal { stderr, elapsed }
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
