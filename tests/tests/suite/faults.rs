//! Faults around a run, through the real `sph` binary: two runs into one folder, a folder left
//! by a killed run, changed snapshot lists and end times on resume, colliding snapshot names,
//! SIGINT/SIGTERM/SIGHUP, unwritable folders, closed or full stdout and stderr, planted
//! symlinks, stale temporary files, inputs that are not regular files or are huge, scenes that
//! can never finish, exit statuses when outputs fail after a numerical failure, a folder
//! replaced while a run writes into it, a folder reused by another run (its files listed in
//! its manifest), a forgotten `--resume`, sweeps that are signalled, locked, or hold points of
//! another solver, memory and thread limits, `nohup`, and damaged or foreign checkpoints
//! (docs/reports/reliability.md lists the promises these tests hold the program to).
//!
//! The scene is the still-water tank, small: `dx = 0.02` runs 0.3 s in well under a second,
//! `dx = 0.01` runs 0.4 s in a few seconds (long enough to be signalled part way).

use sph_tests::cases_dir;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// A run that should finish (or be refused) is killed after this long.
const TIMEOUT: Duration = Duration::from_secs(120);

/// The `sph` binary of the profile these tests run under.
fn sph() -> &'static Path {
    sph_tests::sph_binary()
}

fn still_water() -> String {
    cases_dir().join("still_water.toml").display().to_string()
}

/// `sph run still_water.toml --threads 1 --quiet ARGS...`.
fn run_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(sph());
    c.arg("run")
        .arg(still_water())
        .args(["--threads", "1"])
        .args(args)
        .stdin(Stdio::null());
    c
}

/// What a finished `sph` did.
struct Done {
    status: ExitStatus,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

impl Done {
    fn code(&self) -> Option<i32> {
        self.status.code()
    }
    fn hash(&self) -> String {
        self.stdout
            .lines()
            .find_map(|l| l.strip_prefix("state-hash: "))
            .unwrap_or_else(|| panic!("no state hash in stdout: {}", self.stdout))
            .to_string()
    }
}

/// Waits for `child` (killing it after [`TIMEOUT`]), its output captured in `dir`.
fn wait(mut child: Child, so: &Path, se: &Path, start: Instant) -> Done {
    let status = sph_tests::wait_or_kill(&mut child, start, TIMEOUT, Duration::from_millis(20))
        .unwrap_or_else(|| panic!("sph did not finish within {TIMEOUT:?}"));
    Done {
        status,
        stdout: fs::read_to_string(so).unwrap_or_default(),
        stderr: fs::read_to_string(se).unwrap_or_default(),
        elapsed: start.elapsed(),
    }
}

/// Starts `cmd` with stdout and stderr to files `dir/NAME.out`, `dir/NAME.err`.
fn spawn(mut cmd: Command, dir: &Path, name: &str) -> (Child, PathBuf, PathBuf, Instant) {
    let (so, se) = (
        dir.join(format!("{name}.out")),
        dir.join(format!("{name}.err")),
    );
    let _ = sph();
    let start = Instant::now();
    let child = cmd
        .stdout(fs::File::create(&so).unwrap())
        .stderr(fs::File::create(&se).unwrap())
        .spawn()
        .expect("sph starts");
    (child, so, se, start)
}

fn run(cmd: Command, dir: &Path, name: &str) -> Done {
    let (c, so, se, start) = spawn(cmd, dir, name);
    wait(c, &so, &se, start)
}

fn summary(dir: &Path) -> String {
    fs::read_to_string(dir.join("summary.csv")).unwrap_or_default()
}

/// Sends `sig` (INT, TERM, HUP, KILL) to a child this test started.
fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(child.id().to_string())
        .status()
        .expect("kill runs");
    assert!(ok.success(), "kill -{sig} failed");
}

