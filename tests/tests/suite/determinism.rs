//! The determinism contract: same inputs, same bits, whatever the thread count.

use sph_host::run::exec::Rayon;
use sph_kernel::{Sequential, CHUNK};
use sph_tests::{run, still_water};

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

#[test]
fn threads_1_2_4_8_give_the_same_bits() {
    // Work is shared out in chunks of CHUNK particles: the scene must have several chunks per
    // thread at 8 threads for the thread count to change who computes what. 18,750 particles
    // (dx = 0.004 m) are 37 chunks, four or five per thread at 8 threads. A plate that rises
    // during the run adds the edge regions' tagged ghosts; the Shepard filter runs every 10
    // steps.
    let motion = [(0.0, 0.0), (0.002, 0.0), (0.02, 0.004), (1.0, 0.004)];
    let cfg = sph_kernel::SceneConfig {
        plate: Some(sph_kernel::PlateConfig {
            x0: 0.0,
            x1: 0.4,
            motion: &motion,
        }),
        ..still_water(0.004)
    };
    let n = sph_kernel::Scene::<f64>::new(&cfg).unwrap().sizes.fluid;
    let chunks = n.div_ceil(CHUNK);
    assert!(chunks >= 4 * 8, "{n} particles are only {chunks} chunks");
    const STEPS: u64 = 60;
    let (steps, reference) = run::<f64, _>(&cfg, 10.0, STEPS, &Sequential, |_| {}).unwrap();
    assert_eq!(steps, STEPS);
    for n in [1, 2, 4, 8] {
        let (_, bytes) = pool(n)
            .install(|| run::<f64, _>(&cfg, 10.0, STEPS, &Rayon, |_| {}))
            .unwrap();
        assert!(
            bytes == reference,
            "{n} threads differ from the sequential run"
        );
    }
}

#[test]
fn two_runs_give_the_same_bits() {
    let cfg = still_water(0.025);
    let a = run::<f32, _>(&cfg, 10.0, 200, &Sequential, |_| {}).unwrap();
    let b = run::<f32, _>(&cfg, 10.0, 200, &Sequential, |_| {}).unwrap();
    assert_eq!(a, b);
}

#[test]
fn symplectic_threads_1_2_4_give_the_same_bits() {
    // A moving plate too: the half step evaluates the plate, ghosts and grid at t + dt/2.
    let motion = [(0.0, 0.0), (0.01, 0.0), (0.05, 0.01), (1.0, 0.01)];
    let cfg = sph_kernel::SceneConfig {
        integrator: sph_kernel::Integrator::Symplectic,
        plate: Some(sph_kernel::PlateConfig {
            x0: 0.0,
            x1: 0.4,
            motion: &motion,
        }),
        ..still_water(0.02)
    };
    let (_, reference) = run::<f64, _>(&cfg, 10.0, 300, &Sequential, |_| {}).unwrap();
    for n in [1, 2, 4] {
        let (_, bytes) = pool(n)
            .install(|| run::<f64, _>(&cfg, 10.0, 300, &Rayon, |_| {}))
            .unwrap();
        assert!(
            bytes == reference,
            "symplectic: {n} threads differ from the sequential run"
        );
    }
}
