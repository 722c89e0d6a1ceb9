//! A tiny scene whose FNV-1a state hash is pinned in `tests/golden/tiny_scene.fnv`. The same
//! test runs natively and under Miri for other architectures (`.ci/run`):
//! `cargo +nightly miri test -p sph-kernel --test tiny_scene --target s390x-unknown-linux-gnu`
//! (big-endian), `i686-...`, `aarch64-...`: the hash must be the native one.
//! With `RUSTFLAGS="-C target-feature=+avx2,+popcnt"` Miri interprets the AVX2 lanes instead
//! of the scalar ones (`.ci/run`), in f64 against the pinned hash and in f32 against the scalar
//! path.
//! Bless (and say why in the commit): `SPH_BLESS=1 cargo test -p sph-kernel --test tiny_scene`.

use std::io::Write as _;

use sph_kernel::{Checked, Real, Scene, Sequential, Simulation, Storage, VectorPath};

#[path = "common/tiny.rs"]
mod tiny;

const GOLDEN: &str = include_str!("../../tests/golden/tiny_scene.fnv");

/// 45 particles, a plate that rises during the run, 12 steps, Shepard every 5 steps, on the
/// widest vector path the build and the CPU allow: the state hash and the path.
fn tiny_hash() -> (u64, VectorPath) {
    tiny_run::<f64>(None)
}

/// The tiny scene in `R` on `path` (`None`: the default, the widest the CPU has).
fn tiny_run<R: Real>(path: Option<Checked>) -> (u64, VectorPath) {
    let config = tiny::config(&tiny::MOTION);
    let scene = Scene::<R>::new(&config).unwrap();
    let sizes = scene.sizes;
    let mut storage = Box::new(Storage::<R, 8192, 2048, 1024, 1024>::new());
    let mut sim = Simulation::new(scene, storage.buffers(sizes).unwrap()).unwrap();
    if let Some(p) = path {
        sim.set_vector_path(p);
    }
    for _ in 0..tiny::STEPS {
        sim.step(&Sequential).unwrap();
    }
    assert_eq!(sim.n_fluid(), tiny::PARTICLES);
    (sim.state_hash_fnv(), sim.vector_path().path())
}

/// Straight to stdout, past the test harness's capture (and Miri's): what ran is never hidden.
fn say(line: &str) {
    let _ = writeln!(std::io::stdout().lock(), "{line}");
}

#[test]
fn tiny_scene_hash_is_pinned() {
    let (hash, path) = tiny_hash();
    let h = format!("{hash:016x}");
    say(&format!(
        "tiny scene on {} ({}): vector path {}",
        std::env::consts::ARCH,
        if cfg!(miri) { "Miri" } else { "native" },
        path.name()
    ));
    // A build that enables AVX2 (the Miri stage with `-C target-feature=+avx2,+popcnt`) must
    // run the AVX2 lanes, or the stage would check the reference a second time.
    if cfg!(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "popcnt"
    )) {
        assert_ne!(
            path,
            VectorPath::Scalar,
            "an AVX2 build ran the scalar path"
        );
    }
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

/// The f32 lanes (eight to a register on both vector paths) against the scalar reference, where
/// the CPU or the build has a vector path; elsewhere it says so and compares nothing.
#[test]
fn tiny_scene_in_f32_has_the_scalar_bits_on_the_widest_path() {
    let best = VectorPath::best();
    if best.path() == VectorPath::Scalar {
        say("tiny scene in f32: no vector path here, nothing to compare");
        return;
    }
    let (scalar, _) = tiny_run::<f32>(Some(Checked::SCALAR));
    let (vector, path) = tiny_run::<f32>(Some(best));
    say(&format!(
        "tiny scene in f32: scalar and {} compared",
        path.name()
    ));
    assert_eq!(vector, scalar, "f32 on {}", path.name());
}
