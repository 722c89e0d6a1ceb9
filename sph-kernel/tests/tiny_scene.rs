//! A tiny scene whose FNV-1a state hash is pinned in `tests/golden/tiny_scene.fnv`. The same
//! test runs natively and under Miri for other architectures (`.ci/run`):
//! `cargo +nightly miri test -p sph-kernel --test tiny_scene --target s390x-unknown-linux-gnu`
//! (big-endian), `i686-...`, `aarch64-...`: the hash must be the native one.
//! Bless (and say why in the commit): `SPH_BLESS=1 cargo test -p sph-kernel --test tiny_scene`.

use std::io::Write as _;

use sph_kernel::{PlateConfig, Scene, SceneConfig, Sequential, Simulation, Storage};

const GOLDEN: &str = include_str!("../../tests/golden/tiny_scene.fnv");

/// 45 particles, a plate that rises during the run, 12 steps, Shepard every 5 steps.
fn tiny_hash() -> u64 {
    let motion = [(0.0, 0.0), (0.01, 0.0), (0.05, 0.004), (1.0, 0.004)];
    let config = SceneConfig {
        dx: 0.04,
        tank_length: 0.6,
        fluid_x1: 0.6,
        depth: 0.12,
        h_over_dx: 1.5,
        shepard_period: Some(5),
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.3,
            motion: &motion,
        }),
        gauges: &[0.3],
        ..SceneConfig::default()
    };
    let scene = Scene::<f64>::new(&config).unwrap();
    let mut storage = Box::new(Storage::<f64, 8192, 2048, 1024, 1024>::new());
    let mut sim = Simulation::new(scene, storage.buffers(config_sizes(&config)).unwrap()).unwrap();
    for _ in 0..12 {
        sim.step(&Sequential).unwrap();
    }
    assert_eq!(sim.n_fluid(), 45);
    sim.state_hash_fnv()
}

fn config_sizes(c: &SceneConfig<'_>) -> sph_kernel::Sizes {
    Scene::<f64>::new(c).unwrap().sizes
}

#[test]
fn tiny_scene_hash_is_pinned() {
    let h = format!("{:016x}", tiny_hash());
    // Bless only with SPH_BLESS=1 exactly; any other value is an error, not a compare.
    match std::env::var_os("SPH_BLESS") {
        None => {}
        Some(v) if v == "1" => {
            let path = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../tests/golden/tiny_scene.fnv"
            );
            let what = if GOLDEN.trim() == h {
                "unchanged"
            } else {
                "rewritten"
            };
            std::fs::write(path, format!("{h}\n")).unwrap();
            // Straight to stdout, past the test harness's capture: a bless is never silent.
            let _ = writeln!(std::io::stdout().lock(), "SPH_BLESS: {what} {path}");
            return;
        }
        Some(v) => {
            panic!("SPH_BLESS={v:?}: set SPH_BLESS=1 to rewrite the pinned hash, or unset it")
        }
    }
    assert_eq!(
        h,
        GOLDEN.trim(),
        "tiny scene hash on {}",
        std::env::consts::ARCH
    );
}