/// Waits until `cond` holds (or panics after [`TIMEOUT`]).
fn wait_until(what: &str, cond: impl Fn() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(start.elapsed() < TIMEOUT, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

const LONG: [&str; 4] = ["--set", "dx=0.01", "--t-end", "0.4"];
const SHORT: [&str; 4] = ["--set", "dx=0.02", "--t-end", "0.3"];

// 1. Two runs into one folder.
#[test]
fn a_second_run_into_a_locked_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    let mut a = run_cmd(&LONG);
    a.args(["--out", o]);
    let (child, so, se, start) = spawn(a, tmp.path(), "a");
    // The record is written under the lock, before the first step.
    wait_until("the first run's record", || out.join("run.csv").exists());
    let mut b = run_cmd(&["--set", "dx=0.02", "--t-end", "0.05", "--out", o]);
    b.arg("--quiet");
    let second = run(b, tmp.path(), "b");
    let first = wait(child, &so, &se, start);
    assert_eq!(first.code(), Some(0), "first run: {}", first.stderr);
    assert_eq!(
        second.code(),
        Some(2),
        "second run into the same folder: {}",
        second.stderr
    );
    assert!(
        second.stderr.contains("another sph run"),
        "{}",
        second.stderr
    );
    // The folder holds the first run's result, whole.
    let s = summary(&out);
    assert!(s.contains("\ndx,0.01\n") && s.contains("status,ok"), "{s}");
}

#[test]
fn a_folder_replaced_under_a_running_run_gets_none_of_its_files() {
    // The folder is removed (here: renamed away) and made again while the run writes into
    // it, as `rm -rf out && mkdir out` or a second run's cleanup would; the run's lock is on
    // the old folder, so files written by path would land in a folder it does not hold.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut a = run_cmd(&LONG);
    a.args(["--out", out.to_str().unwrap(), "--quiet"]);
    let (child, so, se, start) = spawn(a, tmp.path(), "a");
    wait_until("the run's record", || out.join("run.csv").exists());
    fs::rename(&out, tmp.path().join("moved")).unwrap();
    fs::create_dir(&out).unwrap();
    let done = wait(child, &so, &se, start);
    assert_eq!(done.code(), Some(1), "{}", done.stderr);
    assert!(
        done.stderr.contains("removed or replaced"),
        "{}",
        done.stderr
    );
    let left: Vec<_> = fs::read_dir(&out).unwrap().collect();
    assert!(left.is_empty(), "the new folder got {left:?}");
}

#[test]
fn a_folder_lock_excludes_a_second_holder_and_temporaries_are_unique() {
    let tmp = tempfile::tempdir().unwrap();
    let l1 = sph_host::output::io::FolderLock::try_new(tmp.path()).unwrap();
    assert!(l1.is_some());
    assert!(sph_host::output::io::FolderLock::try_new(tmp.path())
        .unwrap()
        .is_none());
    drop(l1);
    // Freed once dropped. Not at once, though: a child that another test thread is forking at
    // this moment holds a copy of the folder's descriptor (and so its lock) until its exec
    // closes it, so wait for the release instead of asserting it on the first try.
    wait_until("the dropped lock's release", || {
        sph_host::output::io::FolderLock::try_new(tmp.path())
            .unwrap()
            .is_some()
    });
    // A failed write leaves nothing behind (10), and no fixed `<file>.tmp` name is used (1, 9).
    let p = tmp.path().join("x.csv");
    let e = sph_host::output::io::write_atomic_with(&p, |w| {
        w.write_all(b"half")?;
        Err(std::io::Error::other("disk full"))
    });
    assert!(e.is_err());
    let left: Vec<_> = fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    fs::write(tmp.path().join("x.csv.tmp"), "planted").unwrap();
    sph_host::output::io::write_atomic(&p, b"whole").unwrap();
    assert_eq!(fs::read_to_string(&p).unwrap(), "whole");
    assert_eq!(
        fs::read_to_string(tmp.path().join("x.csv.tmp")).unwrap(),
        "planted"
    );
}

// 2. A folder killed mid-run is protected.
#[test]
fn a_killed_runs_folder_refuses_another_case_and_other_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    let mut a = run_cmd(&LONG);
    a.args(["--out", o, "--checkpoint-every", "20"]);
    let (child, ..) = spawn(a, tmp.path(), "a");
    let ck = out.join("checkpoint.bin");
    wait_until("a checkpoint", || ck.exists());
    signal(&child, "KILL");
    let mut child = child;
    child.wait().unwrap();
    assert!(!out.join("summary.csv").exists());
    let before = fs::read(&ck).unwrap();
    // Another case (another name).
    let mut b = run_cmd(&["--set", "name=other", "--set", "dx=0.02", "--t-end", "0.05"]);
    b.args(["--out", o, "--quiet"]);
    let d = run(b, tmp.path(), "b");
    assert_eq!(d.code(), Some(2), "another case: {}", d.stderr);
    assert!(d.stderr.contains("still_water"), "{}", d.stderr);
    // The same case with other settings would overwrite the checkpoint.
    let mut c = run_cmd(&[
        "--set",
        "dx=0.02",
        "--t-end",
        "0.05",
        "--checkpoint-every",
        "1",
    ]);
    c.args(["--out", o, "--quiet"]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(2), "other settings: {}", d.stderr);
    assert!(d.stderr.contains("checkpoint"), "{}", d.stderr);
    assert_eq!(fs::read(&ck).unwrap(), before, "checkpoint overwritten");
    // Resuming it is fine, and --force overrides.
    let mut r = run_cmd(&LONG);
    r.args(["--out", o, "--quiet", "--resume", ck.to_str().unwrap()]);
    assert_eq!(run(r, tmp.path(), "r").code(), Some(0));
}

/// A checkpoint at t of about 0.15 s (dx = 0.02) in `dir/ck` with snapshots at `snaps`.
fn checkpoint_at_015(dir: &Path, snaps: &str) -> PathBuf {
    let out = dir.join("ck");
    let mut c = run_cmd(&[
        "--set",
        "dx=0.02",
        "--t-end",
        "0.15",
        "--set",
        snaps,
        "--checkpoint-every",
        "1",
        "--quiet",
    ]);
    c.args(["--out", out.to_str().unwrap()]);
    let d = run(c, dir, "ck");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    out.join("checkpoint.bin")
}

// 3. A resume with a changed snapshot list.
#[test]
fn a_resume_with_a_new_snapshot_list_writes_the_uninterrupted_snapshots() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = checkpoint_at_015(tmp.path(), "run.snapshots=[0.05, 0.1]");
    let snaps = "run.snapshots=[0.05, 0.1, 0.2, 0.25]";
    // Uninterrupted, with all four.
    let full = tmp.path().join("full");
    let mut f = run_cmd(&[
        "--set", "dx=0.02", "--t-end", "0.3", "--set", snaps, "--quiet",
    ]);
    f.args(["--out", full.to_str().unwrap()]);
    let df = run(f, tmp.path(), "full");
    assert_eq!(df.code(), Some(0), "{}", df.stderr);
    // Resumed with the later two added: both written, equal to the uninterrupted run's.
    let res = tmp.path().join("res");
    let mut r = run_cmd(&[
        "--set", "dx=0.02", "--t-end", "0.3", "--set", snaps, "--quiet",
    ]);
    r.args([
        "--out",
        res.to_str().unwrap(),
        "--resume",
        ck.to_str().unwrap(),
    ]);
    let dr = run(r, tmp.path(), "res");
    assert_eq!(dr.code(), Some(0), "{}", dr.stderr);
    assert_eq!(dr.hash(), df.hash());
    for name in ["snapshot_t0.200.csv", "snapshot_t0.250.csv"] {
        let a = fs::read(full.join(name)).unwrap();
        let b = fs::read(res.join(name)).unwrap_or_else(|_| panic!("{name} not written"));
        assert!(a == b, "{name} differs from the uninterrupted run's");
    }
    // A listed time passed before the checkpoint and never written: refused, nothing named
    // for 0.1 s holding a later state.
    let res2 = tmp.path().join("res2");
    let mut r = run_cmd(&["--set", "dx=0.02", "--t-end", "0.3", "--quiet"]);
    r.args(["--set", "run.snapshots=[0.12]"]);
    r.args([
        "--out",
        res2.to_str().unwrap(),
        "--resume",
        ck.to_str().unwrap(),
    ]);
    let d = run(r, tmp.path(), "res2");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("run.snapshots"), "{}", d.stderr);
    assert!(!res2.join("snapshot_t0.120.csv").exists());
}

