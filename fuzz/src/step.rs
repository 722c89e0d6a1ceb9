//! Target `step`: a tiny arbitrary scene, a few steps on heap buffers, on the widest vector
//! path and on the scalar reference side by side.

use crate::ensure;
use crate::num::{log_range, range};
use arbitrary::Arbitrary;
use sph_kernel::boundary::Walls;
use sph_kernel::{
    Buffers, Checked, Deriv, EdgeImage, Error, Integrator, PlateConfig, RampConfig, Real, Scene,
    SceneConfig, Sequential, Simulation, VectorPath, Viscosity, WallMethod,
};

/// Most fluid particles a fuzzed scene aims at.
pub const MAX_PARTICLES: f64 = 300.0;

/// The fuzzer's raw input.
#[derive(Arbitrary, Debug, Clone)]
pub struct Input {
    /// Run in f32 instead of f64.
    pub f32: bool,
    /// Spacing.
    pub dx: u32,
    /// h / dx.
    pub hod: u32,
    /// Fluid depth in spacings (fraction in `depth_frac`).
    pub depth_n: u8,
    /// Fraction.
    pub depth_frac: u8,
    /// Fluid block width (fraction of what the particle budget allows).
    pub width: u32,
    /// Free room right of the block, and the block's start.
    pub room: (u32, u32),
    /// Height above the water.
    pub headroom: u32,
    /// c_s: None = 10 sqrt(g D), else a factor in [0.3, 3] of that.
    pub c_s: Option<u32>,
    /// Gravity selector.
    pub g: (u8, u32),
    /// Viscosity (selector, value).
    pub visc: (u8, u32),
    /// XSPH eps.
    pub xsph: Option<u32>,
    /// Shepard period (1..=12).
    pub shepard: Option<u8>,
    /// Courant number.
    pub cfl: u32,
    /// Integrator: None = Euler; 200 and above = symplectic; else Verlet with this Euler
    /// period (2..).
    pub verlet: Option<u8>,
    /// Hydrostatic ghost correction.
    pub hydrostatic: bool,
    /// Dummy walls instead of ghosts.
    pub dummy: bool,
    /// The plate edge's images across the chamfer instead of through the edge point (ghost
    /// walls only).
    pub chamfer: bool,
    /// Plate.
    pub plate: Option<PlateIn>,
    /// Ramp (x0 at the plate's edge or free, height, length).
    pub ramp: Option<(bool, u32, u32, u32)>,
    /// Gauges (fractions of the tank length) and interval.
    pub gauges: (Vec<u16>, u32),
    /// Density bounds (narrow ones make `Numerical` errors likely).
    pub bounds: Option<(u32, u32)>,
    /// Make the scene invalid in one way (index into a list of invalid changes).
    pub invalid: Option<u8>,
    /// Steps to run (1..=24).
    pub steps: u8,
}

/// Raw plate.
#[derive(Arbitrary, Debug, Clone)]
pub struct PlateIn {
    /// x0 (0 = at the left wall, else a fraction).
    pub x0: (bool, u32),
    /// x1 (0 = at the right wall, else a fraction of the rest).
    pub x1: (u8, u32),
    /// Start time, then (time increment, displacement fraction) pairs.
    pub motion: (u32, Vec<(u32, u32)>),
}

/// A decoded scene: owned storage for the slices a `SceneConfig` borrows.
#[derive(Debug, Clone)]
pub struct Case {
    /// Run in f32.
    pub f32: bool,
    /// The configuration without its borrowed parts.
    pub base: SceneConfig<'static>,
    /// Plate extent.
    pub plate: Option<(f64, f64)>,
    /// Plate motion.
    pub motion: Vec<(f64, f64)>,
    /// Gauges.
    pub gauges: Vec<f64>,
    /// Whether an invalid change was applied (Scene::new must then fail).
    pub invalid: Option<&'static str>,
    /// Steps.
    pub steps: u32,
}

impl Case {
    /// The configuration, borrowing the motion and gauges.
    pub fn config(&self) -> SceneConfig<'_> {
        SceneConfig {
            plate: self.plate.map(|(x0, x1)| PlateConfig {
                x0,
                x1,
                motion: &self.motion,
            }),
            gauges: &self.gauges,
            ..self.base
        }
    }
}

