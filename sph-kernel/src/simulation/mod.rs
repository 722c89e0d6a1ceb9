//! The simulation: a validated scene, caller-provided buffers, and the step.
//!
//! The step runs in this fixed order (SPEC sections in brackets):
//! 1. plate motion: the plate's top and velocity at t \[3.2\];
//! 2. regions and ghosts: each fluid particle's edge region, its mirror particles \[2.1, 2.2\],
//!    and the dummies; the boundary points are sorted onto their own cell table;
//! 3. gauges, when a sample is due: free-surface height at each gauge \[3.4\];
//! 4. Shepard filter, every N steps \[1.5\];
//! 5. equation of state for the fluid, ghost density and pressure with the hydrostatic
//!    correction, dummy pressure \[1.4, 2.1, 2.3\];
//! 6. pair loop: continuity, momentum, viscosity, XSPH \[1.2, 1.3, 1.6\];
//! 7. time step from the CFL bound \[1.6\];
//! 8. update (explicit Euler with XSPH, or Verlet), checked before it is written \[1.6\];
//!    the symplectic integrator instead moves to a predicted half step (8a), sorts it, runs
//!    steps 1, 2, 5 and 6 again there (8b) and corrects from the state at t (8c);
//! 9. neighbour grid: the fluid is sorted by cell for the next step (a stable counting sort
//!    applied in place), so it is in cell order whenever a step starts.
//!
//! Each stage is an `impl Simulation` block in a file of its own, named after it: `boundary`
//! (2), `gauges` (3), `shepard` (4), `fields` (5), `pair_loop` (6), `time_step` (7), `update`
//! (8) and `sort` (9); `init` builds the initial state, `access` is what an embedding program
//! reads and drives, `persist` the state hash and checkpoints. This file keeps [`Simulation::step`]
//! and the order of the stages.
//!
//! A step that fails (non-finite value, density out of bounds, particle outside the fluid
//! domain) returns an error and leaves the state as it was before the step, storage order
//! included: the last good state stays readable and a retry is bit for bit the same.

use crate::boundary::Walls;
use crate::error::{Error, Quantity};
use crate::motion::PlateSegment;
use crate::parallel::Executor;
use crate::particles::Buffers;
use crate::real::Real;
use crate::scene::{Integrator, Scene, MAX_GAUGES};
use crate::simd::Checked;
use heapless::Vec;

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo<R> {
    /// The time step taken \[s\].
    pub dt: R,
    /// Ghost and dummy points used.
    pub boundary_points: usize,
    /// Whether the Shepard filter ran.
    pub filtered: bool,
    /// Whether gauges were sampled (at the time before the step).
    pub sampled: bool,
}

/// One gauge sample: time and surface heights.
#[derive(Clone, Debug, PartialEq)]
pub struct GaugeSample<R> {
    /// Time of the sample \[s\].
    pub t: R,
    /// Surface height y \[m\] at each gauge.
    pub y: Vec<R, MAX_GAUGES>,
}

/// Read-only view of the fluid state, in storage (cell) order: slot `s` holds particle
/// `id[s]`.
#[derive(Clone, Copy)]
pub struct FluidView<'s, R> {
    /// Particle number of each slot (its index in the initial lattice).
    pub id: &'s [u32],
    /// Position x \[m\].
    pub x: &'s [R],
    /// Position y \[m\].
    pub y: &'s [R],
    /// Velocity \[m/s\].
    pub vx: &'s [R],
    /// Velocity \[m/s\].
    pub vy: &'s [R],
    /// Density \[kg/m^3\].
    pub rho: &'s [R],
    /// Pressure \[Pa\] (from the equation of state at the start of the last step).
    pub p: &'s [R],
    /// Mass of every particle \[kg/m\].
    pub m: R,
}