// 4. Snapshot names that collide.
#[test]
fn snapshot_times_with_one_file_name_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = run_cmd(&SHORT);
    c.args(["--set", "run.snapshots=[0.1000, 0.1004]", "--quiet"]);
    c.args(["--out", out.to_str().unwrap()]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(
        d.stderr.contains("run.snapshots") && d.stderr.contains("snapshot_t0.100"),
        "{}",
        d.stderr
    );
    assert!(!out.exists(), "a refused run wrote {}", out.display());
}

// 5. A resume with an end time before the checkpoint.
#[test]
fn a_resume_ending_before_its_checkpoint_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = checkpoint_at_015(tmp.path(), "run.snapshots=[]");
    let out = tmp.path().join("r");
    let mut r = run_cmd(&["--set", "dx=0.02", "--t-end", "0.05", "--quiet"]);
    r.args([
        "--out",
        out.to_str().unwrap(),
        "--resume",
        ck.to_str().unwrap(),
    ]);
    let d = run(r, tmp.path(), "r");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("--t-end"), "{}", d.stderr);
    assert!(!out.exists());
}

// 6. Signals: checkpoint, summary, the resume command, 128 + the signal; the resume gives the
// uninterrupted run's hash bit for bit.
#[test]
fn sigint_sigterm_sighup_write_a_checkpoint_that_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    let mut f = run_cmd(&LONG);
    f.args(["--quiet", "--out", full.to_str().unwrap()]);
    let df = run(f, tmp.path(), "full");
    assert_eq!(df.code(), Some(0), "{}", df.stderr);
    for (sig, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let out = tmp.path().join(sig);
        let mut c = run_cmd(&LONG);
        c.args(["--out", out.to_str().unwrap()]);
        let (child, so, se, start) = spawn(c, tmp.path(), sig);
        // Part way: after the first progress line (stderr is a file: a line every 5 %).
        wait_until("a progress line", || {
            fs::read_to_string(&se).is_ok_and(|s| s.contains("progress:"))
        });
        signal(&child, sig);
        let d = wait(child, &so, &se, start);
        assert_eq!(d.code(), Some(code), "SIG{sig}: {}", d.stderr);
        let s = summary(&out);
        assert!(s.contains("status,interrupted"), "SIG{sig}: {s}");
        let ck = out.join("checkpoint.bin");
        assert!(ck.exists(), "SIG{sig}: no checkpoint");
        let line = d
            .stderr
            .lines()
            .find_map(|l| l.strip_prefix("resume with: "))
            .unwrap_or_else(|| panic!("SIG{sig}: no resume command in {}", d.stderr));
        assert!(line.contains("--resume"), "{line}");
        let mut r = run_cmd(&LONG);
        r.args(["--quiet", "--out", out.to_str().unwrap()]);
        r.args(["--resume", ck.to_str().unwrap()]);
        let dr = run(r, tmp.path(), &format!("{sig}-resumed"));
        assert_eq!(dr.code(), Some(0), "{}", dr.stderr);
        assert_eq!(dr.hash(), df.hash(), "SIG{sig}: resumed run differs");
        assert!(summary(&out).contains("status,ok"));
    }
}

#[test]
fn a_second_signal_ends_the_run_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = run_cmd(&LONG);
    c.args(["--out", out.to_str().unwrap()]);
    let (child, so, se, start) = spawn(c, tmp.path(), "c");
    wait_until("a progress line", || {
        fs::read_to_string(&se).is_ok_and(|s| s.contains("progress:"))
    });
    // Two signals delivered together (stopped, both pending, then continued): the first asks
    // for a checkpoint, the second ends the process before it can write anything.
    signal(&child, "STOP");
    signal(&child, "INT");
    signal(&child, "TERM");
    signal(&child, "CONT");
    let d = wait(child, &so, &se, start);
    assert!(
        matches!(d.code(), Some(130 | 143)),
        "exit {:?}: {}",
        d.code(),
        d.stderr
    );
    assert!(
        !out.join("summary.csv").exists(),
        "the second signal let the run write its summary"
    );
    assert!(
        d.stderr.contains("without writing a checkpoint"),
        "the second signal said nothing: {}",
        d.stderr
    );
}

#[test]
fn checkpoints_by_simulated_time_and_by_wall_clock() {
    let tmp = tempfile::tempdir().unwrap();
    // By simulated time: every 0.05 s, the last one at or after 0.1 s of a run to 0.12 s.
    let a = tmp.path().join("a");
    let mut c = run_cmd(&["--set", "dx=0.02", "--t-end", "0.12", "--quiet"]);
    c.args(["--checkpoint-every-t", "0.05", "--out", a.to_str().unwrap()]);
    let d = run(c, tmp.path(), "a");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    let ck = a.join("checkpoint.bin");
    assert!(ck.exists());
    let mut full = run_cmd(&SHORT);
    full.args([
        "--quiet",
        "--out",
        tmp.path().join("full").to_str().unwrap(),
    ]);
    let df = run(full, tmp.path(), "full");
    let mut r = run_cmd(&SHORT);
    r.args(["--quiet", "--out", tmp.path().join("r").to_str().unwrap()]);
    r.args(["--resume", ck.to_str().unwrap()]);
    let dr = run(r, tmp.path(), "r");
    assert_eq!(dr.code(), Some(0), "{}", dr.stderr);
    assert_eq!(dr.hash(), df.hash());
    // By wall clock: a checkpoint appears while the run goes on.
    let b = tmp.path().join("b");
    let mut c = run_cmd(&LONG);
    c.args(["--quiet", "--checkpoint-every-wall", "0.2"]);
    c.args(["--out", b.to_str().unwrap()]);
    let (child, so, se, start) = spawn(c, tmp.path(), "b");
    wait_until("a wall-clock checkpoint", || {
        b.join("checkpoint.bin").exists()
    });
    let running = !b.join("summary.csv").exists();
    let d = wait(child, &so, &se, start);
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(running, "the checkpoint came only at the end");
}

