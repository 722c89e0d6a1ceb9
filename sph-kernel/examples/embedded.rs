//! Embedding the kernel as another deterministic simulator would: statically sized storage
//! (no allocation anywhere), its own time loop calling the kernel's step, and the state hash
//! at the end. Run: `cargo run --release -p sph-kernel --example embedded`.
//!
//! The scene is the still-water tank at dx = 0.04 m (75 particles). A program without an
//! allocator would put `Storage` in a `static` or in its own arena; here it lives on `main`'s
//! stack (about 230 KiB).

use sph_kernel::{Scene, SceneConfig, Sequential, Simulation, Storage};

/// Capacities of the four flat buffers (checked against the scene's needs at run time).
type Store = Storage<f64, 16384, 4096, 2048, 2048>;

fn main() {
    let config = SceneConfig {
        dx: 0.04,
        tank_length: 0.6,
        fluid_x1: 0.6,
        depth: 0.2,
        h_over_dx: 1.5,
        ..SceneConfig::default()
    };
    let scene = Scene::<f64>::new(&config).expect("valid scene");
    let sizes = scene.sizes;
    let mut storage = Store::new();
    let buffers = storage.buffers(sizes).expect("the storage fits the scene");
    let mut sim = Simulation::new(scene, buffers).expect("initial state");
    // The host simulator's own loop: a fixed number of kernel steps per outer tick.
    for tick in 0..10 {
        for _ in 0..20 {
            if let Err(e) = sim.step(&Sequential) {
                println!("tick {tick}: {e}");
                return;
            }
        }
    }
    println!(
        "particles {} steps {} t {:.6} s",
        sim.n_fluid(),
        sim.steps(),
        sim.time()
    );
    println!("state-hash-fnv64: {:016x}", sim.state_hash_fnv());
}
