//! Outputs that describe themselves: `case.resolved.toml` repeats its run bit for bit, the
//! VTK XML snapshots read back (with `vtkio`, an independent reader) to the kernel's state,
//! the `.pvd` collection carries each snapshot's time, and the snapshot CSVs start with their
//! header.

use sph_host::case::load_case;
use sph_host::output::snapshot::{read_index, CSV_HEADER};
use sph_host::run::{run_case, RunOptions};
use sph_kernel::{Scene, Sequential};
use sph_tests::{workspace_root, Heap};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, VertexNumbers};

/// The `sph` binary of the profile these tests run under.
fn sph() -> &'static Path {
    sph_tests::sph_binary()
}

/// Runs `sph ARGS` and returns the `state-hash:` line's hash.
fn state_hash(args: &[&str]) -> String {
    let o = Command::new(sph()).args(args).output().expect("sph runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "sph {args:?} failed: {}{}",
        out,
        String::from_utf8_lossy(&o.stderr)
    );
    out.lines()
        .find_map(|l| l.strip_prefix("state-hash: "))
        .expect("a state-hash line")
        .to_string()
}

/// A case with a plate that moves from the first step, its record in a CSV beside it with
/// values that are not short decimals, so a resolved copy must carry them exactly.
fn moving_plate_case(dir: &Path) -> PathBuf {
    let mut text = fs::read_to_string(workspace_root().join("cases/fault_rupture.toml")).unwrap();
    text = text.replace(
        "motion = \"plate_displacement.csv\"",
        "motion = \"rise.csv\"",
    );
    fs::write(dir.join("case.toml"), text).unwrap();
    fs::write(
        dir.join("rise.csv"),
        "t,displacement\n0,0\n0.0123456789,0.00123456789012345\n0.1,0.0301\n1,0.0301\n",
    )
    .unwrap();
    dir.join("case.toml")
}

#[test]
fn the_resolved_case_repeats_the_run_from_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let case = moving_plate_case(dir.path());
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    let (case, a_s, b_s) = (
        case.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    );
    // Defaults (c_s, fluid.x1, ramp and gauge defaults), --set, --dx and --t-end all applied.
    let common = ["--quiet", "--threads", "2"];
    let first = state_hash(
        &[
            &["run", case, "--out", a_s, "--dx", "0.02", "--t-end", "0.06"][..],
            &["--checkpoint-every", "60"],
            &["--set", "tank.length=1.6", "--set", "cfl=0.23"],
            &[
                "--set",
                "integrator.scheme=symplectic",
                "--set",
                "run.snapshots=[]",
            ],
            &common,
        ]
        .concat(),
    );
    let resolved = a.join("case.resolved.toml");
    let text = fs::read_to_string(&resolved).unwrap();
    for key in [
        "c_s = ",
        "x1 = 1.6",
        "cfl = 0.23",
        "scheme = \"symplectic\"",
        "t_end = 0.06",
    ] {
        assert!(text.contains(key), "{key} missing from\n{text}");
    }
    let path = format!(
        "vector_path = \"{}\"",
        sph_kernel::VectorPath::best().path().name()
    );
    for key in ["commit = ", "compiler = \"rustc ", &path] {
        assert!(text.contains(key), "provenance {key} missing from\n{text}");
    }
    assert!(a.join("plate_motion.csv").is_file());
    let again = state_hash(
        &[
            &["run", resolved.to_str().unwrap(), "--out", b_s][..],
            &common,
        ]
        .concat(),
    );
    assert_eq!(first, again, "the resolved case gave another state");
    // The resolved case also resumes the original run from its checkpoint.
    let checkpoint = a.join("checkpoint.bin");
    let c = dir.path().join("c");
    let resumed = state_hash(
        &[
            &[
                "run",
                resolved.to_str().unwrap(),
                "--out",
                c.to_str().unwrap(),
            ][..],
            &["--resume", checkpoint.to_str().unwrap()],
            &common,
        ]
        .concat(),
    );
    assert_eq!(first, resumed, "the resolved case resumed to another state");
    // The repeat resolves to the same case (only where it was read from differs).
    let strip = |t: String| -> String {
        t.lines()
            .filter(|l| !l.starts_with("source = "))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        strip(text),
        strip(fs::read_to_string(b.join("case.resolved.toml")).unwrap())
    );
    // A run of a different case is another state (the comparison above can fail).
    let other = state_hash(
        &[
            &["run", resolved.to_str().unwrap(), "--out", b_s, "--force"][..],
            &["--set", "cfl=0.2"],
            &common,
        ]
        .concat(),
    );
    assert_ne!(first, other);
}