/// A folder this process cannot write into (root writes into a mode-0555 folder, so then a
/// sysfs folder), or `None` when there is none.
fn unwritable_folder(tmp: &Path) -> Option<PathBuf> {
    let ro = tmp.join("ro");
    fs::create_dir(&ro).unwrap();
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
    if fs::write(ro.join("probe"), "x").is_err() {
        return Some(ro);
    }
    let _ = fs::remove_file(ro.join("probe"));
    let sys = PathBuf::from("/sys/kernel");
    (sys.is_dir() && fs::write(sys.join("sph-probe"), "x").is_err()).then_some(sys)
}

// 7. An unwritable folder is found before the first step.
#[test]
fn an_unwritable_folder_is_refused_before_the_first_step() {
    let tmp = tempfile::tempdir().unwrap();
    let Some(ro) = unwritable_folder(tmp.path()) else {
        eprintln!("no unwritable folder on this machine: skipped");
        return;
    };
    // A run of minutes if it started.
    let mut c = run_cmd(&["--set", "dx=0.005", "--t-end", "2", "--quiet"]);
    c.args(["--out", ro.to_str().unwrap()]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(1), "{}", d.stderr);
    assert!(
        d.stderr.contains("cannot write into the folder"),
        "{}",
        d.stderr
    );
    assert!(d.elapsed < Duration::from_secs(10), "took {:?}", d.elapsed);
}

// 8. Closed or full stdout and stderr.
#[test]
fn closed_or_full_stdout_and_stderr_never_stop_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    // Closed pipes: both read ends dropped at once (`| true`, `| head`).
    let out = tmp.path().join("closed");
    let mut c = run_cmd(&SHORT);
    c.args(["--out", out.to_str().unwrap()]);
    let mut child = c
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "closed pipes");
    assert!(summary(&out).contains("status,ok"));
    // A pipe closed after two lines (`2>&1 | head -2`).
    let out = tmp.path().join("head");
    let mut c = run_cmd(&SHORT);
    c.args(["--out", out.to_str().unwrap()]);
    let mut child = c
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut err = child.stderr.take().unwrap();
    let mut buf = [0u8; 64];
    let _ = err.read(&mut buf);
    drop(err);
    assert_eq!(
        child.wait().unwrap().code(),
        Some(0),
        "stderr closed part way"
    );
    assert!(summary(&out).contains("status,ok"));
    // Full: /dev/full.
    if Path::new("/dev/full").exists() {
        let out = tmp.path().join("full");
        let mut c = run_cmd(&SHORT);
        c.args(["--out", out.to_str().unwrap()]);
        let full = || {
            fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap()
        };
        let status = c.stdout(full()).stderr(full()).status().unwrap();
        assert_eq!(status.code(), Some(0), "/dev/full");
        assert!(summary(&out).contains("status,ok"));
    }
}

// 9. Planted symlinks at temporary names.
#[test]
fn a_symlink_planted_at_a_temporary_name_is_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    let victim = tmp.path().join("victim.txt");
    fs::write(&victim, "precious").unwrap();
    for name in ["summary.csv.tmp", "checkpoint.bin.tmp", "run.csv.tmp"] {
        std::os::unix::fs::symlink(&victim, out.join(name)).unwrap();
    }
    let mut c = run_cmd(&SHORT);
    c.args([
        "--quiet",
        "--checkpoint-every",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert_eq!(fs::read_to_string(&victim).unwrap(), "precious");
    assert!(summary(&out).contains("status,ok"));
}

// 10. Stale temporaries of a killed run are cleared by the next run in the folder.
#[test]
fn stale_temporaries_are_cleared_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    let stale = [
        "summary.csv.4242-0.sph-tmp",
        "snapshot_t0.100.csv.4242-3.sph-tmp",
        "checkpoint.bin.tmp",
    ];
    for s in stale {
        fs::write(out.join(s), "half").unwrap();
    }
    fs::write(out.join("notes.tmp"), "the user's").unwrap();
    let mut c = run_cmd(&SHORT);
    c.args(["--quiet", "--out", out.to_str().unwrap()]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    for s in stale {
        assert!(!out.join(s).exists(), "{s} left");
    }
    assert!(
        out.join("notes.tmp").exists(),
        "a file not of sph's naming was removed"
    );
    let names: Vec<String> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(!names.iter().any(|n| n.ends_with(".sph-tmp")), "{names:?}");
}

// 11. Inputs that are not regular files, or too large.
#[test]
fn devices_fifos_huge_and_sparse_inputs_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let refused = |args: &[&str], name: &str, what: &str| {
        let mut c = Command::new(sph());
        c.arg("run").args(args).arg("--quiet").stdin(Stdio::null());
        c.args(["--out", tmp.path().join(name).to_str().unwrap()]);
        let d = run(c, tmp.path(), name);
        assert_eq!(d.code(), Some(2), "{what}: {}", d.stderr);
        assert!(
            d.elapsed < Duration::from_secs(20),
            "{what}: took {:?}",
            d.elapsed
        );
        assert!(!tmp.path().join(name).exists(), "{what}: wrote its folder");
        d
    };
    refused(&["/dev/zero"], "zero", "/dev/zero as the case");
    let fifo = tmp.path().join("fifo");
    let ok = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(ok.success());
    let f = fifo.to_str().unwrap();
    let d = refused(&[f], "fifo-case", "a FIFO as the case");
    assert!(d.stderr.contains("not a regular file"), "{}", d.stderr);
    let sw = still_water();
    refused(
        &[&sw, "--resume", f],
        "fifo-ckpt",
        "a FIFO as the checkpoint",
    );
    // A case file of 17 MiB.
    let big = tmp.path().join("big.toml");
    let mut text = fs::read_to_string(cases_dir().join("still_water.toml")).unwrap();
    text.push_str(&"#".repeat(17 << 20));
    fs::write(&big, text).unwrap();
    refused(&[big.to_str().unwrap()], "big", "a 17 MiB case file");
    // A real checkpoint's header, then 20 GiB of holes.
    let ck = checkpoint_at_015(tmp.path(), "run.snapshots=[]");
    let sparse = tmp.path().join("sparse.bin");
    fs::copy(&ck, &sparse).unwrap();
    let file = fs::OpenOptions::new().write(true).open(&sparse).unwrap();
    file.set_len(20 << 30).unwrap();
    let d = refused(
        &[
            &sw,
            "--set",
            "dx=0.02",
            "--resume",
            sparse.to_str().unwrap(),
        ],
        "sparse",
        "a 20 GiB sparse checkpoint",
    );
    assert!(d.stderr.contains("expected"), "{}", d.stderr);
    assert!(
        d.elapsed < Duration::from_secs(5),
        "hashed it? {:?}",
        d.elapsed
    );
}

