//! `sph sweep` through the library: grid order and every non-timing column are independent of
//! the job count; shards merge into the full table; a rerun reuses exactly the points whose
//! resolved case is unchanged; merge refuses shards that do not make one whole sweep.

use sph_host::sweep::{load, merge, parse_shard, run, Shard, Sweep, POINT_RECORD};
use std::path::{Path, PathBuf};

fn smoke() -> Sweep {
    load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/sweeps/smoke.toml"
    )))
    .unwrap()
}

fn still_water() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../cases/still_water.toml").to_string()
}

/// A sweep file `name` in `dir` over the still-water case with `body` after the base line.
fn sweep_file(dir: &Path, name: &str, body: &str) -> Sweep {
    let file = dir.join(name);
    std::fs::write(&file, format!("base = {:?}\n{body}", still_water())).unwrap();
    load(&file).unwrap()
}

fn shard(index: usize, count: usize) -> Option<Shard> {
    Some(Shard { index, count })
}

/// The table without the timing columns.
fn untimed(path: &Path) -> Vec<Vec<String>> {
    sph_tests::untimed(path)
}

/// Column `name` of a table, by header.
fn column(table: &[Vec<String>], name: &str) -> Vec<String> {
    let c = table[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", table[0]));
    table[1..].iter().map(|r| r[c].clone()).collect()
}

#[cfg(unix)]
fn inode(p: &Path) -> u64 {
    std::os::unix::fs::MetadataExt::ino(&std::fs::metadata(p).unwrap())
}

#[test]
fn jobs_shards_and_resume() {
    let s = smoke();
    assert_eq!(s.points().len(), 4);
    let tmp = tempfile::tempdir().unwrap();
    let a = run(&s, &tmp.path().join("a"), 1, None).unwrap();
    assert_eq!((a.tally.points, a.tally.ok, a.tally.ran), (4, 4, 4));
    let b = run(&s, &tmp.path().join("b"), 2, None).unwrap();
    let ta = untimed(&a.table);
    assert_eq!(
        ta,
        untimed(&b.table),
        "the job count changed a non-timing column"
    );
    assert_eq!(ta.len(), 5);
    assert_eq!(ta[0][..3], ["point", "dx", "shepard.period"]);
    for (k, row) in ta[1..].iter().enumerate() {
        assert_eq!(row[0], k.to_string(), "grid order");
        assert!(row.contains(&"ok".to_string()), "{row:?}");
    }
    // Shards 1/2 and 2/2, merged, give the full table.
    let c = tmp.path().join("c");
    run(&s, &c, 1, shard(1, 2)).unwrap();
    run(&s, &c, 1, shard(2, 2)).unwrap();
    let m = merge(&c, false).unwrap();
    assert_eq!(untimed(&m.table), ta);
    assert_eq!((m.tally.points, m.tally.ok), (4, 4));
    // Resume: the points already done are read back, not run again (their summaries keep
    // their inodes; an atomic rewrite would give new ones).
    let summaries: Vec<PathBuf> = (0..4)
        .map(|k| tmp.path().join(format!("a/points/{k:04}/summary.csv")))
        .collect();
    let before: Vec<u64> = summaries.iter().map(|p| inode(p)).collect();
    let again = run(&s, &tmp.path().join("a"), 2, None).unwrap();
    assert_eq!((again.tally.ran, again.tally.reused), (0, 4));
    assert_eq!(
        summaries.iter().map(|p| inode(p)).collect::<Vec<_>>(),
        before
    );
    assert_eq!(untimed(&again.table), ta);
    // A summary that its point's record does not vouch for (edited, or left by another run)
    // is not trusted: the point runs again and the table is the fresh run's.
    let p0 = tmp.path().join("a/points/0000/summary.csv");
    let text = std::fs::read_to_string(&p0).unwrap();
    std::fs::write(&p0, text.replace("particles,330", "particles,999")).unwrap();
    let again = run(&s, &tmp.path().join("a"), 2, None).unwrap();
    assert_eq!((again.tally.ran, again.tally.reused), (1, 3));
    assert_eq!(untimed(&again.table), ta);
    // A summary without a record (a run killed between its summary and its record) too.
    std::fs::remove_file(tmp.path().join("a/points/0001").join(POINT_RECORD)).unwrap();
    let again = run(&s, &tmp.path().join("a"), 2, None).unwrap();
    assert_eq!((again.tally.ran, again.tally.reused), (1, 3));
    assert_eq!(untimed(&again.table), ta);
}

/// The stale-point bug: a rerun into the same folder with other grid values (or another end
/// time, which the checkpoint fingerprint leaves out) must not report the old runs' results
/// under the new labels.
#[test]
fn a_rerun_with_other_settings_runs_the_points_again() {
    let tmp = tempfile::tempdir().unwrap();
    let old = sweep_file(
        tmp.path(),
        "old.toml",
        "set = [\"run.t_end=0.2\"]\n[grid]\ndx = [0.03, 0.025]\n",
    );
    let new = sweep_file(
        tmp.path(),
        "new.toml",
        "set = [\"run.t_end=0.2\"]\n[grid]\ndx = [0.04, 0.035]\n",
    );
    let later = sweep_file(
        tmp.path(),
        "later.toml",
        "set = [\"run.t_end=0.25\"]\n[grid]\ndx = [0.04, 0.035]\n",
    );
    let shared = tmp.path().join("shared");
    run(&old, &shared, 2, None).unwrap();
    for (s, fresh) in [(&new, "fresh_new"), (&later, "fresh_later")] {
        let r = run(s, &shared, 2, None).unwrap();
        assert_eq!((r.tally.ran, r.tally.reused), (2, 0), "{:?}", r.tally);
        let reference = run(s, &tmp.path().join(fresh), 2, None).unwrap();
        let (t, f) = (untimed(&r.table), untimed(&reference.table));
        assert_eq!(t, f, "a rerun into a used folder differs from a fresh run");
    }
    // The particle counts of the fresh dx = 0.04 run, not the old 0.03 run's 330.
    let t = untimed(&tmp.path().join("shared/sweep.csv"));
    assert_eq!(column(&t, "dx"), ["0.04", "0.035"]);
    assert_eq!(column(&t, "particles"), ["200", "261"]);
    assert_eq!(
        column(&t, "steps")[0],
        "358",
        "t_end = 0.25 at dx = 0.04 (0.2 s: 286)"
    );
}

/// `k8s/N` and `slurm` read the schedulers' variables; both index bases give 1/N to N/N.
#[test]
fn shard_from_scheduler_variables_for_both_index_bases() {
    let env_of = |vars: Vec<(&'static str, String)>| {
        move |name: &str| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.clone())
        }
    };
    let slurm = |id: usize, min: usize, max: usize, count: usize, step: Option<usize>| {
        let mut v = vec![
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", max.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
        ];
        if let Some(s) = step {
            v.push(("SLURM_ARRAY_TASK_STEP", s.to_string()));
        }
        parse_shard("slurm", &env_of(v))
    };
    for i in 1..=4 {
        let want = Shard { index: i, count: 4 };
        // --array=0-3 (0-based), --array=1-4 (1-based), --array=10-13, --array=0-6:2.
        assert_eq!(slurm(i - 1, 0, 3, 4, Some(1)).unwrap(), want);
        assert_eq!(slurm(i, 1, 4, 4, Some(1)).unwrap(), want);
        assert_eq!(slurm(i + 9, 10, 13, 4, None).unwrap(), want);
        assert_eq!(slurm(2 * (i - 1), 0, 6, 4, Some(2)).unwrap(), want);
        // A Kubernetes Indexed Job: JOB_COMPLETION_INDEX from 0.
        let k8s = env_of(vec![("JOB_COMPLETION_INDEX", (i - 1).to_string())]);
        assert_eq!(parse_shard("k8s/4", &k8s).unwrap(), want);
        // I/N from 1, as before.
        assert_eq!(
            parse_shard(&format!("{i}/4"), &env_of(vec![])).unwrap(),
            want
        );
    }
    // The recipe the old help gave, $((SLURM_ARRAY_TASK_ID+1)) with --array=1-4, made 5/4: the
    // I/N form refuses it, and `slurm` makes it unnecessary.
    assert!(parse_shard("5/4", &env_of(vec![])).is_err());
    let refused = |r: Result<Shard, sph_host::error::InputError>, says: &str| {
        let e = r.expect_err("refused").to_string();
        assert!(e.contains("--shard") && e.contains(says), "{e}");
    };
    refused(
        parse_shard("slurm", &env_of(vec![])),
        "SLURM_ARRAY_TASK_ID is not set",
    );
    refused(slurm(5, 1, 4, 4, None), "not in the array");
    refused(slurm(1, 1, 5, 3, None), "gaps"); // --array=1,3,5
    refused(
        parse_shard("k8s/4", &env_of(vec![("JOB_COMPLETION_INDEX", "4".into())])),
        "not below N = 4",
    );
    refused(
        parse_shard("k8s/4", &env_of(vec![])),
        "JOB_COMPLETION_INDEX is not set",
    );
    refused(parse_shard("k8s/0", &env_of(vec![])), "N >= 1");
    refused(parse_shard("0/4", &env_of(vec![])), "1 <= I <= N");
}