#[test]
fn resolved_cases_of_other_backends_and_walls_repeat_their_runs() {
    let dir = tempfile::tempdir().unwrap();
    let root = workspace_root().join("cases");
    let variants: [(&str, &[&str]); 4] = [
        (
            "still_water.toml",
            &[
                "dx=0.03",
                "precision=f32",
                "walls.method=dummy",
                "viscosity.model=artificial",
                "viscosity.alpha=0.05",
                "shepard.period=0",
                "run.max_steps=40",
            ],
        ),
        (
            "dam_break.toml",
            &["dx=0.1", "run.max_steps=40", "run.snapshots=[]"],
        ),
        (
            "fault_rupture_ramp_dummy.toml",
            &[
                "dx=0.03",
                "tank.length=1.5",
                "run.max_steps=30",
                "run.snapshots=[]",
            ],
        ),
        (
            "still_water.toml",
            &[
                "dx=0.03",
                "run.max_steps=20",
                "probes.points=[[0.5, 0.1], [0.0, 0.05]]",
                "probes.interval=0.003",
            ],
        ),
    ];
    for (k, (file, sets)) in variants.iter().enumerate() {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let c = load_case(&root.join(file), &sets).unwrap();
        let a = dir.path().join(format!("{k}a"));
        let first = run_case(&c, &RunOptions::quiet(a.clone())).unwrap();
        let r = load_case(&a.join("case.resolved.toml"), &[]).unwrap();
        let again = run_case(&r, &RunOptions::quiet(dir.path().join(format!("{k}b")))).unwrap();
        assert_eq!(first.state_hash, again.state_hash, "{file} {sets:?}");
        assert_eq!(first.get("effects"), again.get("effects"), "{file}");
        assert_eq!(first.get("steps"), again.get("steps"), "{file}");
        assert_eq!(c.probes, r.probes, "{file}: [probes] as it ran");
    }
}

fn f64s(b: IOBuffer) -> Vec<f64> {
    b.cast_into::<f64>().expect("a numeric array")
}

fn i64s(b: IOBuffer) -> Vec<i64> {
    b.cast_into::<i64>().expect("an integer array")
}

/// The point arrays of a `.vtp` read by vtkio: points (x, y, z interleaved) and the named
/// point data arrays.
struct Vtp {
    points: Vec<f64>,
    verts: usize,
    arrays: Vec<(String, usize, IOBuffer)>,
}

fn read_vtp(path: &Path) -> Vtp {
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("{}: not PolyData", path.display())
    };
    assert_eq!(pieces.len(), 1);
    let Piece::Inline(p) = pieces.into_iter().next().unwrap() else {
        panic!("an inline piece")
    };
    let verts = match p.verts {
        Some(VertexNumbers::XML {
            connectivity,
            offsets,
        }) => {
            assert!(connectivity.iter().enumerate().all(|(i, &c)| c == i as u64));
            assert!(offsets.iter().enumerate().all(|(i, &o)| o == i as u64 + 1));
            connectivity.len()
        }
        Some(VertexNumbers::Legacy { num_cells, .. }) => num_cells as usize,
        None => 0,
    };
    let arrays = p
        .data
        .point
        .into_iter()
        .map(|a| match a {
            Attribute::DataArray(d) => (d.name, d.elem.num_comp() as usize, d.data),
            Attribute::Field { name, .. } => panic!("unexpected field {name}"),
        })
        .collect();
    Vtp {
        points: f64s(p.points),
        verts,
        arrays,
    }
}

impl Vtp {
    fn array(&mut self, name: &str, comps: usize) -> IOBuffer {
        let k = self
            .arrays
            .iter()
            .position(|a| a.0 == name)
            .unwrap_or_else(|| panic!("no array {name}"));
        let (_, c, b) = self.arrays.swap_remove(k);
        assert_eq!(c, comps, "{name}: components");
        b
    }
}