impl Input {
    /// Decodes into a small scene (about `MAX_PARTICLES` fluid particles at most).
    pub fn decode(&self) -> Case {
        let dx = log_range(self.dx, 0.004, 0.05);
        let hod = range(self.hod, 1.0, 3.0);
        let h = hod * dx;
        let depth_n = 2 + (self.depth_n % 14) as usize;
        let depth = (depth_n as f64 + self.depth_frac as f64 / 256.0) * dx;
        let max_w = (MAX_PARTICLES / (depth / dx + 1.0)).max(1.0);
        let width = dx * range(self.width, 1.0, max_w).floor().max(1.0);
        let room = range(self.room.0, 0.0, 20.0 * dx);
        let x0 = range(self.room.1, 0.0, 4.0 * dx) * (self.room.1 % 2) as f64;
        let tank_length = (x0 + width + room).max(8.0 * h * (1.0 + 1e-12));
        let fluid_x1 = (x0 + width).min(tank_length);
        let tank_height =
            (depth + range(self.headroom, 2.0 * dx, 30.0 * dx)).max(8.0 * h * (1.0 + 1e-12));
        let g = match self.g.0 % 4 {
            0 | 1 => 9.81,
            2 => 0.0,
            _ => range(self.g.1, 0.0, 30.0),
        };
        let c_ref = 10.0 * (9.81 * depth).sqrt();
        let c_s = match (self.c_s, g) {
            (Some(u), _) => Some(c_ref * range(u, 0.3, 3.0)),
            (None, g) if g <= 0.0 => Some(c_ref),
            (None, _) => None,
        };
        let viscosity = match self.visc.0 % 3 {
            0 => Viscosity::None,
            1 => Viscosity::Laminar {
                nu: log_range(self.visc.1, 1e-7, 1e-3),
            },
            _ => Viscosity::Artificial {
                alpha: range(self.visc.1, 1e-3, 1.0).max(1e-3),
            },
        };
        let walls = if self.dummy {
            WallMethod::Dummy
        } else {
            WallMethod::Ghost
        };
        let plate = self.plate.as_ref().map(|p| {
            let min_len = 4.0 * h * (1.0 + 1e-12);
            let x0 = if p.x0.0 {
                0.0
            } else {
                range(p.x0.1, 0.0, (tank_length - min_len).max(0.0))
            };
            let x1 = match p.x1.0 % 3 {
                0 => tank_length,
                _ => range(p.x1.1, x0 + min_len, tank_length).min(tank_length),
            };
            (x0, x1)
        });
        let mut motion = Vec::new();
        if let Some(p) = &self.plate {
            let top_max = depth - 2.0 * dx;
            let mut t = range(p.motion.0, -0.002, 0.004);
            for &(dt, d) in p.motion.1.iter().take(6) {
                motion.push((t, range(d, 0.0, top_max * 0.999)));
                t += log_range(dt, 1e-5, 5e-3);
            }
        }
        let ramp = self.ramp.map(|(at_edge, a, b, c)| {
            let x0 = match (at_edge, plate) {
                (true, Some((_, x1))) => x1,
                _ => range(a, 0.0, tank_length * 0.8),
            };
            let length = range(b, dx, (tank_length - x0).max(dx)).min(tank_length - x0);
            RampConfig {
                x0,
                height: range(c, 0.5 * dx, depth * 0.9),
                length,
            }
        });
        // The fuzzed ramp is dummy-walled.
        let walls = if ramp.is_some() {
            WallMethod::Dummy
        } else {
            walls
        };
        let gauges: Vec<f64> = self
            .gauges
            .0
            .iter()
            .take(4)
            .map(|&u| tank_length * u as f64 / u16::MAX as f64)
            .collect();
        let density_bounds = match self.bounds {
            None => (0.8, 1.25),
            Some((a, b)) => (range(a, 0.9, 0.9999), range(b, 1.0001, 1.2)),
        };
        let base = SceneConfig {
            tank_length,
            tank_height,
            fluid_x0: x0.min(fluid_x1 * 0.5),
            fluid_x1,
            depth,
            dx,
            h_over_dx: hod,
            rho0: 1000.0,
            g,
            c_s,
            viscosity,
            xsph_eps: self.xsph.map(|u| range(u, 0.01, 1.0)),
            shepard_period: self.shepard.map(|n| 1 + (n % 12) as u32),
            density_filter: Default::default(),
            density_diffusion: Default::default(),
            cfl: range(self.cfl, 0.01, 1.0),
            integrator: match self.verlet {
                None => Integrator::Euler,
                Some(n) if n >= 200 => Integrator::Symplectic,
                Some(n) => Integrator::Verlet {
                    euler_every: 2 + (n % 40) as u32,
                },
            },
            hydrostatic_ghosts: self.hydrostatic,
            edge_bed_regions: false,
            edge_image: if self.chamfer && walls == WallMethod::Ghost {
                EdgeImage::Chamfer
            } else {
                EdgeImage::Point
            },
            walls,
            plate: None,
            ramp,
            ramp_walls: Default::default(),
            gauges: &[],
            gauge_interval: log_range(self.gauges.1, 1e-4, 0.05),
            density_bounds,
        };
        let mut case = Case {
            f32: self.f32,
            base,
            plate,
            motion,
            gauges,
            invalid: None,
            steps: 1 + (self.steps % 24) as u32,
        };
        if let Some(k) = self.invalid {
            case.invalid = Some(make_invalid(&mut case, k));
        }
        case
    }
}

