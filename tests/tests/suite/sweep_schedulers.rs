//! `sph sweep` through the real binary, as schedulers run it: three shards under GNU parallel
//! into one folder; shards numbered by Slurm job arrays of either index base and by a
//! Kubernetes Indexed Job; exit statuses and the tally line; a sweep killed at random moments
//! and rerun. Each merged table must equal the single-process table apart from timing columns.

use sph_tests::workspace_root;
use std::fs;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// The `sph` binary of the profile these tests run under.
fn sph() -> &'static Path {
    sph_tests::sph_binary()
}

fn smoke() -> String {
    workspace_root()
        .join("cases/sweeps/smoke.toml")
        .display()
        .to_string()
}

/// Runs `sph ARGS` with extra environment variables; returns the output.
fn sph_with(args: &[&str], env: &[(&str, String)]) -> Output {
    let mut cmd = Command::new(sph());
    cmd.args(args).stdin(Stdio::null());
    for (k, v) in env {
        cmd.env(k, v);
    }
    // The scheduler variables of the machine running the tests must not leak in.
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        if !env.iter().any(|(e, _)| *e == k) {
            cmd.env_remove(k);
        }
    }
    cmd.output().expect("sph starts")
}

fn describe(args: &[&str], o: &Output) -> String {
    format!(
        "sph {}\nstatus {}\nstdout:\n{}\nstderr:\n{}",
        args.join(" "),
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `sph ARGS` and expects exit status `code`; returns stderr.
fn expect(args: &[&str], env: &[(&str, String)], code: i32) -> String {
    let o = sph_with(args, env);
    let ctx = describe(args, &o);
    assert!(!ctx.contains("panicked"), "{ctx}");
    assert_eq!(o.status.code(), Some(code), "{ctx}");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The table without the timing columns.
fn untimed(path: &Path) -> Vec<Vec<String>> {
    sph_tests::untimed(path)
}

/// The smoke sweep's table from one process, into `dir/single`.
fn single(dir: &Path) -> Vec<Vec<String>> {
    let out = dir.join("single");
    let o = out.to_str().unwrap();
    let stderr = expect(&["sweep", &smoke(), "--out", o, "--jobs", "2"], &[], 0);
    assert!(
        stderr.contains("sweep: 4 points: 4 ok, 0 failed, 0 refused (4 run now, 0 already done)"),
        "{stderr}"
    );
    let t = untimed(&out.join("sweep.csv"));
    assert_eq!(t.len(), 5);
    t
}

fn merged(dir: &Path) -> Vec<Vec<String>> {
    let d = dir.to_str().unwrap();
    let stderr = expect(&["sweep", "merge", d], &[], 0);
    assert!(stderr.contains("merge: 4 points: 4 ok"), "{stderr}");
    untimed(&dir.join("sweep.csv"))
}

#[test]
fn three_shards_under_gnu_parallel_merge_to_the_single_process_table() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = single(tmp.path());
    let shared = tmp.path().join("shared");
    let status = Command::new("parallel")
        .arg("--will-cite")
        .args(["--jobs", "3", "--halt", "now,fail=1"])
        .arg(sph())
        .args(["sweep", &smoke(), "--out"])
        .arg(&shared)
        .args(["--jobs", "1", "--shard", "{}/3", ":::", "1", "2", "3"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .status();
    let status = match status {
        Ok(s) => s,
        Err(e) => panic!(
            "GNU parallel cannot be run ({e}): install it (Debian: apt-get install parallel; \
             .ci/run does)"
        ),
    };
    assert!(status.success(), "parallel: {status}");
    for i in 1..=3 {
        assert!(shared
            .join(format!("sweep.shard-{i}-of-3.manifest.toml"))
            .is_file());
    }
    assert_eq!(merged(&shared), reference);
}

#[test]
fn slurm_arrays_of_both_bases_and_a_kubernetes_indexed_job_merge_to_the_single_process_table() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = single(tmp.path());
    let s = smoke();
    let slurm = |id: usize, min: usize, max: usize| {
        vec![
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", max.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", (max - min + 1).to_string()),
            ("SLURM_ARRAY_TASK_STEP", "1".to_string()),
        ]
    };
    // sbatch --array=0-2 (0-based) and --array=1-2 (1-based).
    for (name, min, max) in [("slurm0", 0, 2), ("slurm1", 1, 2)] {
        let out = tmp.path().join(name);
        for id in min..=max {
            let env = slurm(id, min, max);
            let o = out.to_str().unwrap();
            let stderr = expect(&["sweep", &s, "--out", o, "--shard", "slurm"], &env, 0);
            assert!(stderr.contains("sweep: "), "{stderr}");
        }
        let n = max - min + 1;
        for i in 1..=n {
            assert!(out
                .join(format!("sweep.shard-{i}-of-{n}.manifest.toml"))
                .is_file());
        }
        assert_eq!(merged(&out), reference, "{name}");
    }
    // A Kubernetes Indexed Job with completions: 3 (JOB_COMPLETION_INDEX 0, 1, 2).
    let out = tmp.path().join("k8s");
    for i in 0..3 {
        let env = [("JOB_COMPLETION_INDEX", i.to_string())];
        let o = out.to_str().unwrap();
        expect(&["sweep", &s, "--out", o, "--shard", "k8s/3"], &env, 0);
    }
    assert_eq!(merged(&out), reference, "k8s");
    // Outside a job array, `--shard slurm` is bad input naming the variable.
    let o = tmp.path().join("nowhere");
    let stderr = expect(
        &[
            "sweep",
            &s,
            "--out",
            o.to_str().unwrap(),
            "--shard",
            "slurm",
        ],
        &[],
        2,
    );
    assert!(
        stderr.contains("--shard") && stderr.contains("SLURM_ARRAY_TASK_ID is not set"),
        "{stderr}"
    );
}

#[test]
fn exit_status_and_tally() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("bad.toml");
    let base = workspace_root().join("cases/still_water.toml");
    // dx = 0.05 is refused for this tank; the tight density bounds fail at the first step.
    // Points: 0 ok, 1 refused, 2 failed, 3 refused; shard 2/2 (1 and 3) is all refused.
    fs::write(
        &file,
        format!(
            "base = {:?}\nset = [\"run.t_end=0.2\"]\n[grid]\n\
             density_bounds = [[0.8, 1.25], [0.99999, 1.00001]]\ndx = [0.03, 0.05]\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    let tally = "sweep: 4 points: 1 ok, 1 failed, 2 refused";
    let stderr = expect(&["sweep", f, "--out", o], &[], 4);
    assert!(stderr.contains(tally), "{stderr}");
    assert!(out.join("sweep.csv").is_file());
    let stderr = expect(&["sweep", f, "--out", o, "--keep-going"], &[], 0);
    assert!(stderr.contains(tally), "{stderr}");
    // A shard's failure is its own exit status; the merge's tally counts the whole sweep.
    let sharded = tmp.path().join("sharded");
    let sh = sharded.to_str().unwrap();
    let stderr = expect(&["sweep", f, "--out", sh, "--shard", "2/2"], &[], 4);
    assert!(
        stderr.contains("sweep: 2 points: 0 ok, 0 failed, 2 refused"),
        "{stderr}"
    );
    let stderr = expect(&["sweep", "merge", sh], &[], 2);
    assert!(
        stderr.contains("points missing: 0, 2 (shards 1/2 not found)"),
        "{stderr}"
    );
    assert!(!sharded.join("sweep.csv").exists());
    let stderr = expect(&["sweep", "merge", sh, "--partial"], &[], 4);
    assert!(stderr.contains("warning: partial merge"), "{stderr}");
    assert!(
        stderr.contains("merge: 4 points: 0 ok, 0 failed, 2 refused, 2 missing"),
        "{stderr}"
    );
    let stderr = expect(&["sweep", f, "--out", sh, "--shard", "1/2"], &[], 4);
    assert!(
        stderr.contains("sweep: 2 points: 1 ok, 1 failed, 0 refused"),
        "{stderr}"
    );
    let stderr = expect(&["sweep", "merge", sh], &[], 4);
    assert!(
        stderr.contains("merge: 4 points: 1 ok, 1 failed, 2 refused"),
        "{stderr}"
    );
    expect(&["sweep", "merge", sh, "--keep-going"], &[], 0);
    // All ok: exit 0.
    let good = tmp.path().join("good");
    let stderr = expect(
        &[
            "sweep",
            &smoke(),
            "--out",
            good.to_str().unwrap(),
            "--shard",
            "1/2",
        ],
        &[],
        0,
    );
    assert!(
        stderr.contains("sweep: 2 points: 2 ok, 0 failed, 0 refused"),
        "{stderr}"
    );
    expect(
        &["sweep", "merge", good.to_str().unwrap(), "--partial"],
        &[],
        0,
    );
}

/// A small deterministic generator for the kill times (printed, so a failure can be replayed).
fn lcg(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *state >> 33
}

#[test]
fn a_sweep_killed_at_random_moments_and_rerun_gives_the_same_table() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = single(tmp.path());
    let out = tmp.path().join("killed");
    // How long a whole sweep takes on this machine (it varies by more than 10x between an
    // idle machine and a loaded one): the kills are drawn within that time.
    let timed = tmp.path().join("timed");
    let t0 = std::time::Instant::now();
    expect(
        &[
            "sweep",
            &smoke(),
            "--jobs",
            "2",
            "--out",
            timed.to_str().unwrap(),
        ],
        &[],
        0,
    );
    let whole_ms = (t0.elapsed().as_millis() as u64).max(20);
    let mut seed = 0x5eed_2026_1217_u64;
    let mut kills = Vec::new();
    let mut killed = 0;
    for trial in 0..12 {
        // A kill within the time of a whole sweep lands before, in or after a point's run, its
        // summary, its record or the table, and the next trial resumes where it stopped. A
        // trial that finished the sweep starts the next one on a fresh folder, so that every
        // trial has work left to interrupt.
        let ms = lcg(&mut seed) % whole_ms;
        let mut child = Command::new(sph())
            .args(["sweep", &smoke(), "--jobs", "2", "--out"])
            .arg(&out)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("sph starts");
        std::thread::sleep(Duration::from_millis(ms));
        let finished = child.try_wait().unwrap().is_some();
        if !finished {
            child.kill().expect("SIGKILL");
            killed += 1;
        }
        let status = child.wait().unwrap();
        if finished && trial + 1 < 12 {
            std::fs::remove_dir_all(&out).unwrap();
        }
        kills.push(format!(
            "trial {trial}: {ms} ms, {}",
            if finished {
                "had finished".into()
            } else {
                format!("killed ({status})")
            }
        ));
    }
    eprintln!("{}", kills.join("\n"));
    assert!(
        killed >= 3,
        "only {killed} trials were killed:\n{}",
        kills.join("\n")
    );
    let o = out.to_str().unwrap();
    let stderr = expect(&["sweep", &smoke(), "--jobs", "2", "--out", o], &[], 0);
    eprintln!("the rerun: {stderr}");
    assert!(
        stderr.contains("sweep: 4 points: 4 ok"),
        "{stderr}\n{}",
        kills.join("\n")
    );
    assert_eq!(
        untimed(&out.join("sweep.csv")),
        reference,
        "after the kills:\n{}",
        kills.join("\n")
    );
}

/// The same sweep started twice on one folder by mistake: neither corrupts the other's points
/// (each point's run is atomic, and takes the output folder's lock of `sph run`); a point
/// that lost the race may be reported failed (exit 4), and the next run gives the whole,
/// right table.
#[test]
fn the_same_sweep_started_twice_on_one_folder_corrupts_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = single(tmp.path());
    for trial in 0..3 {
        let out = tmp.path().join(format!("twice{trial}"));
        let start = || {
            Command::new(sph())
                .args(["sweep", &smoke(), "--jobs", "2", "--out"])
                .arg(&out)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .expect("sph starts")
        };
        let (a, b) = (start(), start());
        for child in [a, b] {
            let o = child.wait_with_output().unwrap();
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(!stderr.contains("panicked"), "trial {trial}: {stderr}");
            assert!(
                // 2: the second sweep found the folder locked and was refused at once.
                matches!(o.status.code(), Some(0 | 2 | 4)),
                "trial {trial}: {}: {stderr}",
                o.status
            );
        }
        let o = out.to_str().unwrap();
        let stderr = expect(&["sweep", &smoke(), "--jobs", "2", "--out", o], &[], 0);
        assert!(
            stderr.contains("sweep: 4 points: 4 ok"),
            "trial {trial}: {stderr}"
        );
        assert_eq!(untimed(&out.join("sweep.csv")), reference, "trial {trial}");
    }
}
