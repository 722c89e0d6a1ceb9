//! The sloped ramp walled by mirror particles (SPEC 3.3, `ramp.walls = "mirror"`) together with
//! ghost walls elsewhere: the ghosts themselves (unit tests in sph-kernel's boundary.rs), a still
//! tank with the ramp stays at rest, and a fault-rupture run with the ramp stays finite with a
//! bounded pressure noise along the slope, compared with the dummy-particle ramp.

use sph_kernel::boundary::{Ghost, Walls};
use sph_kernel::dummies::Ramp;
use sph_kernel::motion::PlateState;
use sph_kernel::{
    PlateConfig, RampConfig, RampWalls, Scene, SceneConfig, Sequential, Simulation, WallMethod,
};
use sph_tests::{still_water, Heap};

const RAMP: RampConfig = RampConfig {
    x0: 0.6,
    height: 0.06,
    length: 0.224,
};

/// The ramp with a foot rounded as the scene rounds it for the support radius `reach` (3h).
fn ramp_f64(reach: f64) -> Ramp<f64> {
    Ramp {
        x0: RAMP.x0,
        height: RAMP.height,
        length: RAMP.length,
        foot: 1.5 * reach,
    }
}

/// A 2 m tank, 1.5 m high, 0.3 m of water, the ramp at 0.6 m, walled as `walls` says.
fn tank<'a>(dx: f64, mirror: bool, plate: Option<PlateConfig<'a>>) -> SceneConfig<'a> {
    SceneConfig {
        tank_length: 2.0,
        tank_height: 1.5,
        fluid_x1: 2.0,
        plate,
        ramp: Some(RAMP),
        walls: if mirror {
            WallMethod::Ghost
        } else {
            WallMethod::Dummy
        },
        ramp_walls: if mirror {
            RampWalls::Mirror
        } else {
            RampWalls::Dummy
        },
        ..still_water(dx)
    }
}

/// The plate's smooth (1 - cos) rise of `rise` \[m\] from `t0` over `duration` \[s\].
fn motion(rise: f64, t0: f64, duration: f64) -> Vec<(f64, f64)> {
    let mut v = vec![(0.0, 0.0), (t0, 0.0)];
    for k in 1..=20 {
        let s = k as f64 / 20.0;
        v.push((
            t0 + duration * s,
            rise / 2.0 * (1.0 - (std::f64::consts::PI * s).cos()),
        ));
    }
    v.push((100.0, rise));
    v
}

/// Pressure noise along the slope \[Pa\]: over the fluid particles within 2h of the slope (their
/// projection on it), the rms of `p_a - pbar_a`, where `pbar_a` is the kernel-weighted mean
/// pressure of the fluid around a (a included): the particle-to-particle scatter that the paper
/// reports as an unstable pressure field, not the smooth hydrostatic and wave pressure.
fn slope_pressure_noise(sim: &Simulation<'_, f64>) -> (f64, usize) {
    let f = sim.fluid();
    let k = sim.scene().kernel;
    let reach = 2.0 * k.h;
    let r = ramp_f64(reach);
    let (nx, ny, len) = r.normal();
    let (mut sum2, mut count) = (0.0, 0);
    for a in 0..sim.n_fluid() {
        let (d, s) = r.slope_coordinates(nx, ny, f.x[a], f.y[a]);
        if !(d < reach && (0.0..=len).contains(&s)) {
            continue;
        }
        let (mut pw, mut w) = (0.0, 0.0);
        for b in 0..sim.n_fluid() {
            let (rx, ry) = (f.x[a] - f.x[b], f.y[a] - f.y[b]);
            let wab = k.w((rx * rx + ry * ry).sqrt());
            pw += f.p[b] * wab;
            w += wab;
        }
        let dev = f.p[a] - pw / w;
        sum2 += dev * dev;
        count += 1;
    }
    ((sum2 / count.max(1) as f64).sqrt(), count)
}

/// What a checked run saw.
struct Seen {
    /// Largest |rho/rho0 - 1|.
    density: f64,
    /// Largest |rho/rho0 - 1| after `t_quiet`.
    density_after: f64,
    /// Largest speed after `t_quiet` \[m/s\].
    speed: f64,
    /// Where and when (x, y, t) it was.
    fastest: (f64, f64, f64),
    /// Largest speed after `t_quiet` within 0.1 m of the slope's foot \[m/s\].
    foot_speed: f64,
    /// Largest speed after `t_quiet` within 0.1 m of the ramp's top \[m/s\].
    top_speed: f64,
    /// Largest pressure noise along the slope at the sample times \[Pa\].
    noise: f64,
    /// Wall reflections (the safety net).
    reflections: u64,
}

