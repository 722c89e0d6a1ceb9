//! Every vector path gives the bits of the scalar reference (`sph_kernel::simd`).
//!
//! Random particle clouds, with particles pushed onto walls, onto cell borders, onto the
//! plate's edge regions and closer than dx to each other, are stepped on every path this CPU
//! has; the whole state (every field of every particle, ghosts and gauges included through
//! the state bytes) must be identical to the scalar reference's after each step. The golden
//! files are checked on every path in `golden.rs`. f64 and f32 have vector lanes on AVX2 and
//! AVX-512; fixed point has the scalar lanes on every path.

use sph_kernel::{
    Integrator, PlateConfig, Real, Scene, SceneConfig, Sequential, VectorPath, Viscosity,
    WallMethod,
};
use sph_tests::{still_water, Heap};

/// A small deterministic generator (xorshift64*), so every failure can be replayed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The paths this CPU can run, and the ones it cannot (printed, so a log says what was
/// not covered).
fn paths() -> Vec<sph_kernel::Checked> {
    let mut ok = Vec::new();
    for p in VectorPath::ALL {
        match p.check() {
            Some(c) => ok.push(c),
            None => eprintln!(
                "vector path {} is not available on this CPU: not tested",
                p.name()
            ),
        }
    }
    ok
}

/// Moves particles of `sim` to the hard places of the scene: walls, cell borders, the plate's
/// edge, and near-coincident pairs; small random velocities and densities.
fn scramble<R: Real>(sim: &mut sph_kernel::Simulation<'_, R>, cfg: &SceneConfig<'_>, seed: u64) {
    let mut rng = Rng(seed | 1);
    let n = sim.n_fluid();
    let h = cfg.h_over_dx * cfg.dx;
    let cs = 2.0 * h * (1.0 + 1e-6);
    for i in 0..n {
        if rng.unit() < 0.6 {
            continue;
        }
        let (mut x, mut y) = (
            rng.unit() * cfg.tank_length,
            rng.unit() * cfg.depth.min(cfg.tank_height),
        );
        match rng.next() % 6 {
            0 => x = rng.unit() * 0.5 * cfg.dx, // at the left wall
            1 => y = rng.unit() * 0.5 * cfg.dx, // on the bed
            2 => x = (x / cs).round() * cs,     // on a cell border (grid origin is a cell corner)
            3 => y = (y / cs).round() * cs,
            4 => {
                if let Some(p) = cfg.plate {
                    // around the plate's edge (regions 3, 4, 5)
                    x = p.x1 + (rng.unit() - 0.5) * 4.0 * h;
                    y = rng.unit() * 3.0 * h;
                }
            }
            _ => {} // anywhere
        }
        let x = x.clamp(1e-4, cfg.tank_length - 1e-4);
        let y = y.clamp(1e-4, cfg.tank_height - 1e-4);
        let v = |r: &mut Rng| R::from_f64((r.unit() - 0.5) * 0.2);
        let (vx, vy) = (v(&mut rng), v(&mut rng));
        let rho = R::from_f64(cfg.rho0 * (1.0 + (rng.unit() - 0.5) * 0.01));
        sim.set_particle(i, R::from_f64(x), R::from_f64(y), vx, vy, rho);
    }
    // A few near-coincident pairs (closer than dx/100).
    for k in 0..n.min(8) {
        let (a, b) = (k * 7 % n, (k * 7 + 1) % n);
        let f = sim.fluid();
        let s = f.id.iter().position(|&id| id as usize == a).unwrap();
        let (x, y) = (f.x[s], f.y[s]);
        let eps = R::from_f64(cfg.dx * 1e-3 * (k as f64 + 1.0));
        let rho = R::from_f64(cfg.rho0);
        sim.set_particle(b, x + eps, y, R::ZERO, R::ZERO, rho);
    }
}