// 12. A scene that can never finish.
#[test]
fn a_scene_needing_too_many_steps_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    for (set, name) in [
        ("viscosity.nu=1e300", "nu"),
        ("run.max_estimated_steps=100", "cap"),
    ] {
        let out = tmp.path().join(name);
        let mut c = run_cmd(&["--set", "dx=0.02", "--set", set, "--quiet"]);
        c.args(["--out", out.to_str().unwrap()]);
        let d = run(c, tmp.path(), name);
        assert_eq!(d.code(), Some(2), "{set}: {}", d.stderr);
        assert!(d.stderr.contains("run.max_estimated_steps"), "{}", d.stderr);
        assert!(!out.exists());
    }
    // The limit is a key: raised, the same short run goes.
    let out = tmp.path().join("raised");
    let mut c = run_cmd(&SHORT);
    c.args(["--set", "run.max_estimated_steps=1e9", "--quiet"]);
    c.args(["--out", out.to_str().unwrap()]);
    assert_eq!(run(c, tmp.path(), "raised").code(), Some(0));
}

// 13. Exit statuses and messages.
#[test]
fn a_numerical_failure_keeps_status_3_when_its_outputs_fail() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // last_good.csv cannot be written: a folder stands at its name.
    fs::create_dir_all(out.join("last_good.csv")).unwrap();
    let mut c = run_cmd(&[
        "--set",
        "dx=0.02",
        "--set",
        "density_bounds=[0.9999, 1.0001]",
    ]);
    c.args(["--quiet", "--out", out.to_str().unwrap()]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(3), "{}", d.stderr);
    assert!(
        d.stderr.contains("numerical failure") && d.stderr.contains("last_good.csv"),
        "both errors reported: {}",
        d.stderr
    );
}

#[test]
fn output_errors_name_the_file_and_bad_paths_are_explained() {
    let tmp = tempfile::tempdir().unwrap();
    // A summary.csv that cannot be replaced (a folder at its name): the message names it.
    let out = tmp.path().join("out");
    fs::create_dir_all(out.join("summary.csv").join("x")).unwrap();
    let mut c = run_cmd(&SHORT);
    c.args(["--quiet", "--out", out.to_str().unwrap()]);
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(1), "{}", d.stderr);
    assert!(d.stderr.contains("summary.csv"), "{}", d.stderr);
    // A dangling --out symlink.
    let link = tmp.path().join("link");
    std::os::unix::fs::symlink(tmp.path().join("nowhere"), &link).unwrap();
    let mut c = run_cmd(&SHORT);
    c.args(["--quiet", "--out", link.to_str().unwrap()]);
    let d = run(c, tmp.path(), "d");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(
        d.stderr.contains("does not exist") && !d.stderr.contains("File exists"),
        "{}",
        d.stderr
    );
    // --threads above the cores: a warning.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let more = (cores + 1).to_string();
    let mut c = Command::new(sph());
    c.arg("run").arg(still_water()).args(SHORT);
    c.args(["--quiet", "--threads", &more]);
    c.args(["--out", tmp.path().join("t").to_str().unwrap()]);
    let d = run(c, tmp.path(), "t");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(
        d.stderr.contains(&format!("warning: --threads {more}")),
        "{}",
        d.stderr
    );
    // A speed of sound the fixed-point backend cannot hold is blamed on c_s.
    let mut c = run_cmd(&SHORT);
    c.args([
        "--set",
        "precision=\"fixed\"",
        "--set",
        "c_s=1e6",
        "--quiet",
    ]);
    c.args(["--out", tmp.path().join("cs").to_str().unwrap()]);
    let d = run(c, tmp.path(), "cs");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains(": c_s:"), "{}", d.stderr);
}

