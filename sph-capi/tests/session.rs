//! The embedding API against `sph run`: the same state hash on the same case, the kernel's part
//! of `checkpoint.bin` byte for byte, a resume from the caller's bytes, the plate's force as
//! `forces.csv` has it, and errors as values.

use sph_capi::session::{Field, Session, SessionError};
use sph_host::case::load_case;
use sph_host::run::{run_case, RunOptions};
use std::path::{Path, PathBuf};

fn case_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_plate.toml")
}

/// `sph run` on the test case (the library call behind the command), into `out`.
fn sph_run(
    out: &Path,
    overrides: &[String],
    checkpoint_every: Option<u64>,
) -> sph_host::run::Outcome {
    let case = load_case(&case_path(), overrides).unwrap();
    let mut opts = RunOptions::quiet(out.to_path_buf());
    opts.checkpoint_every = checkpoint_every;
    run_case(&case, &opts).unwrap()
}

#[test]
fn run_to_end_gives_the_hash_and_the_checkpoint_bytes_of_sph_run() {
    let dir = tempfile::tempdir().unwrap();
    let every = 100;
    let o = sph_run(dir.path(), &[], Some(every));
    let mut s = Session::from_file(&case_path(), &[], 1).unwrap();
    s.run_to_end().unwrap();
    assert_eq!(s.state_hash(), o.state_hash);
    assert_eq!(s.steps().to_string(), o.get("steps").unwrap());
    // checkpoint.bin holds the kernel's checkpoint of the last step that is a multiple of
    // `every`, followed by a SHA-256 (32 bytes).
    let last = s.steps() / every * every;
    let mut s = Session::from_file(&case_path(), &[], 1).unwrap();
    while s.steps() < last {
        s.step().unwrap();
    }
    let mine = s.checkpoint();
    assert_eq!(mine.len(), s.checkpoint_len());
    let file = std::fs::read(dir.path().join("checkpoint.bin")).unwrap();
    let end = file.len() - 32;
    assert_eq!(
        &file[end - mine.len()..end],
        &mine[..],
        "the kernel's bytes in checkpoint.bin"
    );
}

#[test]
fn a_restored_checkpoint_goes_on_bit_for_bit_and_on_any_thread_count() {
    let mut a = Session::from_file(&case_path(), &[], 1).unwrap();
    a.advance_to(0.2).unwrap();
    let bytes = a.checkpoint();
    a.run_to_end().unwrap();
    let mut b = Session::from_file(&case_path(), &[], 2).unwrap();
    b.restore(&bytes).unwrap();
    b.run_to_end().unwrap();
    assert_eq!(a.state_hash(), b.state_hash());
    // Damaged bytes are refused and change nothing.
    let before = b.state_hash();
    let e = b.restore(&bytes[..bytes.len() - 1]).unwrap_err();
    assert!(matches!(e, SessionError::Checkpoint(_)), "{e:?}");
    assert_eq!(b.state_hash(), before);
}

#[test]
fn fields_ids_gauges_and_probes_read_the_state() {
    let mut s = Session::from_file(&case_path(), &[], 1).unwrap();
    let n = s.n_fluid();
    let mut ids = s.ids();
    ids.sort_unstable();
    assert!(
        ids.iter().enumerate().all(|(k, &i)| i as usize == k),
        "a permutation of 0..n"
    );
    let y = s.field(Field::Y);
    assert!(y.iter().all(|&y| y > 0.0 && y < 0.3));
    let mut small = vec![0.0; n - 1];
    assert!(matches!(
        s.field_into(Field::X, &mut small),
        Err(SessionError::Argument(_))
    ));
    // The first step samples the gauges (at t = 0): the surface near the still depth.
    s.step().unwrap();
    let (t, heights) = s.gauge_sample().expect("a sample at t = 0");
    assert_eq!((t, heights.len()), (0.0, 3));
    assert!(
        heights.iter().all(|h| (h - 0.3).abs() < 0.04),
        "{heights:?}"
    );
    // Hydrostatic pressure at mid-depth, within a few per cent.
    let (p, fill) = s.probe(0.9, 0.15).unwrap();
    assert!(
        (p / (1000.0 * 9.81 * 0.15) - 1.0).abs() < 0.1 && fill > 0.9,
        "{p} {fill}"
    );
    assert!(s.probe(-5.0, 0.1).is_none());
}