fn merge_error(dir: &Path, partial: bool) -> String {
    let e = merge(dir, partial)
        .expect_err("the merge is refused")
        .to_string();
    assert!(
        !dir.join("sweep.csv").exists(),
        "a refused merge wrote sweep.csv: {e}"
    );
    e
}

#[test]
fn merge_refuses_mixed_n_doubled_and_missing_points_and_foreign_sweeps() {
    let s = smoke();
    let tmp = tempfile::tempdir().unwrap();
    // 1/2, 1/3 and 2/3: mixed N, point 0 twice.
    let mixed = tmp.path().join("mixed");
    for (i, n) in [(1, 2), (1, 3), (2, 3)] {
        run(&s, &mixed, 1, shard(i, n)).unwrap();
    }
    let e = merge_error(&mixed, false);
    assert!(e.contains("different N (2 and 3)"), "{e}");
    assert!(
        e.contains("points owned by more than one shard: 0 (1/2, 1/3)"),
        "{e}"
    );
    // --partial does not make doubled points acceptable.
    merge_error(&mixed, true);
    // Only 1/2: points 1 and 3 missing, and shard 2/2 named.
    let half = tmp.path().join("half");
    run(&s, &half, 1, shard(1, 2)).unwrap();
    let e = merge_error(&half, false);
    assert!(
        e.contains("points missing: 1, 3 (shards 2/2 not found)"),
        "{e}"
    );
    // --partial: the table has every point, the missing ones say so.
    let m = merge(&half, true).unwrap();
    assert_eq!((m.tally.points, m.tally.ok, m.tally.missing), (4, 2, 2));
    assert!(m.tally.succeeded());
    let t = untimed(&m.table);
    assert_eq!(column(&t, "status"), ["ok", "missing", "ok", "missing"]);
    assert_eq!(column(&t, "dx"), ["0.03", "0.03", "0.025", "0.025"]);
    // A shard whose table exists but whose manifest does not (it was killed before its end).
    let killed = tmp.path().join("killed");
    run(&s, &killed, 1, shard(1, 2)).unwrap();
    run(&s, &killed, 1, shard(2, 2)).unwrap();
    std::fs::remove_file(killed.join(Shard { index: 2, count: 2 }.manifest_name())).unwrap();
    let e = merge_error(&killed, false);
    assert!(e.contains("2/2 did not finish"), "{e}");
    // Shards of two sweeps with the same keys: foreign.
    let other = sweep_file(
        tmp.path(),
        "other.toml",
        "set = [\"run.t_end=0.3\"]\n[grid]\ndx = [0.03, 0.025]\n\"shepard.period\" = [0, 20]\n",
    );
    let foreign = tmp.path().join("foreign");
    run(&s, &foreign, 1, shard(1, 2)).unwrap();
    run(&other, &foreign, 1, shard(2, 2)).unwrap();
    let e = merge_error(&foreign, false);
    assert!(e.contains("2 different sweeps"), "{e}");
    assert!(!e.contains("missing"), "{e}");
    merge_error(&foreign, true);
    // The same sweep file at another path is the same sweep (nothing machine-specific).
    let copy = tmp.path().join("copy.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/sweeps/smoke.toml"
    ))
    .unwrap();
    std::fs::write(&copy, text.replace("../still_water.toml", &still_water())).unwrap();
    let same = tmp.path().join("same");
    run(&s, &same, 1, shard(1, 2)).unwrap();
    run(&load(&copy).unwrap(), &same, 1, shard(2, 2)).unwrap();
    merge(&same, false).unwrap();
}