#[test]
fn compare_and_pareto_return_1_for_files_they_cannot_write() {
    let tmp = tempfile::tempdir().unwrap();
    let run_dir = tmp.path().join("r");
    fs::create_dir(&run_dir).unwrap();
    fs::write(run_dir.join("gauges.csv"), "t,WG1\n0,0\n0.01,0.001\n").unwrap();
    let blocked = tmp.path().join("file");
    fs::write(&blocked, "").unwrap();
    let svg = blocked.join("x.svg");
    let mut c = Command::new(sph());
    c.arg("compare")
        .arg(&svg)
        .arg(&run_dir)
        .args(["--gauge", "1"]);
    let d = run(c, tmp.path(), "compare");
    assert_eq!(d.code(), Some(1), "compare: {}", d.stderr);
    let sweep = tmp.path().join("sweep.csv");
    fs::write(&sweep, "point,wall_s,err\n0,1.0,0.1\n1,2.0,0.05\n").unwrap();
    let mut c = Command::new(sph());
    c.arg("pareto").arg(&svg);
    c.arg("--sweep").arg(format!("{}:err", sweep.display()));
    let d = run(c, tmp.path(), "pareto");
    assert_eq!(d.code(), Some(1), "pareto: {}", d.stderr);
    // Bad input stays 2.
    let mut c = Command::new(sph());
    c.arg("pareto").arg(tmp.path().join("p.svg"));
    c.arg("--sweep").arg(format!("{}:nosuch", sweep.display()));
    assert_eq!(run(c, tmp.path(), "pareto2").code(), Some(2));
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

// 14. A folder holds one run's files: a run with other outputs is refused, naming the earlier
// run's files; --force removes them (and never a file sph did not write).
#[test]
fn a_reused_folder_holds_the_files_of_one_run_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ss");
    let o = out.to_str().unwrap();
    let first = ["--set", "dx=0.02", "--t-end", "0.3", "--quiet"];
    let mut c = run_cmd(&first);
    c.args(["--set", "run.snapshots=[0.1, 0.2, 0.3]", "--out", o]);
    assert_eq!(run(c, tmp.path(), "a").code(), Some(0));
    assert!(fs::read_to_string(out.join("manifest.txt"))
        .unwrap()
        .contains("snapshot_t0.300.csv"));
    fs::write(out.join("notes.txt"), "the user's").unwrap();
    let second = ["--set", "dx=0.03", "--t-end", "0.15", "--quiet"];
    let snap = ["--set", "run.snapshots=[0.1]", "--out", o];
    let mut c = run_cmd(&second);
    c.args(snap);
    let d = run(c, tmp.path(), "b");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("snapshot_t0.200"), "{}", d.stderr);
    assert!(
        out.join("snapshot_t0.300.csv").exists(),
        "a refused run removed files"
    );
    let mut c = run_cmd(&second);
    c.args(snap).arg("--force");
    let d = run(c, tmp.path(), "c");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    let left = names(&out);
    assert!(
        !left.iter().any(|n| n.starts_with("snapshot_t0.2")),
        "{left:?}"
    );
    assert!(
        left.contains(&"snapshot_t0.100.csv".to_string()),
        "{left:?}"
    );
    assert!(left.contains(&"notes.txt".to_string()), "{left:?}");
    // The same run again needs no --force (it writes the same files).
    let mut c = run_cmd(&second);
    c.args(snap);
    assert_eq!(run(c, tmp.path(), "d").code(), Some(0));
    // Another case's folder with --force: nothing of the other case stays.
    let mut c = run_cmd(&["--set", "name=other", "--set", "dx=0.03", "--t-end", "0.05"]);
    c.args(["--quiet", "--force", "--out", o]);
    assert_eq!(run(c, tmp.path(), "e").code(), Some(0));
    let left = names(&out);
    assert!(
        !left.iter().any(|n| n.starts_with("snapshot_t")),
        "{left:?}"
    );
    assert!(summary(&out).contains("case,other"));
}

// 15. A forgotten --resume: refused with the resume command; --force keeps the checkpoint aside.
#[test]
fn a_forgotten_resume_is_refused_and_force_keeps_the_checkpoint_aside() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    let mut c = run_cmd(&LONG);
    c.args(["--out", o]);
    let (child, so, se, start) = spawn(c, tmp.path(), "a");
    wait_until("a progress line", || {
        fs::read_to_string(&se).is_ok_and(|s| s.contains("progress:"))
    });
    signal(&child, "TERM");
    assert_eq!(wait(child, &so, &se, start).code(), Some(143));
    let ck = out.join("checkpoint.bin");
    let before = fs::read(&ck).unwrap();
    let mut c = run_cmd(&LONG);
    c.args(["--out", o, "--quiet"]);
    let d = run(c, tmp.path(), "b");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(
        d.stderr.contains("resume with:") && d.stderr.contains("--resume"),
        "{}",
        d.stderr
    );
    assert_eq!(
        fs::read(&ck).unwrap(),
        before,
        "the checkpoint was overwritten"
    );
    // --force: the old checkpoint is kept aside until the new run writes one (killed before).
    let mut c = run_cmd(&LONG);
    c.args(["--out", o, "--quiet", "--force"]);
    let (mut child, ..) = spawn(c, tmp.path(), "c");
    let aside = out.join("checkpoint.previous.bin");
    wait_until("the checkpoint kept aside", || aside.exists());
    std::thread::sleep(Duration::from_millis(200));
    signal(&child, "KILL");
    child.wait().unwrap();
    assert_eq!(fs::read(&aside).unwrap(), before);
    let mut r = run_cmd(&["--set", "dx=0.01", "--t-end", "0.15", "--quiet"]);
    r.args(["--out", o, "--resume", aside.to_str().unwrap()]);
    let d = run(r, tmp.path(), "r");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(!aside.exists(), "kept after the new run finished");
}

