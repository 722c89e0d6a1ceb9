//! One still-water run with a chosen set of effects, for the effects benchmark
//! (`studies/effects_callgrind.sh` counts its instructions under callgrind).
//! Usage: `cargo run --release -p sph-host --example effects -- VARIANT` with VARIANT one of
//! `off`, `laminar`, `artificial`, `xsph`, `shepard`, `hydrostatic`, `gravity`, `all`.
//! `off` is the bare scheme: continuity and pressure only, no gravity (the tank is then at
//! uniform pressure), every optional effect absent.

use sph_kernel::{Scene, SceneConfig, Sequential, Viscosity};

fn main() {
    let v = std::env::args().nth(1).unwrap_or_else(|| "off".into());
    let mut c = SceneConfig {
        dx: 0.02,
        h_over_dx: 1.5,
        c_s: Some(17.155),
        g: 0.0,
        viscosity: Viscosity::None,
        xsph_eps: None,
        shepard_period: None,
        hydrostatic_ghosts: false,
        ..SceneConfig::default()
    };
    let on = |name: &str| v == name || v == "all";
    if on("laminar") {
        c.viscosity = Viscosity::Laminar { nu: 1.0e-6 };
    }
    if on("artificial") && v != "all" {
        c.viscosity = Viscosity::Artificial { alpha: 0.02 };
    }
    if on("xsph") {
        c.xsph_eps = Some(0.5);
    }
    if on("shepard") {
        c.shepard_period = Some(10);
    }
    if on("hydrostatic") {
        c.hydrostatic_ghosts = true;
        c.g = 9.81;
    }
    if on("gravity") {
        c.g = 9.81;
    }
    let scene = Scene::<f64>::new(&c).expect("scene");
    let s = scene.sizes;
    let (mut r, mut u, mut b) = (
        vec![0.0; s.reals()],
        vec![0u32; s.u32s()],
        vec![0u8; s.u8s()],
    );
    let mut d = vec![sph_kernel::Deriv::ZERO; s.derivs()];
    let buffers = sph_kernel::Buffers::split(&mut r, &mut u, &mut b, &mut d, s).unwrap();
    let mut sim = sph_kernel::Simulation::new(scene, buffers).unwrap();
    for _ in 0..100 {
        sim.step(&Sequential).unwrap();
    }
    println!(
        "{v}: {} particles, 100 steps, fnv {:016x}",
        sim.n_fluid(),
        sim.state_hash_fnv()
    );
}