#[test]
fn merge_checks_tables_and_point_folders_against_the_manifests() {
    let s = smoke();
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("d");
    run(&s, &d, 1, shard(1, 2)).unwrap();
    run(&s, &d, 1, shard(2, 2)).unwrap();
    let whole = untimed(&merge(&d, false).unwrap().table);
    // A shard's table changed after its manifest.
    let table = d.join("sweep.shard-2-of-2.csv");
    let text = std::fs::read_to_string(&table).unwrap();
    std::fs::write(&table, text.replace(",ok,", ",ok ,")).unwrap();
    std::fs::remove_file(d.join("sweep.csv")).unwrap();
    let e = merge_error(&d, false);
    assert!(
        e.contains("sweep.shard-2-of-2.csv") && e.contains("does not match"),
        "{e}"
    );
    std::fs::write(&table, text).unwrap();
    // A point folder that holds another run.
    let p3 = d.join("points/0003/summary.csv");
    let summary = std::fs::read_to_string(&p3).unwrap();
    std::fs::write(&p3, summary.replace("status,ok", "status,ok\n")).unwrap();
    let e = merge_error(&d, false);
    assert!(
        e.contains("points/0003") && e.contains("changed since its run"),
        "{e}"
    );
    std::fs::write(&p3, summary).unwrap();
    // A point folder copied from another sweep (its record's fingerprint is another's).
    let other = sweep_file(
        tmp.path(),
        "other.toml",
        "set = [\"run.t_end=0.3\"]\n[grid]\ndx = [0.03, 0.025]\n\"shepard.period\" = [0, 20]\n",
    );
    let o = tmp.path().join("other");
    run(&other, &o, 1, shard(2, 2)).unwrap();
    let (mine, theirs) = (d.join("points/0003"), o.join("points/0003"));
    let keep = tmp.path().join("keep");
    std::fs::rename(&mine, &keep).unwrap();
    std::fs::rename(&theirs, &mine).unwrap();
    let e = merge_error(&d, false);
    assert!(
        e.contains("points/0003") && e.contains("a run of other settings"),
        "{e}"
    );
    std::fs::remove_dir_all(&mine).unwrap();
    std::fs::rename(&keep, &mine).unwrap();
    assert_eq!(untimed(&merge(&d, false).unwrap().table), whole);
    // Shards run into two folders (two machines) and copied into one: the manifests name
    // nothing outside the folder, so the merge works.
    let (x, y, z) = (
        tmp.path().join("x"),
        tmp.path().join("y"),
        tmp.path().join("z"),
    );
    run(&s, &x, 1, shard(1, 2)).unwrap();
    run(&s, &y, 1, shard(2, 2)).unwrap();
    for m in ["x", "y"] {
        let text = std::fs::read_to_string(tmp.path().join(m).join(format!(
            "sweep.shard-{}-of-2.manifest.toml",
            if m == "x" { 1 } else { 2 }
        )))
        .unwrap();
        assert!(!text.contains(tmp.path().to_str().unwrap()), "{text}");
    }
    std::fs::create_dir_all(&z).unwrap();
    for from in [&x, &y] {
        let status = std::process::Command::new("cp")
            .arg("-r")
            .arg(from.join("."))
            .arg(&z)
            .status()
            .expect("cp runs");
        assert!(status.success());
    }
    assert_eq!(untimed(&merge(&z, false).unwrap().table), whole);
}