/// Applies one clearly invalid change; returns its name.
fn make_invalid(c: &mut Case, k: u8) -> &'static str {
    let b = &mut c.base;
    match k % 32 {
        0 => {
            b.dx = f64::NAN;
            "dx NaN"
        }
        1 => {
            b.dx = -b.dx;
            "dx < 0"
        }
        2 => {
            b.dx = 0.0;
            "dx = 0"
        }
        3 => {
            b.tank_length = f64::INFINITY;
            "length inf"
        }
        4 => {
            b.tank_length = -1.0;
            "length < 0"
        }
        5 => {
            b.depth = b.tank_height;
            "depth = height"
        }
        6 => {
            b.h_over_dx = 0.5;
            "h/dx < 1"
        }
        7 => {
            b.h_over_dx = f64::NAN;
            "h/dx NaN"
        }
        8 => {
            b.cfl = 0.0;
            "cfl 0"
        }
        9 => {
            b.cfl = 1.5;
            "cfl > 1"
        }
        10 => {
            b.xsph_eps = Some(0.0);
            "xsph 0"
        }
        11 => {
            b.shepard_period = Some(0);
            "shepard 0"
        }
        12 => {
            b.integrator = Integrator::Verlet { euler_every: 1 };
            "euler_every 1"
        }
        13 => {
            b.rho0 = 0.0;
            "rho0 0"
        }
        14 => {
            b.g = -1.0;
            "g < 0"
        }
        15 => {
            b.c_s = Some(f64::NAN);
            "c_s NaN"
        }
        16 => {
            b.density_bounds = (1.1, 0.9);
            "bounds swapped"
        }
        17 => {
            b.viscosity = Viscosity::Laminar { nu: -1e-6 };
            "nu < 0"
        }
        18 => {
            b.viscosity = Viscosity::Artificial { alpha: 2.0 };
            "alpha > 1"
        }
        19 => {
            b.gauge_interval = 0.0;
            "gauge interval 0"
        }
        20 => {
            c.gauges.push(-0.1);
            "gauge outside"
        }
        21 => {
            b.fluid_x1 = b.tank_length * 1.5;
            "fluid beyond the tank"
        }
        22 => {
            b.fluid_x0 = b.fluid_x1;
            "empty block"
        }
        23 => {
            b.depth = 0.5 * b.dx;
            "depth < 2 dx"
        }
        24 => {
            c.plate = Some((0.0, 2.0 * b.dx * b.h_over_dx));
            "plate shorter than 4h"
        }
        25 => {
            c.plate = Some((0.0, b.tank_length * 1.1));
            "plate beyond the tank"
        }
        26 => {
            c.plate = Some((0.0, b.tank_length));
            c.motion = vec![(0.0, 0.0), (0.0, 0.001)];
            "motion times not increasing"
        }
        27 => {
            c.plate = Some((0.0, b.tank_length));
            c.motion = vec![(0.0, 0.0), (1.0, -0.001)];
            "negative displacement"
        }
        28 => {
            c.plate = Some((0.0, b.tank_length));
            c.motion = vec![(0.0, 0.0), (1.0, b.depth)];
            "plate top above the water"
        }
        29 => {
            c.plate = Some((0.0, b.tank_length));
            c.motion = vec![(0.0, 0.0)];
            "one motion point"
        }
        30 => {
            b.ramp = Some(RampConfig {
                x0: 0.0,
                height: 0.5 * b.depth,
                length: b.tank_length * 0.5,
            });
            b.walls = WallMethod::Ghost;
            "ramp with ghost walls"
        }
        _ => {
            b.ramp = Some(RampConfig {
                x0: 0.5 * b.tank_length,
                height: 0.5 * b.depth,
                length: b.tank_length,
            });
            b.walls = WallMethod::Dummy;
            "ramp beyond the tank"
        }
    }
}

