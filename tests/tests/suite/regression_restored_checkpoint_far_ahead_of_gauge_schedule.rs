//! Found by the `checkpoint` fuzz target: a checkpoint whose time is far ahead of
//! its gauge schedule (any bytes restore if the header and particle numbers are right) made
//! the next step hang in `sample_gauges`, which caught up one interval at a time:
//! `while interval * next_sample <= t { next_sample += 1 }`. With t = 1e300 s that loop never
//! ends; with an infinite time it would overflow the counter (a panic in debug builds).
//!
//! Expected: a restored checkpoint with a negative or non-finite time is rejected
//! (`CheckpointError::Time`); with a finite time the step returns promptly, and the gauge
//! schedule moves to the same sample as counting up would: the first k with
//! `interval * k > t`.

use sph_kernel::{CheckpointError, Error, Scene, SceneConfig, Sequential};
use sph_tests::{still_water, Heap};
use std::sync::mpsc;
use std::time::Duration;

/// Offsets in the kernel checkpoint (see `sph_kernel::checkpoint`).
const NEXT_SAMPLE: usize = 28;
const TIME: usize = 44;

fn scene() -> Scene<f64> {
    let cfg = SceneConfig {
        gauges: &[0.3],
        gauge_interval: 0.01,
        ..still_water(0.03)
    };
    Scene::new(&cfg).unwrap()
}

/// The checkpoint of the scene after two steps, with its time replaced by `t`.
fn checkpoint_at(t: f64) -> Vec<u8> {
    let scene = scene();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    for _ in 0..2 {
        sim.step(&Sequential).unwrap();
    }
    let mut ckpt = Vec::new();
    sim.write_checkpoint(|b| ckpt.extend_from_slice(b));
    ckpt[TIME..TIME + 8].copy_from_slice(&t.to_le_bytes());
    ckpt
}

/// Restores `ckpt`, takes one step on another thread (a hang fails the test instead of
/// stalling it) and returns the next gauge sample index the step leaves.
fn next_sample_after_one_step(ckpt: Vec<u8>) -> u64 {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let scene = scene();
        let mut heap = Heap::for_scene(&scene);
        let mut sim = heap.simulation(scene);
        sim.restore_checkpoint(&ckpt).unwrap();
        let _ = sim.step(&Sequential);
        let mut after = Vec::new();
        sim.write_checkpoint(|b| after.extend_from_slice(b));
        let k = u64::from_le_bytes(after[NEXT_SAMPLE..NEXT_SAMPLE + 8].try_into().unwrap());
        let _ = tx.send(k);
    });
    rx.recv_timeout(Duration::from_secs(60))
        .expect("a step after restoring the checkpoint did not return within 60 s")
}

#[test]
fn a_checkpoint_far_ahead_of_its_gauge_schedule_steps_promptly() {
    let interval = scene().gauge_interval;
    // Far enough to count up in the test (1e5 intervals), and far beyond.
    for t in [1000.0, 1e300] {
        let k = next_sample_after_one_step(checkpoint_at(t));
        let mut expected = 0u64;
        if t < 1e6 {
            while interval * expected as f64 <= t {
                expected += 1;
            }
        } else {
            expected = u64::MAX;
        }
        assert_eq!(k, expected, "t = {t}");
    }
}

#[test]
fn a_checkpoint_with_a_negative_or_non_finite_time_is_rejected() {
    let scene = scene();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    for t in [f64::INFINITY, f64::NAN, -1.0] {
        assert_eq!(
            sim.restore_checkpoint(&checkpoint_at(t)),
            Err(Error::Checkpoint(CheckpointError::Time)),
            "t = {t}"
        );
    }
}