#[test]
fn failed_and_refused_points_are_counted() {
    let tmp = tempfile::tempdir().unwrap();
    // dx = 0.05 is refused for this tank; the tight density bounds fail at the first step.
    let s = sweep_file(
        tmp.path(),
        "bad.toml",
        "set = [\"run.t_end=0.2\"]\n[grid]\ndensity_bounds = [[0.8, 1.25], [0.99999, 1.00001]]\n\
         dx = [0.05, 0.03]\n",
    );
    // `--out DIR/` with a trailing slash, as a shell completes it.
    let out = PathBuf::from(format!("{}/", tmp.path().join("out").display()));
    let r = run(&s, &out, 2, None).unwrap();
    assert_eq!(
        (r.tally.points, r.tally.ok, r.tally.failed, r.tally.refused),
        (4, 1, 1, 2),
        "{}",
        r.tally
    );
    assert!(!r.tally.succeeded());
    assert_eq!(
        r.tally.to_string(),
        "4 points: 1 ok, 1 failed, 2 refused (2 run now, 0 already done)"
    );
    let t = untimed(&r.table);
    let status = column(&t, "status");
    assert!(status[3].starts_with("failed: "), "{status:?}");
    // The message names the point's last good state relative to the sweep's folder.
    assert!(
        status[3].contains("written to points/0003/last_good.csv"),
        "{status:?}"
    );
    // A failed point runs again on a rerun (it is not recorded as done).
    let again = run(&s, &out, 2, None).unwrap();
    assert_eq!(
        (again.tally.ran, again.tally.reused),
        (1, 1),
        "the ok point is reused"
    );
}