/// A running simulation over borrowed buffers.
pub struct Simulation<'a, R: Real> {
    scene: Scene<R>,
    buf: Buffers<'a, R>,
    n: usize,
    n_ghost: usize,
    n_bnd: usize,
    t: R,
    step: u64,
    next_sample: u64,
    sample: Option<GaugeSample<R>>,
    reflections: u64,
    /// Whether the fluid is in the cell order of its positions (false after a restored
    /// checkpoint or `set_particle`, until the next step sorts it).
    sorted: bool,
    /// The Shepard filter of the current step has replaced the density (the unfiltered one is
    /// kept; see `unfiltered`).
    filtered_now: bool,
    /// The instruction set of the pair loop (every path gives the same bits).
    vector_path: Checked,
    /// The plate as the embedding program drives it ([`Simulation::drive_plate`]); `None`:
    /// the scene's displacement table.
    plate_drive: Option<PlateSegment<R>>,
}

mod access;
mod boundary;
mod fields;
mod gauges;
mod init;
mod pair_loop;
mod persist;
mod prepare;
mod shepard;
mod sort;
mod time_step;
mod update;

use boundary::boundary_points;
use pair_loop::view;
use shepard::unfiltered;

impl<'a, R: Real> Simulation<'a, R> {
    fn numerical(&self, particle: usize, quantity: Quantity, value: f64) -> Error {
        Error::Numerical {
            step: self.step,
            time: self.t.to_f64(),
            particle,
            quantity,
            value,
        }
    }

    /// The walls at time `t`.
    fn walls_at(&self, t: R) -> Walls<R> {
        Walls {
            length: self.scene.length,
            reach: self.scene.kernel.h + self.scene.kernel.h,
            plate: self.scene.plate.as_ref().map(|p| {
                let state = match self.plate_drive {
                    Some(s) => s.state(t),
                    None => p.motion.state(t),
                };
                (p.x0, p.x1, state)
            }),
            ramp: self.scene.ramp,
        }
    }

    /// Whether the next step runs the Shepard filter (every N-th step, not the first).
    fn filters_next(&self) -> bool {
        match self.scene.shepard_period {
            Some(n) => self.step > 0 && self.step.is_multiple_of(n as u64),
            None => false,
        }
    }

    /// Advances one time step (see the module docs for the order).
    pub fn step<E: Executor>(&mut self, exec: &E) -> Result<StepInfo<R>, Error> {
        if !self.sorted {
            self.sort_fluid(exec)?;
        }
        let (next_sample, start) = (self.next_sample, self.step);
        let filtered = self.filters_next();
        self.filtered_now = false;
        let result = self.advance(exec, filtered);
        if result.is_err() {
            // A failed step leaves the state as it was: the gauge schedule, and the density
            // if the Shepard filter had replaced it.
            self.next_sample = next_sample;
            self.sample = None;
            // Only if the filter ran (a step can fail before it) and the step was not
            // committed (the sort after the update can fail).
            if self.filtered_now && self.step == start {
                let (b, n, eos) = (&mut self.buf, self.n, self.scene.eos);
                let verlet = self.scene.integrator.is_verlet();
                let un = unfiltered(verlet, b.rho_unfiltered, &mut b.saved);
                let f = &mut b.fluid;
                f.rho[..n].copy_from_slice(&un[..n]);
                for (p, &rho) in f.p[..n].iter_mut().zip(&f.rho[..n]) {
                    *p = eos.pressure(rho);
                }
            }
        }
        result
    }

    fn advance<E: Executor>(&mut self, exec: &E, filtered: bool) -> Result<StepInfo<R>, Error> {
        let walls = self.walls_at(self.t); // 1. plate motion
        self.boundary_points(exec, &walls)?; // 2. regions, ghosts, dummies
        let sampled = self.sample_gauges(&walls); // 3. gauges
        if filtered {
            self.fill_pressures(exec); // 4. Shepard filter
            self.dummy_fields(exec);
            self.shepard(exec);
        }
        self.fill_pressures(exec); // 5. equation of state, ghost and dummy fields
        self.dummy_fields(exec);
        self.pair_loop(exec); // 6. pair loop
        let dt = self.time_step(exec)?; // 7. time step
                                        // 8. update (symplectic: 8a predictor, 8b rates at the half step, 8c corrector)
        match self.scene.integrator {
            Integrator::Euler | Integrator::Verlet { .. } => self.integrate(exec, dt, filtered)?,
            Integrator::Symplectic => self.symplectic(exec, dt)?,
        }
        Ok(StepInfo {
            dt,
            boundary_points: self.n_bnd,
            filtered,
            sampled,
        })
    }
}