/// A sweep file in `dir` over the still-water tank: `grid` lines under `[grid]`.
fn sweep_file(dir: &Path, set: &str, grid: &str) -> PathBuf {
    let p = dir.join("s.toml");
    let base = cases_dir().join("still_water.toml");
    fs::write(
        &p,
        format!(
            "base = {:?}\nset = [{set}]\n[grid]\n{grid}\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    p
}

fn sweep_cmd(file: &Path, out: &Path) -> Command {
    let mut c = Command::new(sph());
    c.arg("sweep").arg(file).arg("--out").arg(out);
    c.args(["--jobs", "1"]).stdin(Stdio::null());
    c
}

// 16. Sweep points and shards know which solver made them.
#[test]
fn sweeps_reuse_only_points_of_this_solver_and_merge_refuses_mixed_numerics() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(
        tmp.path(),
        "\"run.t_end=0.05\", \"dx=0.03\"",
        "\"integrator.scheme\" = [\"verlet\", \"euler\"]",
    );
    let out = tmp.path().join("sw");
    let d = run(sweep_cmd(&file, &out), tmp.path(), "a");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    let table = fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(table.lines().next().unwrap().contains("made_by"), "{table}");
    assert!(
        table.contains(",verlet,") && !table.contains("\"\"\""),
        "{table}"
    );
    assert!(table.contains("numerics"), "{table}");
    // Point 0 as an older binary would have left it.
    let p0 = out.join("points/0000");
    let rec = fs::read_to_string(p0.join("sweep-point.toml")).unwrap();
    let old: String = rec
        .lines()
        .filter(|l| !l.starts_with("made_by"))
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(p0.join("sweep-point.toml"), old + "\n").unwrap();
    let d = run(sweep_cmd(&file, &out), tmp.path(), "b");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(
        d.stderr.contains("1 run now, 1 already done"),
        "{}",
        d.stderr
    );
    // Its resolved case edited as an older commit's.
    let resolved = p0.join("case.resolved.toml");
    let text = fs::read_to_string(&resolved).unwrap();
    let text: String = text
        .lines()
        .map(|l| {
            if l.starts_with("numerics") {
                "numerics = 0"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&resolved, text).unwrap();
    let d = run(sweep_cmd(&file, &out), tmp.path(), "c");
    assert!(
        d.stderr.contains("1 run now, 1 already done"),
        "{}",
        d.stderr
    );
    assert!(d.stderr.contains("numerics 0"), "{}", d.stderr);
    // Shards, one of them of another numerics version: refused, unless asked for.
    let sh = tmp.path().join("sh");
    for i in ["1/2", "2/2"] {
        let mut c = sweep_cmd(&file, &sh);
        c.args(["--shard", i]);
        assert_eq!(run(c, tmp.path(), "s").code(), Some(0));
    }
    let m = sh.join("sweep.shard-2-of-2.manifest.toml");
    let text = fs::read_to_string(&m).unwrap();
    assert!(text.contains("numerics = "), "{text}");
    let text: String = text
        .lines()
        .map(|l| {
            if l.starts_with("numerics = ") {
                "numerics = 999"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    fs::write(&m, text).unwrap();
    let merge = |extra: &[&str]| {
        let mut c = Command::new(sph());
        c.args(["sweep", "merge"]).arg(&sh).args(extra);
        run(c, tmp.path(), "m")
    };
    let d = merge(&[]);
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("numerics 999"), "{}", d.stderr);
    let d = merge(&["--mixed-numerics"]);
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(
        d.stderr.contains("--mixed-numerics: merged"),
        "{}",
        d.stderr
    );
}

// 17. A sweep catches signals (a partial table, checkpoints that resume) and holds a lock.
#[test]
fn a_sweep_stops_on_a_signal_with_a_partial_table_and_refuses_a_second_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), "\"run.t_end=0.3\"", "dx = [0.01, 0.03]");
    let out = tmp.path().join("sw");
    let (child, so, se, start) = spawn(sweep_cmd(&file, &out), tmp.path(), "a");
    let p0 = out.join("points/0000");
    wait_until("the first point's record", || p0.join("run.csv").exists());
    let second = run(sweep_cmd(&file, &out), tmp.path(), "b");
    assert_eq!(second.code(), Some(2), "{}", second.stderr);
    assert!(
        second.stderr.contains("another sph sweep"),
        "{}",
        second.stderr
    );
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, "TERM");
    let d = wait(child, &so, &se, start);
    assert_eq!(d.code(), Some(143), "{}", d.stderr);
    assert!(d.stderr.contains("partial"), "{}", d.stderr);
    let table = fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(table.contains("interrupted"), "{table}");
    assert!(p0.join("checkpoint.bin").exists());
    let d = run(sweep_cmd(&file, &out), tmp.path(), "c");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(d.stderr.contains("2 ok"), "{}", d.stderr);
    assert!(!fs::read_to_string(out.join("sweep.csv"))
        .unwrap()
        .contains("interrupted"));
}

// 18. Memory and thread limits are checked before anything is written.
#[test]
fn memory_and_thread_limits_are_refused_before_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    for (ulimit, what) in [("-v 300000", "RLIMIT_AS"), ("-d 300000", "RLIMIT_DATA")] {
        let out = tmp.path().join(&what[7..]);
        let mut c = Command::new("sh");
        c.arg("-c").arg(format!(
            "ulimit {ulimit} && exec \"$0\" run \"$1\" --dx 3e-4 --t-end 0.0001 --threads 1 \
             --quiet --out \"$2\""
        ));
        c.arg(sph())
            .arg(still_water())
            .arg(&out)
            .stdin(Stdio::null());
        let d = run(c, tmp.path(), &what[7..]);
        assert_eq!(d.code(), Some(2), "{ulimit}: {}", d.stderr);
        assert!(
            d.stderr.contains(what) && d.stderr.contains("MiB"),
            "{}",
            d.stderr
        );
        assert!(!out.exists());
    }
    let out = tmp.path().join("threads");
    let mut c = Command::new(sph());
    c.arg("run").arg(still_water()).args(SHORT);
    c.args([
        "--quiet",
        "--threads",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let d = run(c, tmp.path(), "threads");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("--threads"), "{}", d.stderr);
    assert!(d.elapsed < Duration::from_secs(10), "took {:?}", d.elapsed);
    assert!(!out.exists());
}

// 19. A signal ignored at the start (nohup) stays ignored.
#[test]
fn a_sighup_ignored_by_nohup_stays_ignored() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = Command::new("sh");
    c.arg("-c").arg(
        "trap '' HUP; exec \"$0\" run \"$1\" --threads 1 --set dx=0.01 --t-end 0.4 --out \"$2\"",
    );
    c.arg(sph())
        .arg(still_water())
        .arg(&out)
        .stdin(Stdio::null());
    let (child, so, se, start) = spawn(c, tmp.path(), "c");
    wait_until("a progress line", || {
        fs::read_to_string(&se).is_ok_and(|s| s.contains("progress:"))
    });
    signal(&child, "HUP");
    let d = wait(child, &so, &se, start);
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(summary(&out).contains("status,ok"));
}

/// Plants folders at the temporary names `checkpoint.bin.PID-N.sph-tmp` of process `pid`, so
/// that its checkpoints cannot be written.
fn block_checkpoints(out: &Path, pid: u32) {
    for n in 0..600 {
        let _ = fs::create_dir_all(out.join(format!("checkpoint.bin.{pid}-{n}.sph-tmp")));
    }
}