/// Runs `cfg` to `t_end`, checking after every step: every value finite, no particle inside the
/// ramp, the plate or below the bed, none outside the tank, density within `band` of rho0.
/// Samples the pressure noise along the slope every `noise_every` \[s\] from `t_quiet` on.
fn run_checked(
    name: &str,
    cfg: &SceneConfig<'_>,
    t_end: f64,
    band: f64,
    t_quiet: f64,
    noise_every: f64,
) -> Seen {
    let scene = Scene::<f64>::new(cfg).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    let motion = match cfg.plate {
        Some(p) if !p.motion.is_empty() => {
            sph_kernel::motion::PlateMotion::<f64>::new(p.motion).unwrap()
        }
        _ => sph_kernel::motion::PlateMotion::at_rest(),
    };
    let mut seen = Seen {
        density: 0.0,
        density_after: 0.0,
        speed: 0.0,
        fastest: (0.0, 0.0, 0.0),
        foot_speed: 0.0,
        top_speed: 0.0,
        noise: 0.0,
        reflections: 0,
    };
    let mut next_noise = t_quiet;
    while sim.time() < t_end {
        if let Err(e) = sim.step(&Sequential) {
            panic!("{name}: step {} failed: {e}", sim.steps());
        }
        let t = sim.time();
        let walls = Walls::<f64> {
            length: cfg.tank_length,
            reach: 0.0,
            plate: cfg.plate.map(|p| (p.x0, p.x1, motion.state(t))),
            ramp: sim.scene().ramp,
        };
        let f = sim.fluid();
        for i in 0..sim.n_fluid() {
            let (x, y, vx, vy, rho) = (f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i]);
            let at = format!("{name}: step {}, t = {t:.4} s, particle {i}", sim.steps());
            assert!(
                [x, y, vx, vy, rho].iter().all(|v| v.is_finite()),
                "{at}: non-finite state"
            );
            assert!(
                (0.0..=cfg.tank_length).contains(&x) && y <= cfg.tank_height,
                "{at}: outside the tank at ({x}, {y})"
            );
            assert!(
                y >= walls.floor(x) - 1e-12,
                "{at}: inside a solid at ({x}, {y}), floor {}",
                walls.floor(x)
            );
            let dev = (rho / cfg.rho0 - 1.0).abs();
            assert!(
                dev <= band,
                "{at} at ({x:.4}, {y:.4}): |rho/rho0 - 1| = {dev} > {band}"
            );
            seen.density = seen.density.max(dev);
            if t >= t_quiet {
                seen.density_after = seen.density_after.max(dev);
                let u = (vx * vx + vy * vy).sqrt();
                if u > seen.speed {
                    seen.fastest = (x, y, t);
                }
                seen.speed = seen.speed.max(u);
                let (fx, fy) = (x - (RAMP.x0 + RAMP.length), y);
                if fx * fx + fy * fy < 0.1 * 0.1 {
                    seen.foot_speed = seen.foot_speed.max(u);
                }
                let (tx, ty) = (x - RAMP.x0, y - RAMP.height);
                if tx * tx + ty * ty < 0.1 * 0.1 {
                    seen.top_speed = seen.top_speed.max(u);
                }
            }
        }
        if t >= next_noise {
            seen.noise = seen.noise.max(slope_pressure_noise(&sim).0);
            next_noise += noise_every;
        }
    }
    seen.reflections = sim.wall_reflections();
    seen
}

#[test]
fn a_ghost_of_the_slope_mirrored_back_is_the_particle() {
    // Through the kernel's own ghost generation: a particle above the slope gets a ghost; the
    // ghost's own mirror across the slope is the particle again (position and velocity).
    let r = ramp_f64(0.03);
    let (nx, ny, _) = r.normal();
    let w = Walls::<f64> {
        length: 2.0,
        reach: 0.03,
        plate: None,
        ramp: Some(r),
    };
    let mut n = 0;
    for i in 0..40 {
        // Along the straight slope, short of the rounded foot (from x = 0.78 m).
        let x = 0.65 + 0.003 * i as f64;
        let y = r.surface(x).unwrap() + 0.0007 * (i % 7 + 1) as f64;
        let (vx, vy) = (0.2 - 0.01 * i as f64, -0.1 + 0.005 * i as f64);
        let mut g: Vec<Ghost<f64>> = Vec::new();
        w.ghosts(x, y, vx, vy, w.region(x, y), |gh| g.push(gh));
        let (d, _) = r.slope_coordinates(nx, ny, x, y);
        let s = g
            .iter()
            .find(|g| {
                let (gd, _) = r.slope_coordinates(nx, ny, g.x, g.y);
                (gd + d).abs() < 1e-12
            })
            .unwrap_or_else(|| panic!("({x}, {y}) has no slope ghost: {g:?}"));
        let back = r.reflect(nx, ny, s.x, s.y, s.vx, s.vy);
        for (a, b) in [(back.0, x), (back.1, y), (back.2, vx), (back.3, vy)] {
            assert!((a - b).abs() < 1e-13, "({x}, {y}): {a} != {b}");
        }
        n += 1;
    }
    assert_eq!(n, 40);
}

