//! Every vector path gives the bits of the scalar reference (`sph_kernel::simd`).
//!
//! Random particle clouds, with particles pushed onto walls, onto cell borders, onto the
//! plate's edge regions and closer than dx to each other, are stepped on every path this CPU
//! has; the whole state (every field of every particle, ghosts and gauges included through
//! the state bytes) must be identical to the scalar reference's after each step. The golden
//! files are checked on every path in `golden.rs`. f64 and f32 have vector lanes on AVX2 and
//! AVX-512; fixed point has the scalar lanes on every path.
//!
//! Every effect is covered at h/dx 1.5 and 3, in f64 and f32: at h/dx 3 a particle has about
//! 110 fluid neighbours and a stencil row holds over 100 candidates, so the neighbour list is
//! emptied part way (more than 64 neighbours from one source) and long runs are cut into
//! pieces. The paths are compared with each other, never with stored hashes, so the tests
//! hold for any order of sums. `SPH_REQUIRE_PATHS=avx512,avx2` makes a path this CPU lacks a
//! failure instead of a skip; each test names on stdout the paths it ran and skipped.

use sph_kernel::{
    Checked, DensityDiffusion, DensityFilter, Integrator, PlateConfig, RampConfig, RampWalls, Real,
    Scene, SceneConfig, Sequential, Viscosity, WallMethod,
};
use sph_tests::{still_water, vector_paths, Heap};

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
        let mut y = y.clamp(1e-4, cfg.tank_height - 1e-4);
        // Not inside the ramp (a particle there fails the first step on every path).
        if let Some(floor) = sim
            .scene()
            .dummies
            .ramp
            .and_then(|r| r.floor(R::from_f64(x)))
        {
            y = y.max(floor.to_f64() + 0.3 * cfg.dx);
        }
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

/// Steps `cfg` scrambled with `seed` on every path in `paths` (the scalar reference first)
/// and compares each step's state with the reference's; returns the steps that succeeded.
fn same_bits_on_every_path<R: Real>(
    paths: &[Checked],
    what: &str,
    cfg: &SceneConfig<'_>,
    seed: u64,
    steps: u32,
) -> usize {
    let runs: Vec<(String, Vec<Vec<u8>>, usize)> = paths
        .iter()
        .map(|&path| {
            let scene = Scene::<R>::new(cfg).unwrap_or_else(|e| panic!("{what}: {e}"));
            let mut heap = Heap::for_scene(&scene);
            let mut sim = heap.simulation(scene);
            sim.set_vector_path(path);
            scramble(&mut sim, cfg, seed);
            let (mut states, mut ok) = (Vec::new(), 0);
            for _ in 0..steps {
                // A scrambled cloud may fail a step (a particle through a wall): that is a
                // result too, and it must be the same on every path.
                let r = sim.step(&Sequential);
                states.push(state(&sim));
                if r.is_err() {
                    states.push(format!("{r:?}").into_bytes());
                    break;
                }
                ok += 1;
            }
            (path.path().name().to_string(), states, ok)
        })
        .collect();
    let (ref_name, reference, ok) = &runs[0];
    assert_eq!(ref_name, "scalar");
    for (name, states, _) in &runs[1..] {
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
    *ok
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
    let paths = vector_paths("clouds in still water");
    for seed in 1..=6 {
        same_bits_on_every_path::<f64>(&paths, "still water, laminar, XSPH, f64", &cfg, seed, 4);
        same_bits_on_every_path::<f32>(&paths, "still water, laminar, XSPH, f32", &cfg, seed, 4);
    }
}

#[test]
fn clouds_with_artificial_viscosity_and_dummy_walls() {
    let paths = vector_paths("clouds with artificial viscosity and dummy walls");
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
                &paths,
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
    let paths = vector_paths("clouds around the rising plate's edge");
    for seed in 21..=26 {
        same_bits_on_every_path::<f64>(&paths, "plate edge regions, f64", &cfg, seed, 6);
        same_bits_on_every_path::<f32>(&paths, "plate edge regions, f32", &cfg, seed, 6);
    }
}

/// One effect of the pair loops, the filters or the boundary: how a scene is changed to call
/// for it.
struct Effect {
    name: &'static str,
    set: fn(&mut SceneConfig<'_>),
}

/// Every effect a scene can call for, each on top of the small tank of [`effect_tank`].
const EFFECTS: [Effect; 9] = [
    Effect {
        name: "laminar viscosity, XSPH, Shepard filter, Verlet",
        set: |c| {
            c.viscosity = Viscosity::Laminar { nu: 1e-6 };
            c.xsph_eps = Some(0.5);
            c.shepard_period = Some(2);
        },
    },
    Effect {
        name: "artificial viscosity, MLS filter, Euler",
        set: |c| {
            c.viscosity = Viscosity::Artificial { alpha: 0.05 };
            c.xsph_eps = None;
            c.shepard_period = Some(2);
            c.density_filter = DensityFilter::Mls;
            c.integrator = Integrator::Euler;
        },
    },
    Effect {
        name: "no viscosity, Molteni diffusion, symplectic",
        set: |c| {
            c.viscosity = Viscosity::None;
            c.xsph_eps = None;
            c.shepard_period = None;
            c.density_diffusion = DensityDiffusion::Molteni { delta: 0.1 };
            c.integrator = Integrator::Symplectic;
        },
    },
    Effect {
        name: "Fourtakas diffusion, artificial viscosity, XSPH",
        set: |c| {
            c.viscosity = Viscosity::Artificial { alpha: 0.02 };
            c.xsph_eps = Some(0.3);
            c.density_diffusion = DensityDiffusion::Fourtakas { delta: 0.1 };
        },
    },
    Effect {
        name: "dummy walls, Morris viscosity, Molteni diffusion",
        set: |c| {
            c.walls = WallMethod::Dummy;
            c.density_diffusion = DensityDiffusion::Molteni { delta: 0.1 };
        },
    },
    Effect {
        name: "ghost walls without the hydrostatic correction, plate edge bed regions",
        set: |c| {
            c.hydrostatic_ghosts = false;
            c.edge_bed_regions = true;
        },
    },
    Effect {
        name: "mirrored ramp (per-point masses), Shepard filter",
        set: |c| {
            c.ramp = Some(RAMP);
            c.ramp_walls = RampWalls::Mirror;
            c.shepard_period = Some(2);
        },
    },
    Effect {
        name: "mirrored ramp (per-point masses), MLS filter, Fourtakas diffusion",
        set: |c| {
            c.ramp = Some(RAMP);
            c.ramp_walls = RampWalls::Mirror;
            c.shepard_period = Some(3);
            c.density_filter = DensityFilter::Mls;
            c.density_diffusion = DensityDiffusion::Fourtakas { delta: 0.1 };
        },
    },
    Effect {
        name: "dummy ramp, artificial viscosity, XSPH",
        set: |c| {
            c.walls = WallMethod::Dummy;
            c.ramp = Some(RAMP);
            c.viscosity = Viscosity::Artificial { alpha: 0.05 };
            c.xsph_eps = Some(0.5);
        },
    },
];

/// The ramp of the effect scenes: against the plate's edge, as in the paper (its foot before
/// the right wall at either h/dx).
const RAMP: RampConfig = RampConfig {
    x0: 0.4,
    height: 0.05,
    length: 0.4,
};

/// A small tank with a rising plate: 1.2 m long, water 0.3 m deep, spacing `dx`, `h_over_dx`.
fn effect_tank<'a>(dx: f64, h_over_dx: f64, motion: &'a [(f64, f64)]) -> SceneConfig<'a> {
    SceneConfig {
        tank_length: 1.2,
        tank_height: 0.8,
        fluid_x1: 1.2,
        depth: 0.3,
        h_over_dx,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.4,
            motion,
        }),
        ..still_water(dx)
    }
}