// 20. Checkpoints that cannot be written: the message names the temporary file, says what still
// resumes, and on a signal that the checkpoint of the step was not written.
#[test]
fn failed_checkpoint_writes_name_the_file_and_the_checkpoint_that_still_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    // A folder at a temporary's name is skipped by the cleanup, and named if in the way.
    let out = tmp.path().join("a");
    fs::create_dir_all(out.join("old.csv.1-0.sph-tmp")).unwrap();
    let mut c = run_cmd(&[
        "--set",
        "dx=0.01",
        "--t-end",
        "0.4",
        "--checkpoint-every",
        "50",
    ]);
    c.args(["--quiet", "--out", out.to_str().unwrap()]);
    let (child, so, se, start) = spawn(c, tmp.path(), "a");
    wait_until("a checkpoint", || out.join("checkpoint.bin").exists());
    block_checkpoints(&out, child.id());
    let d = wait(child, &so, &se, start);
    assert_eq!(d.code(), Some(1), "{}", d.stderr);
    assert!(
        d.stderr.contains("cannot create the temporary file"),
        "{}",
        d.stderr
    );
    assert!(
        d.stderr.contains("still resumes this run: resume with:"),
        "{}",
        d.stderr
    );
    // Interrupted, with the step's checkpoint impossible: an earlier one (resumed) still is.
    let ck = checkpoint_at_015(tmp.path(), "run.snapshots=[]");
    let dir = ck.parent().unwrap();
    let mut c = run_cmd(&["--set", "dx=0.02", "--t-end", "3", "--quiet"]);
    c.args([
        "--out",
        dir.to_str().unwrap(),
        "--resume",
        ck.to_str().unwrap(),
    ]);
    let (child, so, se, start) = spawn(c, tmp.path(), "b");
    block_checkpoints(dir, child.id());
    std::thread::sleep(Duration::from_millis(700));
    signal(&child, "TERM");
    let d = wait(child, &so, &se, start);
    assert_eq!(d.code(), Some(1), "{}", d.stderr);
    assert!(
        d.stderr.contains("interrupted by SIGTERM")
            && d.stderr
                .contains("no checkpoint of that step could be written")
            && d.stderr.contains("still resumes"),
        "{}",
        d.stderr
    );
}

/// The offset of a checkpoint's header checksum: the first 32 bytes that are the SHA-256 of
/// all before them.
fn header_end(b: &[u8]) -> usize {
    use sha2::{Digest, Sha256};
    (16..b.len() - 32)
        .find(|&p| Sha256::digest(&b[..p]).as_slice() == &b[p..p + 32])
        .expect("a header checksum")
}

// 21. Damaged and foreign checkpoints, and the remaining messages.
#[test]
fn damaged_checkpoints_other_numerics_and_messages() {
    use sha2::{Digest, Sha256};
    let tmp = tempfile::tempdir().unwrap();
    let ck = checkpoint_at_015(tmp.path(), "run.snapshots=[]");
    let bytes = fs::read(&ck).unwrap();
    let resume = |file: &Path, name: &str| {
        let mut r = run_cmd(&["--set", "dx=0.02", "--t-end", "0.3", "--quiet"]);
        r.args(["--out", tmp.path().join(name).to_str().unwrap()]);
        r.arg("--resume").arg(file);
        run(r, tmp.path(), name)
    };
    // A flipped byte in the fingerprint: damaged, not another case's.
    let mut b = bytes.clone();
    b[30] ^= 1;
    let bad = tmp.path().join("flip.bin");
    fs::write(&bad, &b).unwrap();
    let d = resume(&bad, "flip");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(
        d.stderr.contains("damaged") && !d.stderr.contains("another case"),
        "{}",
        d.stderr
    );
    // Another numerics version, with both checksums made to hold: named, with ours.
    let mut b = bytes.clone();
    b[8..16].copy_from_slice(&7u64.to_le_bytes());
    let h = header_end(&bytes);
    let hh = Sha256::digest(&b[..h]);
    b[h..h + 32].copy_from_slice(&hh);
    let n = b.len() - 32;
    let all = Sha256::digest(&b[..n]);
    b[n..].copy_from_slice(&all);
    fs::write(&bad, &b).unwrap();
    let d = resume(&bad, "numerics");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    let ours = format!("numerics version {}", sph_kernel::NUMERICS);
    assert!(
        d.stderr.contains("numerics version 7") && d.stderr.contains(&ours),
        "{}",
        d.stderr
    );
    // An end time before the checkpoint: one explanation of the times quoted.
    let mut r = run_cmd(&["--set", "dx=0.02", "--t-end", "0.05", "--quiet"]);
    r.args([
        "--out",
        tmp.path().join("early").to_str().unwrap(),
        "--resume",
    ]);
    r.arg(&ck);
    let d = run(r, tmp.path(), "early");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("whose step began at"), "{}", d.stderr);
    // run.max_steps before t_end: status max_steps and a warning.
    let out = tmp.path().join("steps");
    let mut c = run_cmd(&SHORT);
    c.args([
        "--set",
        "run.max_steps=5",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let d = run(c, tmp.path(), "steps");
    assert_eq!(d.code(), Some(0), "{}", d.stderr);
    assert!(
        summary(&out).contains("status,max_steps"),
        "{}",
        summary(&out)
    );
    assert!(d.stderr.contains("warning: run.max_steps"), "{}", d.stderr);
    // --out under a regular file: bad input.
    let file = tmp.path().join("file");
    fs::write(&file, "").unwrap();
    let mut c = run_cmd(&SHORT);
    c.args(["--quiet", "--out", file.join("sub").to_str().unwrap()]);
    let d = run(c, tmp.path(), "sub");
    assert_eq!(d.code(), Some(2), "{}", d.stderr);
    assert!(d.stderr.contains("is not a directory"), "{}", d.stderr);
}

// 22. Results name the numerics version that made them.
#[test]
fn results_record_the_numerics_version() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = run_cmd(&SHORT);
    c.args(["--quiet", "--out", out.to_str().unwrap()]);
    assert_eq!(run(c, tmp.path(), "c").code(), Some(0));
    let n = sph_kernel::NUMERICS;
    assert!(
        summary(&out).contains(&format!("\nnumerics,{n}\n")),
        "{}",
        summary(&out)
    );
    let resolved = fs::read_to_string(out.join("case.resolved.toml")).unwrap();
    assert!(resolved.contains(&format!("numerics = {n}")), "{resolved}");
    let v = Command::new(sph()).arg("--version").output().unwrap();
    let v = String::from_utf8_lossy(&v.stdout);
    assert!(v.contains(&format!("numerics {n}")), "{v}");
}