/// Heap storage for a scene (as in `tests/src/lib.rs`).
pub struct Heap<R> {
    /// Reals.
    pub reals: Vec<R>,
    /// u32s.
    pub u32s: Vec<u32>,
    /// u8s.
    pub u8s: Vec<u8>,
    /// Derivatives.
    pub deriv: Vec<Deriv<R>>,
}

impl<R: Real> Heap<R> {
    /// Storage sized for `scene`.
    pub fn for_scene(scene: &Scene<R>) -> Self {
        let s = scene.sizes;
        Heap {
            reals: vec![R::ZERO; s.reals()],
            u32s: vec![0; s.u32s()],
            u8s: vec![0; s.u8s()],
            deriv: vec![Deriv::ZERO; s.derivs()],
        }
    }

    /// A simulation of `scene` over this storage (`Buffers::split` by `scene.sizes`, then
    /// `Simulation::new`); `Err` says which of the two refused storage sized for the scene.
    pub fn simulation(&mut self, scene: Scene<R>) -> Result<Simulation<'_, R>, String> {
        let sizes = scene.sizes;
        let bufs = Buffers::split(
            &mut self.reals,
            &mut self.u32s,
            &mut self.u8s,
            &mut self.deriv,
            sizes,
        )
        .map_err(|e| format!("buffers sized from scene.sizes rejected: {e}"))?;
        Simulation::new(scene, bufs)
            .map_err(|e| format!("initial state on buffers sized from scene.sizes: {e}"))
    }
}

/// State bytes (`visit_state`) and the full checkpoint.
pub fn snapshot<R: Real>(sim: &Simulation<'_, R>) -> (Vec<u8>, Vec<u8>) {
    let mut a = Vec::new();
    sim.visit_state(|b| a.extend_from_slice(b));
    let mut c = Vec::new();
    sim.write_checkpoint(|b| c.extend_from_slice(b));
    (a, c)
}

/// The walls at the simulation's current time, as the kernel builds them.
fn walls_now<R: Real>(sim: &Simulation<'_, R>) -> Walls<R> {
    let s = sim.scene();
    Walls {
        length: s.length,
        reach: s.kernel.h + s.kernel.h,
        plate: s
            .plate
            .as_ref()
            .map(|p| (p.x0, p.x1, p.motion.state(sim.time()))),
        ramp: s.dummies.ramp,
    }
}

/// Every fluid value finite, every particle inside the tank and above the solid under it, and
/// (`check_rho`) every density within the scene's bounds.
pub fn check_fluid<R: Real>(sim: &Simulation<'_, R>, check_rho: bool) -> Result<(), String> {
    let f = sim.fluid();
    let s = sim.scene();
    let w = walls_now(sim);
    for i in 0..sim.n_fluid() {
        let vals = [f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i], f.p[i], f.m];
        ensure!(
            vals.iter().all(|v| v.is_finite()),
            "step {}: particle {i} has a non-finite value {vals:?}",
            sim.steps()
        );
        let (x, y) = (f.x[i], f.y[i]);
        ensure!(
            x >= R::ZERO && x <= s.length && y <= s.height && y >= w.floor(x),
            "step {} t {:?}: particle {i} at ({x:?}, {y:?}) outside the tank or below the floor {:?}",
            sim.steps(),
            sim.time(),
            w.floor(x)
        );
        if check_rho {
            ensure!(
                f.rho[i] >= s.rho_min && f.rho[i] <= s.rho_max,
                "step {}: particle {i} density {:?} outside [{:?}, {:?}]",
                sim.steps(),
                f.rho[i],
                s.rho_min,
                s.rho_max
            );
        }
    }
    Ok(())
}

