//! Benchmark of the kernel step (divan): `cargo bench -p sph-host --bench step`.
//!
//! Scenes: the dam break at DualSPHysics's resolution and smoothing length (dx = 0.01,
//! h/dx = 1.414, 20,000 particles: DualSPHysics's validation case), and the
//! fault-rupture scene at dx = 0.006 in the 5.5 m tank (45,850 particles), on 1 and 2 threads. Each sample is one step after 100 warm-up steps;
//! divan prints the time per step, and the bench prints particle-steps per second and ns per
//! pair from the mean (pairs counted once per step from the state).

use sph_host::case::{parse_case, DEFAULT_CASE};
use sph_host::run::exec::Threads;
use sph_host::run::HostStore;
use sph_kernel::{Scene, Sequential, Simulation};
use std::path::Path;
use std::time::Instant;

fn main() {
    divan::main();
    report();
}

fn with_scene<F: FnOnce(Scene<f64>)>(name: &str, f: F) {
    let cases = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../cases"));
    let case = match name {
        "dam_break" => {
            let text = std::fs::read_to_string(cases.join("dam_break.toml")).unwrap();
            let set = ["dx=0.01".to_string(), "h_over_dx=1.414".to_string()];
            parse_case("dam_break", &text, Some(cases), &set).unwrap()
        }
        _ => parse_case("fault_rupture", DEFAULT_CASE, Some(cases), &[]).unwrap(),
    };
    f(Scene::new(&case.scene_config().unwrap()).unwrap())
}

#[divan::bench(args = ["dam_break", "fault_rupture"], consts = [1, 2], sample_count = 20, sample_size = 5)]
fn step<const THREADS: usize>(bencher: divan::Bencher, scene: &str) {
    with_scene(scene, |scene| {
        let mut heap = HostStore::for_scene(&scene);
        let mut sim = heap.simulation(scene).unwrap();
        let threads = Threads::new(THREADS).unwrap();
        for _ in 0..100 {
            threads.step(&mut sim).unwrap();
        }
        bencher.bench_local(|| threads.step(&mut sim).unwrap());
    });
}

/// Particle-steps per second and ns per pair, measured over 200 steps after warm-up.
fn report() {
    for name in ["dam_break", "fault_rupture"] {
        for threads in [1usize, 2] {
            with_scene(name, |scene| {
                let mut heap = HostStore::for_scene(&scene);
                let mut sim = heap.simulation(scene).unwrap();
                let exec = Threads::new(threads).unwrap();
                for _ in 0..100 {
                    exec.step(&mut sim).unwrap();
                }
                let pairs = count_pairs(&sim);
                let steps = 200;
                let t0 = Instant::now();
                for _ in 0..steps {
                    exec.step(&mut sim).unwrap();
                }
                let s = t0.elapsed().as_secs_f64();
                let n = sim.n_fluid() as f64;
                println!(
                    "{name:14} threads {threads}: {n:.0} particles, {:.2} M particle-steps/s, {:.1} ns per pair ({:.1} neighbours per particle)",
                    n * steps as f64 / s / 1e6,
                    s / steps as f64 / pairs as f64 * 1e9,
                    pairs as f64 / n
                );
            });
        }
    }
    let _ = Sequential;
}

/// Interacting (a, b) pairs of fluid particles a with any point b within 2h, counted by brute
/// force over the grid-sorted fluid positions (approximate: ghosts excluded).
fn count_pairs(sim: &Simulation<'_, f64>) -> u64 {
    let f = sim.fluid();
    let b = sim.boundary();
    let h2 = sim.scene().kernel.support2;
    let cs = 2.0 * sim.scene().kernel.h;
    let mut cells: std::collections::BTreeMap<(i64, i64), Vec<(f64, f64)>> = Default::default();
    for (x, y) in f.x.iter().zip(f.y).chain(b.x.iter().zip(b.y)) {
        cells
            .entry(((x / cs).floor() as i64, (y / cs).floor() as i64))
            .or_default()
            .push((*x, *y));
    }
    let mut pairs = 0u64;
    for (x, y) in f.x.iter().zip(f.y) {
        let (cx, cy) = ((x / cs).floor() as i64, (y / cs).floor() as i64);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = cells.get(&(cx + dx, cy + dy)) {
                    pairs += v
                        .iter()
                        .filter(|(bx, by)| (x - bx).powi(2) + (y - by).powi(2) < h2)
                        .count() as u64;
                }
            }
        }
    }
    pairs
}