#[test]
fn ramp_ghosts_lie_in_the_solid_while_the_plate_rises() {
    // Random-ish particles near the ramp, the plate's top anywhere from the bed to the ramp's top:
    // every ghost lies below the floor (bed, plate top or slope), never in the fluid, and a
    // particle right above the slope always has a ghost below it.
    let r = ramp_f64(0.036);
    let (nx, ny, len) = r.normal();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..20_000 {
        let top = 0.06 * rnd();
        let w = Walls::<f64> {
            length: 2.0,
            reach: 0.036,
            plate: Some((0.0, 0.6, PlateState { top, v: 0.3 })),
            ramp: Some(r),
        };
        let x = 0.5 + 0.4 * rnd();
        let y = w.floor(x) + 0.1 * rnd();
        let mut g: Vec<Ghost<f64>> = Vec::new();
        w.ghosts(x, y, 0.1, -0.2, w.region(x, y), |gh| g.push(gh));
        for gh in &g {
            assert!(
                gh.y < w.floor(gh.x),
                "top {top}: ghost {gh:?} of ({x}, {y}) is in the fluid"
            );
        }
        let (d, s) = r.slope_coordinates(nx, ny, x, y);
        if d < 0.036 && s > 0.05 && s <= len {
            assert!(
                g.iter()
                    .any(|gh| gh.x > r.x0 && gh.y < r.floor(gh.x).unwrap_or(0.0)),
                "({x}, {y}) over the slope has no ghost under it: {g:?}"
            );
        }
    }
}

/// Prints what a still-tank run saw.
fn report(name: &str, seen: &Seen) {
    println!(
        "{name}: max |rho/rho0 - 1| = {:.4} ({:.4} after 0.5 s), max speed after 0.5 s = {:.4} \
         m/s at {:?} ({:.4} m/s within 0.1 m of the foot, {:.4} within 0.1 m of the top), slope \
         pressure noise {:.1} Pa, {} wall reflections",
        seen.density,
        seen.density_after,
        seen.speed,
        seen.fastest,
        seen.foot_speed,
        seen.top_speed,
        seen.noise,
        seen.reflections
    );
}

#[test]
fn still_water_with_the_mirror_ramp_is_calm_at_its_rounded_foot() {
    // 1.5 s at dx = 0.02 (the ramp's face is three particles high), ghost walls, no plate.
    // The foot rounded by its arc and the columns over the ramp fitted to the floor (SPEC 3.3,
    // docs/reports/validation.md, the ramp): measured, max |rho/rho0 - 1| 0.0104 after 0.5 s, within
    // 0.1 m of the foot at most 0.070 m/s after 0.5 s, no wall reflection. With the sharp foot
    // and the lattice cut at the slope: 1.13 m/s at (0.815, 0.0025), 1.7 dx from the foot, and
    // 1004 reflections.
    let cfg = tank(0.02, true, None);
    let seen = run_checked("still water, mirror ramp", &cfg, 1.5, 0.06, 0.5, 0.25);
    report("still water, mirror ramp, 1.5 s", &seen);
    assert!(seen.density_after <= 0.02, "{}", seen.density_after);
    assert!(
        seen.foot_speed <= 0.1,
        "at the foot {} m/s",
        seen.foot_speed
    );
    assert_eq!(seen.reflections, 0, "wall reflections");
}