#[test]
fn gauge_rms_vs_finest_column() {
    // A tiny fault-rupture sweep: two spacings x two integrators, 1.5 m tank, through the
    // plate's rise. Values vary in the order listed, the last key fastest: the finest run is
    // point 2 (dx = 0.03, verlet), the first point at the smallest dx.
    let tmp = tempfile::tempdir().unwrap();
    let base = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/fault_rupture.toml"
    ));
    let file = tmp.path().join("tiny.toml");
    std::fs::write(
        &file,
        format!(
            "base = {:?}\nset = [\"tank.length=1.5\", \"run.snapshots=[]\", \"run.t_end=1.4\"]\n\
             [grid]\ndx = [0.04, 0.03]\n\"integrator.scheme\" = [\"verlet\", \"symplectic\"]\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let s = load(&file).unwrap();
    assert_eq!(s.points().len(), 4);
    let a = untimed(&run(&s, &tmp.path().join("a"), 1, None).unwrap().table);
    let b = untimed(&run(&s, &tmp.path().join("b"), 2, None).unwrap().table);
    assert_eq!(a, b, "the job count changed a non-timing column");
    assert_eq!(column(&a, "dx"), ["0.04", "0.04", "0.03", "0.03"]);
    let v: Vec<f64> = column(&a, "gauge_rms_vs_finest")
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    eprintln!("gauge_rms_vs_finest: {v:?}");
    assert_eq!(v[2], 0.0, "the finest point against itself: {v:?}");
    for k in [0, 1, 3] {
        assert!(v[k].is_finite() && v[k] > 0.0, "point {k}: {v:?}");
    }
    // Shards do not have the column; the merge adds the same values.
    let c = tmp.path().join("c");
    let shard_table = untimed(&run(&s, &c, 1, shard(1, 2)).unwrap().table);
    assert!(!shard_table[0].contains(&"gauge_rms_vs_finest".to_string()));
    run(&s, &c, 1, shard(2, 2)).unwrap();
    assert_eq!(untimed(&merge(&c, false).unwrap().table), a);
}
