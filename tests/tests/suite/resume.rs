//! A checkpoint at step k resumed to step N equals the uninterrupted run to the bit; a corrupt
//! or mismatched checkpoint is an error, never a silent restart.

use sph_host::case::{parse_case, DEFAULT_CASE};
use sph_host::error::RunError;
use sph_host::run::{run_case, RunOptions};
use sph_kernel::{CheckpointError, Error, PlateConfig, Scene, SceneConfig, Sequential};
use sph_tests::{cases_dir, still_water, Heap};

fn state(sim: &sph_kernel::Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.visit_state(|b| v.extend_from_slice(b));
    v
}

#[test]
fn kernel_checkpoint_resumes_bit_for_bit() {
    // A moving plate, Verlet, Shepard: everything that carries state between steps.
    let motion = [(0.0, 0.0), (0.02, 0.0), (0.1, 0.01), (1.0, 0.01)];
    let cfg = SceneConfig {
        tank_length: 1.5,
        fluid_x1: 1.5,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.6,
            motion: &motion,
        }),
        gauges: &[0.6, 1.0],
        ..still_water(0.03)
    };
    let n_total = 600;
    let scene = Scene::<f64>::new(&cfg).unwrap();
    assert_eq!(scene.shepard_period, Some(10));
    let mut heap = Heap::for_scene(&scene);
    let mut full = heap.simulation(scene.clone());
    for _ in 0..n_total {
        full.step(&Sequential).unwrap();
    }
    // 260 and 280: the next step filters (280 is also a periodic Euler step), so the
    // checkpoint writes the density in place of Verlet's previous density (dead on that Euler
    // step, see `write_checkpoint`); 257: an ordinary Verlet step follows.
    let (mut resumed, mut ckpt) = (None, Vec::new());
    let mut heap3 = Heap::for_scene(&scene);
    for k in [260, 280, 257] {
        let mut heap2 = Heap::for_scene(&scene);
        let mut first = heap2.simulation(scene.clone());
        for _ in 0..k {
            first.step(&Sequential).unwrap();
        }
        ckpt.clear();
        first.write_checkpoint(|b| ckpt.extend_from_slice(b));
        assert_eq!(ckpt.len(), first.checkpoint_len());
        let mut sim = heap3.simulation(scene.clone());
        sim.restore_checkpoint(&ckpt).unwrap();
        assert_eq!(sim.steps(), k);
        while sim.steps() < n_total {
            sim.step(&Sequential).unwrap();
        }
        assert!(
            state(&sim) == state(&full),
            "run resumed at step {k} differs from the uninterrupted one"
        );
        resumed = Some(sim);
    }
    let mut resumed = resumed.expect("resumed above");

    // Rejections leave the state alone.
    let before = state(&resumed);
    let mut bad = ckpt.clone();
    bad[0] = b'X';
    assert_eq!(
        resumed.restore_checkpoint(&bad),
        Err(Error::Checkpoint(CheckpointError::Format))
    );
    assert_eq!(
        resumed.restore_checkpoint(&ckpt[..ckpt.len() - 1]),
        Err(Error::Checkpoint(CheckpointError::Length))
    );
    let other = Scene::<f64>::new(&still_water(0.025)).unwrap();
    let mut heap4 = Heap::for_scene(&other);
    let mut other_sim = heap4.simulation(other);
    assert_eq!(
        other_sim.restore_checkpoint(&ckpt),
        Err(Error::Checkpoint(CheckpointError::Particles))
    );
    assert!(state(&resumed) == before);

    // The same checkpoint in pieces (the host streams its file): any piece size, the same
    // state and so the same continuation.
    let whole = resumed_at(&scene, &ckpt);
    for size in [1, 7, 68, 1000, 65536] {
        let mut heap5 = Heap::for_scene(&scene);
        let mut sim = heap5.simulation(scene.clone());
        sim.restore_checkpoint_from(|sink| ckpt.chunks(size).for_each(&mut *sink))
            .unwrap();
        assert!(state(&sim) == whole, "pieces of {size}");
    }
    // A repeated particle number is rejected, and nothing changes.
    let record = 4 + 8 * 8;
    let first = 4 + 4 + 4 + 4 * 8 + 8;
    let mut dup = ckpt.clone();
    dup.copy_within(first..first + 4, first + record);
    assert_eq!(
        resumed.restore_checkpoint(&dup),
        Err(Error::Checkpoint(CheckpointError::Format))
    );
    // Bytes past the end are a length error.
    let mut long = ckpt.clone();
    long.push(0);
    assert_eq!(
        resumed.restore_checkpoint(&long),
        Err(Error::Checkpoint(CheckpointError::Length))
    );
    assert!(state(&resumed) == before);
    // A source whose second pass differs from its first is caught.
    let mut pass = 0;
    let mut other_state = ckpt.clone();
    other_state[first + 4] ^= 1;
    assert_eq!(
        resumed.restore_checkpoint_from(|sink| {
            pass += 1;
            sink(if pass == 1 { &ckpt } else { &other_state })
        }),
        Err(Error::Checkpoint(CheckpointError::Changed))
    );
}