#[test]
fn vtp_snapshots_read_back_to_the_state_and_the_pvd_carries_their_times() {
    let dir = tempfile::tempdir().unwrap();
    let case = moving_plate_case(dir.path());
    // Dummy walls, so the boundary file holds dummies (id -1) beside ghosts.
    let sets: Vec<String> = [
        "dx=0.03",
        "tank.length=1.5",
        "walls.method=dummy",
        "run.snapshots=[0.0, 0.02, 0.05]",
        "run.t_end=0.06",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let c = load_case(&case, &sets).unwrap();
    let out = dir.path().join("out");
    let opts = RunOptions {
        threads: 2,
        ..RunOptions::quiet(out.clone())
    };
    run_case(&c, &opts).unwrap();
    let index = read_index(&out);
    assert_eq!(
        index.iter().map(|r| r.stem.as_str()).collect::<Vec<_>>(),
        ["snapshot_t0.000", "snapshot_t0.020", "snapshot_t0.050"]
    );

    // The collection: every part of every snapshot at the index's time, which is the state's.
    let pvd = fs::read_to_string(out.join("snapshots.pvd")).unwrap();
    let datasets: Vec<(f64, String)> = pvd
        .lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|l| {
            let attr = |k: &str| {
                let s = &l[l.find(&format!("{k}=\"")).unwrap() + k.len() + 2..];
                s[..s.find('"').unwrap()].to_string()
            };
            (attr("timestep").parse().unwrap(), attr("file"))
        })
        .collect();
    assert_eq!(datasets.len(), 2 * index.len());

    // The state at each snapshot's step, computed again by the kernel (sequentially: the same
    // bits as the run's two threads).
    let cfg = c.scene_config().unwrap();
    let scene = Scene::<f64>::new(&cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    for (k, row) in index.iter().enumerate() {
        while sim.steps() < row.step {
            sim.step(&Sequential).unwrap();
        }
        assert_eq!(sim.time(), row.t, "{}: time", row.stem);
        for part in ["fluid", "boundary"] {
            let file = format!("{}_{part}.vtp", row.stem);
            assert!(
                datasets[2 * k..2 * k + 2].contains(&(row.t, file.clone())),
                "{file} at t = {} not in\n{pvd}",
                row.t
            );
            let text = fs::read_to_string(out.join(&file)).unwrap();
            assert!(text.contains(&format!(
                "Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:?}<",
                row.t
            )));
            let mut v = read_vtp(&out.join(&file));
            let view = if part == "fluid" {
                sim.fluid()
            } else {
                sim.boundary()
            };
            let n = view.x.len();
            // Before the first step there are no ghosts yet.
            assert!(
                n > 0 || (part == "boundary" && row.step == 0),
                "{file}: no points"
            );
            assert_eq!(v.verts, n, "{file}: one vertex cell per point");
            // Slot of each row: the fluid is written by particle number, the boundary as stored.
            let slots: Vec<usize> = if part == "fluid" {
                let mut s = vec![0; n];
                for (slot, &id) in view.id.iter().enumerate() {
                    s[id as usize] = slot;
                }
                s
            } else {
                (0..n).collect()
            };
            let ids = i64s(v.array("id", 1));
            let p = f64s(v.array("pressure", 1));
            let rho = f64s(v.array("density", 1));
            let vel = f64s(v.array("velocity", 3));
            assert!(v.arrays.is_empty(), "unexpected arrays");
            let eos = sim.scene().eos;
            for (row_i, &s) in slots.iter().enumerate() {
                let want_id = match view.id[s] {
                    u32::MAX => -1,
                    i => i as i64,
                };
                assert_eq!(ids[row_i], want_id, "{file} row {row_i}: id");
                assert_eq!(v.points[3 * row_i], view.x[s], "{file} row {row_i}: x");
                assert_eq!(v.points[3 * row_i + 1], view.y[s], "{file} row {row_i}: y");
                assert_eq!(v.points[3 * row_i + 2], 0.0);
                assert_eq!(vel[3 * row_i], view.vx[s], "{file} row {row_i}: vx");
                assert_eq!(vel[3 * row_i + 1], view.vy[s], "{file} row {row_i}: vy");
                assert_eq!(rho[row_i], view.rho[s], "{file} row {row_i}: density");
                let want_p = if part == "fluid" {
                    eos.pressure(view.rho[s])
                } else {
                    view.p[s]
                };
                assert_eq!(p[row_i], want_p, "{file} row {row_i}: pressure");
            }
            if part == "boundary" && row.step > 0 {
                assert!(
                    ids.iter().all(|&i| i == -1),
                    "{file}: dummy walls, no ghosts"
                );
                assert!(!ids.is_empty(), "{file}: dummies present");
            }
        }

        // The CSV: its first line is the header, and its rows are the fluid file's values.
        let csv_path = out.join(format!("{}.csv", row.stem));
        let mut r = csv::Reader::from_path(&csv_path).unwrap();
        assert_eq!(
            r.headers().unwrap(),
            &csv::StringRecord::from(CSV_HEADER.to_vec())
        );
        let f = sim.fluid();
        let mut count = 0;
        for (i, rec) in r.records().enumerate() {
            let rec = rec.unwrap();
            let s = f.id.iter().position(|&id| id as usize == i).unwrap();
            let num = |c: usize| rec[c].parse::<f64>().unwrap();
            assert_eq!(num(0), i as f64);
            assert_eq!(
                [num(1), num(2), num(3), num(4), num(5)],
                [f.x[s], f.y[s], f.vx[s], f.vy[s], f.rho[s]]
            );
            count += 1;
        }
        assert_eq!(count, f.x.len());
    }
}

#[test]
fn a_fresh_run_replaces_the_snapshot_index_of_an_earlier_one() {
    let dir = tempfile::tempdir().unwrap();
    let root = workspace_root().join("cases");
    let out = dir.path().join("out");
    let run = |snaps: &str| {
        let c = load_case(
            &root.join("still_water.toml"),
            &[
                "dx=0.03".into(),
                format!("run.snapshots={snaps}"),
                "run.t_end=0.05".into(),
            ],
        )
        .unwrap();
        // Other snapshot times: the earlier run's files are replaced only with --force.
        let opts = RunOptions {
            force: true,
            ..RunOptions::quiet(out.clone())
        };
        run_case(&c, &opts).unwrap();
        read_index(&out)
            .into_iter()
            .map(|r| r.stem)
            .collect::<Vec<_>>()
    };
    assert_eq!(run("[0.01, 0.03]"), ["snapshot_t0.010", "snapshot_t0.030"]);
    assert_eq!(run("[0.02]"), ["snapshot_t0.020"]);
    // A snapshot at the end time is the state after the last step; one after it is not
    // written (and the run warns).
    assert_eq!(
        run("[0.03, 0.05, 0.07]"),
        ["snapshot_t0.030", "snapshot_t0.050"]
    );
}