/// Outcome counters of one run (for the regression tests).
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Outcome {
    /// Scene rejected.
    pub rejected: bool,
    /// Steps that returned Ok.
    pub ok_steps: u32,
    /// The step error, if one happened.
    pub error: Option<&'static str>,
}

/// Builds and runs a case, checking every invariant.
pub fn run_case(c: &Case) -> Result<Outcome, String> {
    if c.f32 {
        run::<f32>(c)
    } else {
        run::<f64>(c)
    }
}

fn run<R: Real>(c: &Case) -> Result<Outcome, String> {
    let cfg = c.config();
    let scene = match Scene::<R>::new(&cfg) {
        Err(_) => {
            return Ok(Outcome {
                rejected: true,
                ..Outcome::default()
            })
        }
        Ok(s) => s,
    };
    if let Some(what) = c.invalid {
        return Err(format!("invalid scene accepted ({what}): {cfg:?}"));
    }
    let sizes = scene.sizes;
    ensure!(
        sizes.fluid <= 4 * MAX_PARTICLES as usize && sizes.reals() < 50_000_000,
        "a fuzzed scene is larger than intended: {sizes:?}"
    );
    // The scalar reference runs beside the widest path the CPU has, in step: every step's
    // result and state must be the same bits.
    let best = VectorPath::best();
    let mut ref_heap = Heap::for_scene(&scene);
    let mut reference = ref_heap.simulation(scene.clone())?;
    reference.set_vector_path(Checked::SCALAR);
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene)?;
    sim.set_vector_path(best);
    // Initial densities are not checked against the bounds (a scene may start outside narrow
    // bounds; its first step then fails with `Numerical`).
    check_fluid(&sim, false).map_err(|e| format!("initial state: {e}"))?;
    let mut out = Outcome::default();
    for _ in 0..c.steps {
        let before = snapshot(&sim);
        let (t0, n0) = (sim.time(), sim.steps());
        let result = sim.step(&Sequential);
        let expected = reference.step(&Sequential);
        ensure!(
            format!("{result:?}") == format!("{expected:?}")
                && snapshot(&sim) == snapshot(&reference),
            "step {n0}: path {} differs from the scalar reference: {result:?} against \
             {expected:?}{}",
            best.path().name(),
            first_diff(&snapshot(&reference).0, &snapshot(&sim).0)
        );
        match result {
            Ok(info) => {
                out.ok_steps += 1;
                ensure!(
                    info.dt.is_finite() && info.dt > R::ZERO,
                    "step {n0}: dt {:?}",
                    info.dt
                );
                ensure!(
                    sim.steps() == n0 + 1 && sim.time() == t0 + info.dt,
                    "step {n0}: time/step counters not advanced by dt"
                );
                check_fluid(&sim, true)?;
            }
            Err(e) => {
                let kind = match e {
                    Error::Numerical { .. } => "Numerical",
                    Error::LeftDomain { .. } => "LeftDomain",
                    Error::Capacity { .. } => "Capacity",
                    other => return Err(format!("step {n0}: unexpected error kind {other:?}")),
                };
                out.error = Some(kind);
                let after = snapshot(&sim);
                let filtered =
                    matches!(sim.scene().shepard_period, Some(p) if n0 > 0 && n0 % p as u64 == 0);
                ensure!(
                    after.0 == before.0,
                    "step {n0} (Shepard step: {filtered}) failed with {e} but changed the state (visit_state bytes differ{}); steps {} t {:?}",
                    first_diff(&before.0, &after.0),
                    sim.steps(),
                    sim.time()
                );
                ensure!(
                    after.1 == before.1,
                    "step {n0} (Shepard step: {filtered}) failed with {e} but changed the checkpoint bytes{}",
                    first_diff(&before.1, &after.1)
                );
                check_fluid(&sim, false).map_err(|m| format!("after error {e}: {m}"))?;
                break;
            }
        }
    }
    Ok(out)
}

/// Where two byte strings first differ, as ", first at byte i of n" (or their lengths), for
/// messages.
pub fn first_diff(a: &[u8], b: &[u8]) -> String {
    match a.iter().zip(b).position(|(x, y)| x != y) {
        Some(i) => format!(", first at byte {i} of {}", a.len()),
        None if a.len() != b.len() => format!(", lengths {} vs {}", a.len(), b.len()),
        None => String::new(),
    }
}