/// A fresh simulation of `scene` restored from `ckpt` in one piece.
fn resumed_at(scene: &Scene<f64>, ckpt: &[u8]) -> Vec<u8> {
    let mut heap = Heap::for_scene(scene);
    let mut sim = heap.simulation(scene.clone());
    sim.restore_checkpoint(ckpt).unwrap();
    state(&sim)
}

fn case(overrides: &[&str]) -> sph_host::case::Case {
    let mut o: Vec<String> = vec!["tank.length=1.5".into(), "dx=0.03".into()];
    o.extend(overrides.iter().map(|s| s.to_string()));
    parse_case("fault_rupture", DEFAULT_CASE, Some(&cases_dir()), &o).unwrap()
}

fn opts(
    out: &std::path::Path,
    every: Option<u64>,
    resume: Option<std::path::PathBuf>,
) -> RunOptions {
    RunOptions {
        force: true,
        checkpoint_every: every,
        resume,
        ..RunOptions::quiet(out.to_path_buf())
    }
}

#[test]
fn host_checkpoint_resumes_and_rejects_corrupt_or_foreign_files() {
    let tmp = tempfile::tempdir().unwrap();
    let full = run_case(
        &case(&["run.t_end=1.3"]),
        &opts(&tmp.path().join("full"), None, None),
    )
    .unwrap();
    let a = tmp.path().join("a");
    run_case(&case(&["run.t_end=1.15"]), &opts(&a, Some(1000), None)).unwrap();
    let ck = a.join("checkpoint.bin");
    let resumed = run_case(
        &case(&["run.t_end=1.3"]),
        &opts(&tmp.path().join("b"), None, Some(ck.clone())),
    )
    .unwrap();
    assert_eq!(resumed.state_hash, full.state_hash);
    // The gauge series is continued too.
    let g_full = std::fs::read_to_string(tmp.path().join("full/gauges.csv")).unwrap();
    let g_res = std::fs::read_to_string(tmp.path().join("b/gauges.csv")).unwrap();
    assert_eq!(g_full, g_res);

    // Corrupt: one byte flipped.
    let mut bytes = std::fs::read(&ck).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    let bad = tmp.path().join("bad.bin");
    std::fs::write(&bad, &bytes).unwrap();
    match run_case(&case(&[]), &opts(&tmp.path().join("c"), None, Some(bad))) {
        Err(RunError::Input(e)) => assert!(e.message.contains("corrupt"), "{e}"),
        other => panic!("expected an input error, got {other:?}"),
    }
    // Another case's settings.
    match run_case(
        &case(&["cfl=0.15"]),
        &opts(&tmp.path().join("d"), None, Some(ck)),
    ) {
        Err(RunError::Input(e)) => assert!(e.message.contains("another case"), "{e}"),
        other => panic!("expected an input error, got {other:?}"),
    }
}