#[test]
fn the_plate_force_is_the_plate_top_column_of_forces_csv() {
    let dir = tempfile::tempdir().unwrap();
    sph_run(dir.path(), &[], None);
    let csv = std::fs::read_to_string(dir.path().join("forces.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|&h| h == "plate_top").unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    // Sampled as `sph run` samples: at the first step at or after each multiple of 0.02 s.
    let mut s = Session::from_file(&case_path(), &[], 1).unwrap();
    let mut mine = Vec::new();
    let mut next = 0u64;
    loop {
        let t = s.time();
        if t >= next as f64 * 0.02 {
            while next as f64 * 0.02 <= t {
                next += 1;
            }
            mine.push((
                format!("{t:.6}"),
                format!("{:.6e}", s.plate_force().unwrap()),
            ));
        }
        if s.time() >= s.case().t_end {
            break;
        }
        s.step().unwrap();
    }
    assert_eq!(mine.len(), rows.len());
    for (m, r) in mine.iter().zip(&rows) {
        assert_eq!((&m.0, &m.1), (&r[0], &r[col]));
    }
    // The fluid pushes the plate down with about its weight over the plate, rho0 g D L.
    let f: f64 = rows[1][col].parse().unwrap();
    assert!((f / (1000.0 * 9.81 * 0.3 * 0.6) - 1.0).abs() < 0.15, "{f}");
}

/// A plate driven by the caller with the table's own segment at each step's start gives the
/// table's bits: the kernel evaluates a driven segment with the table's code.
#[test]
fn a_plate_driven_with_the_tables_segments_gives_the_tables_bits() {
    let table = Session::from_file(&case_path(), &[], 1).map(|mut s| {
        s.run_to_end().unwrap();
        s.state_hash()
    });
    let mut s = Session::from_file(&case_path(), &[], 1).unwrap();
    let motion = sph_kernel::motion::PlateMotion::<f64>::new(&s.case().motion).unwrap();
    while s.time() < s.case().t_end {
        let seg = motion.segment(s.time());
        s.drive_plate_segment(seg.t0, seg.top0, seg.v).unwrap();
        s.step().unwrap();
    }
    assert_eq!(Ok(s.state_hash()), table);
    let (top, _) = s.plate_state().unwrap();
    assert_eq!(top, 0.03);
}

#[test]
fn a_driven_plate_moves_and_its_range_is_checked() {
    let mut s = Session::from_file(&case_path(), &[], 1).unwrap();
    s.drive_plate(0.01, 0.1).unwrap();
    for _ in 0..10 {
        s.step().unwrap();
    }
    let (top, v) = s.plate_state().unwrap();
    assert_eq!(v, 0.1);
    assert!((top - (0.01 + 0.1 * s.time())).abs() < 1e-15, "{top}");
    let e = s.drive_plate(0.07, 0.0).unwrap_err();
    assert!(e.to_string().contains("range"), "{e}");
    assert!(s.drive_plate(f64::NAN, 0.0).is_err());
    let mut still = Session::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/still_water.toml"),
        &["dx=0.02".into()],
        1,
    )
    .unwrap();
    assert!(still.drive_plate(0.0, 0.0).is_err());
    assert!(still.plate_force().is_none());
}

#[test]
fn bad_cases_and_a_step_after_a_failure_are_errors_with_sph_runs_message() {
    let e = Session::from_file(Path::new("no/such/case.toml"), &[], 1).unwrap_err();
    assert!(
        matches!(e, SessionError::Input(_)) && e.to_string().contains("no/such/case.toml"),
        "{e}"
    );
    let e = Session::from_file(&case_path(), &["dx=-1".into()], 1).unwrap_err();
    assert!(e.to_string().contains("dx"), "{e}");
    let e = Session::from_toml("text", "name = 1\n", None, &[], 1).unwrap_err();
    assert!(matches!(e, SessionError::Input(_)), "{e}");
    // A blow-up: a speed of sound far too low for the depth compresses the water past its
    // density bounds.
    let mut s = Session::from_file(&case_path(), &["c_s=0.3".into()], 1).unwrap();
    let first = (0..100)
        .find_map(|_| s.step().err())
        .expect("a failed step");
    assert!(matches!(first, SessionError::Numerical(_)), "{first:?}");
    let again = s.step().unwrap_err();
    assert!(
        matches!(again, SessionError::Failed(_)) && again.to_string().contains("earlier failure")
    );
}