#[test]
fn still_water_with_the_mirror_ramp_stays_calm_at_its_top() {
    // 3 s at dx = 0.02. Under the ramp's convex top the face's and the slope's ghosts share
    // the solid, each fading out where the other takes over (`ramp_ghosts.rs`, continuity).
    // Measured (docs/reports/validation.md, the ramp): the fastest particle 0.128 m/s after 0.5 s (at
    // the top, (0.608, 0.063), at 2.94 s; to 1.5 s 0.078 m/s, over the slope's lower half
    // near the surface), no wall reflection; bounded, not growing, to 4.5 s.
    // With each ghost kept whole on its side of the bisector instead, the fluid beside the
    // face started to move at 0.9 s and reached 0.33 m/s at 1.4 s (9 reflections by 1.5 s;
    // at dx = 0.01, 0.59 m/s and 66 reflections by 1.0 s). Not yet the flat tank's rest
    // (still_water.rs: 0.004 m/s): what is left is bounded at 0.15 m/s here.
    let cfg = tank(0.02, true, None);
    let seen = run_checked("still water, mirror ramp", &cfg, 3.0, 0.06, 0.5, 0.5);
    report("still water, mirror ramp, 3 s", &seen);
    assert!(
        seen.top_speed <= 0.15,
        "within 0.1 m of the top {} m/s",
        seen.top_speed
    );
    assert!(
        seen.speed <= 0.15,
        "max speed after 0.5 s {} m/s at {:?}",
        seen.speed,
        seen.fastest
    );
    assert_eq!(seen.reflections, 0, "wall reflections");
}

#[test]
fn fault_rupture_with_the_mirror_ramp_against_the_dummy_ramp() {
    // The plate (0-0.6 m) rises 0.06 m over 0.2-0.4 s to the ramp's top; 1.2 s at dx = 0.02.
    let m = motion(0.06, 0.2, 0.2);
    let plate = Some(PlateConfig {
        x0: 0.0,
        x1: 0.6,
        motion: &m,
    });
    let mirror = run_checked(
        "fault rupture, mirror ramp",
        &tank(0.02, true, plate),
        1.2,
        0.06,
        0.2,
        0.1,
    );
    let dummy = run_checked(
        "fault rupture, dummy ramp",
        &tank(0.02, false, plate),
        1.2,
        0.06,
        0.2,
        0.1,
    );
    for (name, s) in [("mirror", &mirror), ("dummy", &dummy)] {
        println!(
            "fault rupture, {name} ramp: max |rho/rho0 - 1| = {:.4} ({:.4} after 0.2 s), max slope \
             pressure noise {:.1} Pa, {} wall reflections",
            s.density, s.density_after, s.noise, s.reflections
        );
    }
    // Measured at dx = 0.02: mirror 358 Pa (max |rho/rho0 - 1| 0.025; with each ghost under
    // the top kept whole on its side of the bisector 536 Pa, 0.027; with the sharp foot and the
    // lattice cut at the slope 614 Pa, 0.054), dummy 294 Pa (0.030, 1 reflection) (rho0 g dx
    // = 196 Pa is the pressure step of one particle layer): bounded at 600 Pa (3 layers) and
    // the dummy ramp at 500 Pa. Wall reflections: 47 (with the bisector 7), 44 of them one
    // particle at the face 0.33-0.34 s, while the rising plate closes the face's last 17 mm;
    // at dx = 0.015, 9 (bisector 13); the paper's scene at dx = 0.012, 26 (bisector 75).
    // Bounded at 60.
    assert!(
        mirror.noise < 600.0,
        "mirror ramp: noise {} Pa",
        mirror.noise
    );
    assert!(dummy.noise < 500.0, "dummy ramp: noise {} Pa", dummy.noise);
    assert!(
        mirror.reflections <= 60,
        "mirror ramp: {} wall reflections",
        mirror.reflections
    );
}

#[test]
fn a_ramp_that_does_not_match_the_walls_is_refused() {
    let ghost_dummy = SceneConfig {
        ramp_walls: RampWalls::Dummy,
        ..tank(0.02, true, None)
    };
    let dummy_mirror = SceneConfig {
        ramp_walls: RampWalls::Mirror,
        ..tank(0.02, false, None)
    };
    for cfg in [ghost_dummy, dummy_mirror] {
        let e = Scene::<f64>::new(&cfg).unwrap_err();
        assert_eq!(e.key, "ramp.walls", "{e}");
    }
    // A plate that would rise above the mirrored ramp's top.
    let m = motion(0.07, 0.2, 0.2);
    let cfg = tank(
        0.02,
        true,
        Some(PlateConfig {
            x0: 0.0,
            x1: 0.6,
            motion: &m,
        }),
    );
    assert_eq!(Scene::<f64>::new(&cfg).unwrap_err().key, "plate.motion");
    assert!(Scene::<f64>::new(&tank(0.02, false, None)).is_ok());
    assert!(Scene::<f64>::new(&tank(0.02, true, None)).is_ok());
}