fn state<R: Real>(sim: &sph_kernel::Simulation<'_, R>) -> Vec<u8> {
    let mut bytes = Vec::new();
    sim.visit_state(|b| bytes.extend_from_slice(b));
    bytes
}

/// Steps `cfg` scrambled with `seed` on every path and compares each step's state with the
/// scalar reference's.
fn same_bits_on_every_path<R: Real>(what: &str, cfg: &SceneConfig<'_>, seed: u64, steps: u32) {
    let runs: Vec<(String, Vec<Vec<u8>>)> = paths()
        .into_iter()
        .map(|path| {
            let scene = Scene::<R>::new(cfg).unwrap();
            let mut heap = Heap::for_scene(&scene);
            let mut sim = heap.simulation(scene);
            sim.set_vector_path(path);
            scramble(&mut sim, cfg, seed);
            let mut states = Vec::new();
            for _ in 0..steps {
                // A scrambled cloud may fail a step (a particle through a wall): that is a
                // result too, and it must be the same on every path.
                let r = sim.step(&Sequential);
                states.push(state(&sim));
                if r.is_err() {
                    states.push(format!("{r:?}").into_bytes());
                    break;
                }
            }
            (path.path().name().to_string(), states)
        })
        .collect();
    let (ref_name, reference) = &runs[0];
    assert_eq!(ref_name, "scalar");
    for (name, states) in &runs[1..] {
        assert_eq!(
            states.len(),
            reference.len(),
            "{what}, seed {seed}: {name} ran a different number of steps"
        );
        for (k, (a, b)) in reference.iter().zip(states).enumerate() {
            assert!(
                a == b,
                "{what}, seed {seed}: path {name} differs from scalar after step {}",
                k + 1
            );
        }
    }
}

fn motion() -> Vec<(f64, f64)> {
    // The plate rises 0.06 m over the first 0.05 s: it is above 2h at once.
    vec![(0.0, 0.0), (0.05, 0.06), (10.0, 0.06)]
}

#[test]
fn clouds_in_still_water_laminar_xsph() {
    let cfg = SceneConfig {
        tank_length: 0.6,
        fluid_x1: 0.6,
        depth: 0.3,
        ..still_water(0.02)
    };
    for seed in 1..=6 {
        same_bits_on_every_path::<f64>("still water, laminar, XSPH, f64", &cfg, seed, 4);
        same_bits_on_every_path::<f32>("still water, laminar, XSPH, f32", &cfg, seed, 4);
    }
}

#[test]
fn clouds_with_artificial_viscosity_and_dummy_walls() {
    for (walls, visc, xsph) in [
        (
            WallMethod::Dummy,
            Viscosity::Artificial { alpha: 0.02 },
            None,
        ),
        (
            WallMethod::Ghost,
            Viscosity::Artificial { alpha: 0.1 },
            Some(0.5),
        ),
        (WallMethod::Ghost, Viscosity::None, None),
        (WallMethod::Dummy, Viscosity::Laminar { nu: 1e-6 }, None),
    ] {
        let cfg = SceneConfig {
            tank_length: 0.6,
            fluid_x1: 0.4,
            depth: 0.3,
            walls,
            viscosity: visc,
            xsph_eps: xsph,
            integrator: Integrator::Euler,
            ..still_water(0.02)
        };
        for seed in 11..=14 {
            same_bits_on_every_path::<f64>(
                "artificial/none viscosity, dummy/ghost walls",
                &cfg,
                seed,
                3,
            );
        }
    }
}

#[test]
fn clouds_around_the_rising_plate_edge() {
    let m = motion();
    let cfg = SceneConfig {
        tank_length: 1.0,
        fluid_x1: 1.0,
        depth: 0.2,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.4,
            motion: &m,
        }),
        ..still_water(0.02)
    };
    for seed in 21..=26 {
        same_bits_on_every_path::<f64>("plate edge regions, f64", &cfg, seed, 6);
        same_bits_on_every_path::<f32>("plate edge regions, f32", &cfg, seed, 6);
    }
}