/// The largest number of fluid neighbours (closer than 2h) of a fluid particle.
fn most_neighbours(cfg: &SceneConfig<'_>) -> usize {
    let scene = Scene::<f64>::new(cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let sim = heap.simulation(scene);
    let f = sim.fluid();
    let support2 = (2.0 * cfg.h_over_dx * cfg.dx).powi(2);
    (0..sim.n_fluid())
        .map(|a| {
            (0..sim.n_fluid())
                .filter(|&b| (f.x[a] - f.x[b]).powi(2) + (f.y[a] - f.y[b]).powi(2) < support2)
                .count()
                - 1
        })
        .max()
        .unwrap_or(0)
}

/// Every effect at h/dx `hod` in f64 and f32, two seeds each, on every path.
fn every_effect_at(hod: f64, dx: f64) {
    let m = [(0.0, 0.0), (0.02, 0.012), (10.0, 0.012)];
    let paths = vector_paths(&format!("every effect at h/dx {hod}"));
    for e in &EFFECTS {
        let mut cfg = effect_tank(dx, hod, &m);
        (e.set)(&mut cfg);
        let what = format!("{}, h/dx {hod}", e.name);
        let mut ok = 0;
        for seed in [31, 32] {
            ok += same_bits_on_every_path::<f64>(&paths, &format!("{what}, f64"), &cfg, seed, 4);
            ok += same_bits_on_every_path::<f32>(&paths, &format!("{what}, f32"), &cfg, seed, 4);
        }
        // Compared states after steps, not only failures at the first step.
        assert!(ok >= 8, "{what}: only {ok} of 16 steps ran");
    }
}

#[test]
fn every_effect_at_h_over_dx_1_5() {
    every_effect_at(1.5, 0.03);
}

#[test]
fn every_effect_at_h_over_dx_3_with_more_than_64_neighbours() {
    let m = [(0.0, 0.0), (10.0, 0.0)];
    // The scene exercises what the test is about: more neighbours from one source than the
    // list takes before it is emptied (64), and stencil rows longer than one piece.
    let n = most_neighbours(&effect_tank(0.03, 3.0, &m));
    assert!(n > 64, "at most {n} neighbours");
    every_effect_at(3.0, 0.03);
}
