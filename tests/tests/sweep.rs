//! `sph sweep`: grid order and every non-timing column are independent of the job count;
//! shards merge into the full table; an interrupted sweep skips the points already done.

use sph_host::sweep::{load, merge, run};
use std::path::Path;

fn smoke() -> sph_host::sweep::Sweep {
    load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/sweeps/smoke.toml"
    )))
    .unwrap()
}

/// The table without the timing columns.
fn untimed(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| header[i] != "wall_s" && header[i] != "particle_steps_per_s")
        .collect();
    std::iter::once(keep.iter().map(|&i| header[i].to_string()).collect())
        .chain(lines.map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| c[i].to_string()).collect()
        }))
        .collect()
}

#[test]
fn jobs_shards_and_resume() {
    let s = smoke();
    assert_eq!(s.points().len(), 4);
    let tmp = tempfile::tempdir().unwrap();
    let a = run(&s, &tmp.path().join("a"), 1, None).unwrap();
    let b = run(&s, &tmp.path().join("b"), 2, None).unwrap();
    let ta = untimed(&a);
    assert_eq!(ta, untimed(&b), "the job count changed a non-timing column");
    assert_eq!(ta.len(), 5);
    assert_eq!(ta[0][..3], ["point", "dx", "shepard.period"]);
    for (k, row) in ta[1..].iter().enumerate() {
        assert_eq!(row[0], k.to_string(), "grid order");
        assert!(row.contains(&"ok".to_string()), "{row:?}");
    }
    // Shards 1/2 and 2/2, merged, give the full table.
    let c = tmp.path().join("c");
    run(&s, &c, 1, Some((1, 2))).unwrap();
    run(&s, &c, 1, Some((2, 2))).unwrap();
    assert_eq!(untimed(&merge(&c).unwrap()), ta);
    // Resume: a point already done is read back, not run again (a marker value shows it).
    let d = tmp.path().join("d");
    let p0 = d.join("points/0000");
    std::fs::create_dir_all(&p0).unwrap();
    std::fs::write(p0.join("summary.csv"), "key,value\ncase,still_water\nstatus,ok\nparticles,330\nsteps,1\nwall_s,0\nparticle_steps_per_s,0\nwall_reflections,0\npressure_rms_error_rel,MARKER\n").unwrap();
    let td = untimed(&run(&s, &d, 2, None).unwrap());
    assert!(td[1].contains(&"MARKER".to_string()), "{:?}", td[1]);
    assert_eq!(td[2..], ta[2..]);
}

/// Column `name` of a table, by header.
fn column(table: &[Vec<String>], name: &str) -> Vec<String> {
    let c = table[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", table[0]));
    table[1..].iter().map(|r| r[c].clone()).collect()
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
    let a = untimed(&run(&s, &tmp.path().join("a"), 1, None).unwrap());
    let b = untimed(&run(&s, &tmp.path().join("b"), 2, None).unwrap());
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
    let shard = untimed(&run(&s, &c, 1, Some((1, 2))).unwrap());
    assert!(!shard[0].contains(&"gauge_rms_vs_finest".to_string()));
    run(&s, &c, 1, Some((2, 2))).unwrap();
    assert_eq!(untimed(&merge(&c).unwrap()), a);
}
