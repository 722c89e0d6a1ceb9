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
//! A step that fails (non-finite value, density out of bounds, particle outside the fluid
//! domain) returns an error and leaves the state as it was before the step, storage order
//! included: the last good state stays readable and a retry is bit for bit the same.

use crate::boundary::{Ghost, Walls};
use crate::checkpoint;
use crate::checksum::Fnv1a;
use crate::eos::Tait;
use crate::error::{Buffer, CheckpointError, Error, Quantity, SceneError};
use crate::filter::mls_density;
use crate::forces::{rates_on, Neighbourhood, Points, Terms};
use crate::gauge::{surface_height, SURFACE_DENSITY};
use crate::grid;
use crate::motion::{PlateSegment, PlateState};
use crate::parallel::Executor;
use crate::particles::{Buffers, Deriv};
use crate::probe::FluidField;
use crate::real::Real;
use crate::scene::{DensityFilter, Integrator, Scene, WallMethod, MAX_GAUGES};
use crate::simd::{Checked, VectorPath};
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

impl<'a, R: Real> Simulation<'a, R> {
    /// Builds the initial state: a lattice of particles at spacing dx with the hydrostatic
    /// density of SPEC 1.4, at rest, over the buffers.
    pub fn new(scene: Scene<R>, buf: Buffers<'a, R>) -> Result<Self, Error> {
        let ib = scene.init;
        let need = scene.sizes.fluid;
        if buf.fluid.x.len() < need {
            return Err(Error::Capacity {
                buffer: Buffer::Fluid,
                needed: need,
                capacity: buf.fluid.x.len(),
            });
        }
        // The update and the sort trade the state's arrays with the free pair and the kept
        // ones: each must hold the fluid.
        let free = if buf.xsph_x.is_empty() {
            buf.spare_x.len().min(buf.spare_y.len())
        } else {
            buf.xsph_x.len().min(buf.xsph_y.len())
        };
        let f = &buf.fluid;
        let sv = &buf.saved;
        let mut held = [
            f.x.len(),
            f.y.len(),
            f.vx.len(),
            f.vy.len(),
            f.rho.len(),
            f.p.len(),
        ]
        .into_iter()
        .chain([free, buf.perm.len(), buf.id.len(), buf.deriv.len()])
        .chain(
            [sv.vx.len(), sv.vy.len(), sv.rho.len()]
                .into_iter()
                .filter(|_| scene.sizes.saved_velocities > 0),
        )
        .chain(
            [sv.x.len(), sv.y.len()]
                .into_iter()
                .filter(|_| scene.sizes.saved_positions > 0),
        );
        if let Some(short) = held.find(|&len| len < need) {
            return Err(Error::Capacity {
                buffer: Buffer::Fluid,
                needed: need,
                capacity: short,
            });
        }
        // Where the Shepard filter keeps the unfiltered density (`unfiltered`).
        let verlet = scene.integrator.is_verlet();
        let kept = if verlet {
            buf.saved.rho.len()
        } else {
            buf.rho_unfiltered.len()
        };
        if scene.shepard_period.is_some() && kept < need {
            return Err(Error::Capacity {
                buffer: Buffer::Fluid,
                needed: need,
                capacity: kept,
            });
        }
        let (nx, ny) = crate::scene::lattice_counts(ib.x1 - ib.x0, ib.depth, ib.dx);
        let (sx, sy) = ((ib.x1 - ib.x0) / nx as f64, ib.depth / ny as f64);
        let mut sim = Simulation {
            scene,
            buf,
            n: 0,
            n_ghost: 0,
            n_bnd: 0,
            t: R::ZERO,
            step: 0,
            next_sample: 0,
            sample: None,
            reflections: 0,
            sorted: false,
            filtered_now: false,
            vector_path: VectorPath::best(),
            plate_drive: None,
        };
        let mut n = 0;
        for j in 0..ny {
            let y_row = (j as f64 + 0.5) * sy;
            for i in 0..nx {
                let x = ib.x0 + (i as f64 + 0.5) * sx;
                if x >= ib.plate_x0 && x < ib.plate_x1 && y_row < ib.plate_top0 {
                    continue;
                }
                let y = match ib.ramp {
                    // Over the mirrored ramp and its rounded foot: the column stretched between
                    // the floor and the surface, the nearest whole number of spacings, the lowest
                    // particle half a spacing above the floor. Its image across the slope then
                    // stands a spacing below it, as on the bed; the lattice cut at the slope left
                    // 0.5-1.5 spacings there, and the water above settled into the gaps.
                    Some(r) if r.foot > 0.0 && x >= r.x0 && x <= r.end() => {
                        let floor = r.floor(x).unwrap_or(0.0);
                        let column = ib.depth - floor;
                        let m = libm::round(column / sy).max(1.0);
                        if j as f64 >= m {
                            continue;
                        }
                        floor + (j as f64 + 0.5) * (column / m)
                    }
                    // Inside the ramp, or closer than dx/2 to its slope (cos = n_y).
                    Some(r) => match r.surface(x) {
                        Some(h) if (y_row - h) * r.normal().1 < 0.5 * ib.dx => continue,
                        _ => y_row,
                    },
                    None => y_row,
                };
                place_at_rest(&mut sim.buf, &ib, n, x, y);
                n += 1;
            }
        }
        // A plate that starts below the bed: its pit full of water, the lattice's columns over
        // the plate continued down, stretched to the pit's depth (the lowest particle half a
        // spacing above the floor).
        let pit = crate::scene::pit_rows(ib.plate_top0, sy);
        for j in 0..pit {
            let y = ib.plate_top0 + (j as f64 + 0.5) * (-ib.plate_top0 / pit as f64);
            for i in 0..nx {
                let x = ib.x0 + (i as f64 + 0.5) * sx;
                if !crate::scene::over_plate_start(x, ib.plate_x0, ib.plate_x1) {
                    continue;
                }
                place_at_rest(&mut sim.buf, &ib, n, x, y);
                n += 1;
            }
        }
        sim.n = n;
        let eos = sim.scene.eos;
        let (f, sv) = (&mut sim.buf.fluid, &mut sim.buf.saved);
        for i in 0..n {
            f.p[i] = eos.pressure(f.rho[i]);
        }
        // Whatever the caller's buffers held: the kept velocity and density start as the state.
        if !sv.vx.is_empty() {
            sv.vx[..n].copy_from_slice(&f.vx[..n]);
            sv.vy[..n].copy_from_slice(&f.vy[..n]);
            sv.rho[..n].copy_from_slice(&f.rho[..n]);
        }
        sim.sort_fluid(&crate::parallel::Sequential)?;
        Ok(sim)
    }

    /// The scene.
    pub fn scene(&self) -> &Scene<R> {
        &self.scene
    }
    /// Number of fluid particles.
    pub fn n_fluid(&self) -> usize {
        self.n
    }
    /// Simulated time \[s\].
    pub fn time(&self) -> R {
        self.t
    }
    /// Chooses the instruction set of the pair loop (the default is the widest this CPU has,
    /// [`VectorPath::best`]). Every path gives the same bits; this changes only the speed.
    pub fn set_vector_path(&mut self, path: Checked) {
        self.vector_path = path;
    }

    /// The instruction set of the pair loop.
    pub fn vector_path(&self) -> Checked {
        self.vector_path
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// Sets particle `i`'s state (by particle number, for tests and embedders that place
    /// particles themselves, e.g. exactly on a wall or a region border). The previous-step
    /// values of the Verlet integrator are set to the same velocity and density. `false` if
    /// there is no particle `i`.
    pub fn set_particle(&mut self, i: usize, x: R, y: R, vx: R, vy: R, rho: R) -> bool {
        let Some(s) = self.buf.id[..self.n]
            .iter()
            .position(|&id| id as usize == i)
        else {
            return false;
        };
        let (f, sv) = (&mut self.buf.fluid, &mut self.buf.saved);
        f.x[s] = x;
        f.y[s] = y;
        f.vx[s] = vx;
        f.vy[s] = vy;
        f.rho[s] = rho;
        f.p[s] = self.scene.eos.pressure(rho);
        if !sv.vx.is_empty() {
            sv.vx[s] = vx;
            sv.vy[s] = vy;
            sv.rho[s] = rho;
        }
        self.sorted = false;
        true
    }

    /// The fluid state, in storage order (`id` names each slot's particle).
    pub fn fluid(&self) -> FluidView<'_, R> {
        let f = &self.buf.fluid;
        let n = self.n;
        FluidView {
            id: &self.buf.id[..n],
            x: &f.x[..n],
            y: &f.y[..n],
            vx: &f.vx[..n],
            vy: &f.vy[..n],
            rho: &f.rho[..n],
            p: &f.p[..n],
            m: self.scene.mass(),
        }
    }
    /// The fluid as a field to interpolate at any point ([`FluidField`]: pressure probes):
    /// positions, densities and the cell table of the last step. Valid between steps, when
    /// the fluid is in the cell order of its positions.
    pub fn fluid_field(&self) -> FluidField<'_, R> {
        let f = &self.buf.fluid;
        let n = self.n;
        FluidField {
            x: &f.x[..n],
            y: &f.y[..n],
            rho: &f.rho[..n],
            cell_start: self.buf.cell_start,
            geo: self.scene.grid,
            kernel: self.scene.kernel,
            eos: self.scene.eos,
            m: self.scene.mass(),
            g: self.scene.g.unwrap_or(R::ZERO),
        }
    }
    /// Ghost and dummy points of the last step in cell order (the same fields as the fluid;
    /// `id` is the particle a ghost mirrors, `u32::MAX` for a dummy).
    pub fn boundary(&self) -> FluidView<'_, R> {
        let b = &self.buf.bnd;
        let n = self.n_bnd;
        FluidView {
            id: &self.buf.bnd_source[..n],
            x: &b.x[..n],
            y: &b.y[..n],
            vx: &b.vx[..n],
            vy: &b.vy[..n],
            rho: &b.rho[..n],
            p: &b.p[..n],
            m: self.scene.mass(),
        }
    }
    /// Particles reflected back from a wall they crossed, since the start
    /// ([`Walls::contain`]).
    pub fn wall_reflections(&self) -> u64 {
        self.reflections
    }
    /// The gauge sample taken by the last step, if it took one.
    pub fn gauge_sample(&self) -> Option<&GaugeSample<R>> {
        self.sample.as_ref()
    }

    /// Two-way coupling: from the next step on, the plate follows `segment` (its top at
    /// `segment.t0` and its velocity, `top(t) = top0 + v (t - t0)` at every stage of a step)
    /// instead of the scene's displacement table, until the next call. The embedding program
    /// calls it before each step with the plate's state at [`Simulation::time`] (see
    /// [`Simulation::drive_plate_at`]) and reads [`Simulation::plate_force`] after it. The top
    /// must stay within the table's range of displacements, for which the buffers were sized;
    /// the velocity must be finite. Not part of a checkpoint: after a restore, drive the plate
    /// again before the next step.
    pub fn drive_plate(&mut self, segment: PlateSegment<R>) -> Result<(), Error> {
        let Some(p) = self.scene.plate.as_ref() else {
            return Err(Error::Scene(SceneError {
                key: "plate",
                expected: "a scene with a plate to drive",
            }));
        };
        let (lo, hi) = (p.motion.min_displacement(), p.motion.max_displacement());
        let top = segment.state(self.t).top;
        let finite = segment.v.to_f64().is_finite() && segment.t0.to_f64().is_finite();
        if !(finite && top >= lo && top <= hi) {
            return Err(Error::Scene(SceneError {
                key: "plate.motion",
                expected: "a driven plate's top within the displacement table's range (the buffers are sized for it) and a finite velocity",
            }));
        }
        self.plate_drive = Some(segment);
        Ok(())
    }

    /// [`Simulation::drive_plate`] with the plate's top \[m\] and velocity \[m/s\] at the
    /// current time.
    pub fn drive_plate_at(&mut self, top: R, v: R) -> Result<(), Error> {
        self.drive_plate(PlateSegment {
            t0: self.t,
            top0: top,
            v,
        })
    }

    /// Hands the plate back to the scene's displacement table.
    pub fn release_plate(&mut self) {
        self.plate_drive = None;
    }

    /// The plate's top and velocity at the current time (driven or from the table); `None`
    /// without a plate.
    pub fn plate_state(&self) -> Option<PlateState<R>> {
        let p = self.scene.plate.as_ref()?;
        Some(match self.plate_drive {
            Some(s) => s.state(self.t),
            None => p.motion.state(self.t),
        })
    }

    /// The fluid's pressure force per unit width on the plate's top \[N/m\], pushing down,
    /// now: the `plate_top` column of the host's `forces.csv` (the probe pressure integrated
    /// by the midpoint rule every dx/2, [`FluidField::wall_force`]). `None` without a plate
    /// or when a midpoint is outside the grid. Valid between steps.
    pub fn plate_force(&self) -> Option<R> {
        let p = self.scene.plate.as_ref()?;
        let top = self.plate_state()?.top;
        let ds = 0.5 * self.scene.dx.to_f64();
        let len = p.x1.to_f64() - p.x0.to_f64();
        let pieces = libm::ceil(len / ds).clamp(1.0, u32::MAX as f64) as u32;
        self.fluid_field()
            .wall_force((p.x0, top), (p.x1, top), pieces)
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

    /// Feeds the state's byte stream (see [`crate::checksum`]) to `sink`: step, time,
    /// particle count, then per slot in storage order the particle's number and
    /// `x, y, vx, vy, rho` (the storage order is part of the state: it fixes the order of the
    /// next step's sums).
    pub fn visit_state(&self, mut sink: impl FnMut(&[u8])) {
        let mut b = [0u8; checkpoint::MAX_REAL_BYTES];
        sink(&self.step.to_le_bytes());
        self.t.write_le_bytes(&mut b);
        sink(&b[..R::BYTES]);
        sink(&(self.n as u64).to_le_bytes());
        let f = self.fluid();
        for i in 0..self.n {
            sink(&f.id[i].to_le_bytes());
            for v in [f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i]] {
                v.write_le_bytes(&mut b);
                sink(&b[..R::BYTES]);
            }
        }
    }

    /// FNV-1a digest of the state's byte stream.
    pub fn state_hash_fnv(&self) -> u64 {
        let mut h = Fnv1a::default();
        self.visit_state(|b| h.write(b));
        h.0
    }

    /// Length in bytes of [`Simulation::write_checkpoint`]'s output.
    pub fn checkpoint_len(&self) -> usize {
        checkpoint::header_len::<R>() + checkpoint::record_len::<R>() * self.n
    }

    /// Writes everything the next steps depend on, in the format of [`crate::checkpoint`]: a
    /// header, then per slot in storage order the particle number and `x, y, vx, vy, rho` and
    /// the previous step's `vx, vy, rho` (Verlet; zeros for the other integrators). Before a
    /// filtered step, which is an Euler step, Verlet's previous density is dead and written as
    /// the density (see [`crate::particles`]). Everything else is rebuilt at the start of a
    /// step, so a run restored from a checkpoint continues bit for bit.
    pub fn write_checkpoint(&self, mut sink: impl FnMut(&[u8])) {
        sink(checkpoint::MAGIC);
        sink(&checkpoint::VERSION.to_le_bytes());
        sink(&(R::BYTES as u32).to_le_bytes());
        for v in [self.n as u64, self.step, self.next_sample, self.reflections] {
            sink(&v.to_le_bytes());
        }
        let mut b = [0u8; checkpoint::MAX_REAL_BYTES];
        let mut put = |v: R, sink: &mut dyn FnMut(&[u8])| {
            v.write_le_bytes(&mut b);
            sink(&b[..R::BYTES]);
        };
        put(self.t, &mut sink);
        let (f, sv) = (&self.buf.fluid, &self.buf.saved);
        // Only Verlet's previous step lives across steps (the symplectic copy is scratch).
        let verlet = self.scene.integrator.is_verlet();
        let kept = |a: &[R], i: usize| match a.get(i) {
            Some(&v) if verlet => v,
            _ => R::ZERO,
        };
        // Before a filtered step (an Euler step) the previous density is dead, and a failed
        // filtered step leaves the unfiltered density there: written as the density, so the
        // bytes are the same either way.
        let dead_rho = verlet && self.filters_next();
        let kept_rho = |i: usize| if dead_rho { f.rho[i] } else { kept(sv.rho, i) };
        for i in 0..self.n {
            sink(&self.buf.id[i].to_le_bytes());
            for v in [
                f.x[i],
                f.y[i],
                f.vx[i],
                f.vy[i],
                f.rho[i],
                kept(sv.vx, i),
                kept(sv.vy, i),
                kept_rho(i),
            ] {
                put(v, &mut sink);
            }
        }
    }

    /// Restores a checkpoint written by [`Simulation::write_checkpoint`] for the same scene.
    /// Nothing is changed unless the whole checkpoint is accepted (the particle numbers must
    /// be a permutation of `0..n`).
    pub fn restore_checkpoint(&mut self, bytes: &[u8]) -> Result<(), Error> {
        self.restore_checkpoint_from(|sink| sink(bytes))
    }

    /// [`Simulation::restore_checkpoint`] from a checkpoint that arrives in pieces, so that
    /// nobody holds it whole (17 MB at 250,000 particles). `source(sink)` feeds the
    /// checkpoint's bytes to `sink` in order, in pieces of any size; it is called twice and
    /// must give the same bytes both times (the host reads one open file twice). The first
    /// pass checks everything and changes nothing if the checkpoint is rejected; the second
    /// fills the state. Should the second pass see other bytes than the first (a source that
    /// changed in between), the result is an error ([`CheckpointError::Changed`] if the new
    /// bytes are a valid checkpoint themselves) and the state is unspecified: restore again
    /// before stepping.
    pub fn restore_checkpoint_from(
        &mut self,
        mut source: impl FnMut(&mut dyn FnMut(&[u8])),
    ) -> Result<(), Error> {
        let (n, len) = (self.n, self.checkpoint_len());
        let verlet = self.scene.integrator.is_verlet();
        let mut checked = None;
        for fill in [false, true] {
            let mut items = checkpoint::Items::new(
                checkpoint::header_len::<R>(),
                checkpoint::record_len::<R>(),
            );
            let (mut hash, mut bytes) = (Fnv1a::default(), 0usize);
            let (mut failed, mut head) = (None, None);
            let b = &mut self.buf;
            let seen = &mut b.perm[..n];
            seen.fill(0);
            source(&mut |piece: &[u8]| {
                // Bytes past this scene's length are counted, not read.
                let inside = piece.get(..len.saturating_sub(bytes)).unwrap_or(piece);
                bytes = bytes.saturating_add(piece.len());
                hash.write(piece);
                if failed.is_some() {
                    return;
                }
                items.feed(inside, |k, item| {
                    if failed.is_some() {
                        return;
                    }
                    let Some(i) = k.checked_sub(1) else {
                        match checkpoint::Head::<R>::parse(item, n) {
                            Ok(h) => head = Some(h),
                            Err(e) => failed = Some(e),
                        }
                        return;
                    };
                    // The particle numbers must be a permutation (the sort index as scratch).
                    let id = checkpoint::u32_le(item, 0);
                    match seen.get_mut(id as usize) {
                        Some(v) if *v == 0 => *v = 1,
                        _ => {
                            failed = Some(CheckpointError::Format);
                            return;
                        }
                    }
                    if fill && i < n {
                        let get = |f: usize| {
                            let o = 4 + f * R::BYTES;
                            R::read_le_bytes(&item[o..o + R::BYTES])
                        };
                        b.id[i] = id;
                        let f = &mut b.fluid;
                        (f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i]) =
                            (get(0), get(1), get(2), get(3), get(4));
                        if verlet {
                            let sv = &mut b.saved;
                            (sv.vx[i], sv.vy[i], sv.rho[i]) = (get(5), get(6), get(7));
                        }
                    }
                });
            });
            if let Some(e) = failed {
                return Err(Error::Checkpoint(e));
            }
            let Some(head) = head.filter(|_| bytes == len) else {
                return Err(Error::Checkpoint(CheckpointError::Length));
            };
            if fill && checked != Some(hash.0) {
                return Err(Error::Checkpoint(CheckpointError::Changed));
            }
            checked = Some(hash.0);
            if fill {
                self.step = head.step;
                self.next_sample = head.next_sample;
                self.reflections = head.reflections;
                self.t = head.t;
            }
        }
        let (eos, f) = (self.scene.eos, &mut self.buf.fluid);
        for i in 0..n {
            f.p[i] = eos.pressure(f.rho[i]);
        }
        self.sample = None;
        // Saved in cell order: the next step's sort (stable) keeps that order.
        self.sorted = false;
        Ok(())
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

    /// Step 9 (and 8a): the fluid into the cell order of its positions, ties by particle
    /// number. The order is a function of the positions alone (not of the previous order), so
    /// putting a state back and sorting it again gives its slots back exactly. A stable
    /// counting sort by cell, then each cell's short run ordered by particle number
    /// (insertion sort: the runs are nearly in order), give the permutation (`buf.perm`: new
    /// slot -> old slot). Every per-particle array that lives across the phases of a step is
    /// gathered in parallel into a free array of its length, which then takes its place (the
    /// first of the free pair: the XSPH sums, or the spare arrays without XSPH).
    fn sort_fluid<E: Executor>(&mut self, exec: &E) -> Result<(), Error> {
        let n = self.n;
        let b = &mut self.buf;
        let geo = self.scene.grid;
        // Each particle's cell, in parallel chunks (u32::MAX: outside the grid).
        {
            let (x, y) = (&*b.fluid.x, &*b.fluid.y);
            exec.for_each_chunk(&mut b.perm[..n], &|start, out| {
                for (i, c) in out.iter_mut().enumerate() {
                    *c = geo.cell(x[start + i], y[start + i]).unwrap_or(u32::MAX);
                }
            });
        }
        if let Some(s) = b.perm[..n].iter().position(|&c| c == u32::MAX) {
            return Err(Error::LeftDomain {
                step: self.step,
                time: self.t.to_f64(),
                particle: b.id[s] as usize,
                x: b.fluid.x[s].to_f64(),
                y: b.fluid.y[s].to_f64(),
            });
        }
        grid::sort_cells_in_place(geo.cells(), &mut b.perm[..n], b.cell_start);
        let (perm, id, starts) = (&mut b.perm[..n], &*b.id, &*b.cell_start);
        for c in 0..self.scene.grid.cells() {
            let run = &mut perm[starts[c] as usize..starts[c + 1] as usize];
            for k in 1..run.len() {
                let p = run[k];
                let mut j = k;
                while j > 0 && id[run[j - 1] as usize] > id[p as usize] {
                    run[j] = run[j - 1];
                    j -= 1;
                }
                run[j] = p;
            }
        }
        let perm = &*perm;
        let (f, sv) = (&mut b.fluid, &mut b.saved);
        let kept = [
            &mut f.x,
            &mut f.y,
            &mut f.vx,
            &mut f.vy,
            &mut f.rho,
            &mut f.p,
            &mut sv.vx,
            &mut sv.vy,
            &mut sv.rho,
            &mut sv.x,
            &mut sv.y,
        ];
        // The free pair (the XSPH sums or the spare arrays) is free until the next pair loop:
        // each array is gathered into it, and then takes its place (one pass, no copy back).
        let free = if b.xsph_x.is_empty() {
            &mut b.spare_x
        } else {
            &mut b.xsph_x
        };
        for a in kept {
            if !a.is_empty() {
                permute_into(exec, perm, a, free);
                core::mem::swap(a, free);
            }
        }
        // The particle numbers last, through the sort index itself (no longer needed), which
        // then takes their place.
        {
            let id = &*b.id;
            exec.for_each_chunk(&mut b.perm[..n], &|_, chunk| {
                for p in chunk.iter_mut() {
                    *p = id[*p as usize];
                }
            });
        }
        if b.perm.len() == b.id.len() {
            core::mem::swap(&mut b.perm, &mut b.id);
        } else {
            b.id[..n].copy_from_slice(&b.perm[..n]);
        }
        self.sorted = true;
        Ok(())
    }

    /// Step 2: regions (SPEC 2.2) and ghost geometry (SPEC 2.1) for every fluid particle, the
    /// dummies, and their sort onto the boundary cell table with the gathered fields.
    fn boundary_points<E: Executor>(&mut self, exec: &E, walls: &Walls<R>) -> Result<(), Error> {
        let mirror_walls = self.scene.walls == WallMethod::Ghost;
        let edge = self.scene.edge;
        let n = self.n;
        let b = &mut self.buf;
        // Pass 1, in parallel chunks: each particle's region and how many ghosts it has (in
        // the sort index, free between sorts). Most particles are far from every wall.
        {
            let f = &b.fluid;
            exec.for_each_chunk_pair(
                &mut b.region[..n],
                &mut b.perm[..n],
                &|start, reg, count| {
                    for (i, (r, c)) in reg.iter_mut().zip(count.iter_mut()).enumerate() {
                        let s = start + i;
                        if !mirror_walls {
                            *r = crate::boundary::region::NONE;
                            *c = 0;
                            continue;
                        }
                        let (x, y) = (f.x[s], f.y[s]);
                        *r = walls.region(x, y);
                        let mut k = 0u32;
                        walls.ghosts_with(x, y, f.vx[s], f.vy[s], *r, edge, |_| k += 1);
                        *c = k;
                    }
                },
            );
        }
        // Pass 2, in particle order: the ghosts of the particles that have some.
        let mass = self.scene.mass();
        let mut out = BoundaryWriter {
            raw: &mut b.raw,
            k: 0,
            overflow: false,
        };
        for i in 0..n {
            if b.perm[i] == 0 {
                continue;
            }
            let (x, y) = (b.fluid.x[i], b.fluid.y[i]);
            let (vx, vy, reg) = (b.fluid.vx[i], b.fluid.vy[i], b.region[i]);
            walls.ghosts_with(x, y, vx, vy, reg, edge, |g| out.push(g, i as u32, mass));
        }
        let n_ghost = out.k;
        crate::dummies::dummies(walls, &self.scene.dummies, |x, y, vx, vy| {
            out.push(Ghost::whole(x, y, vx, vy, 0), u32::MAX, mass)
        });
        let (k, cap) = (out.k, out.raw.x.len());
        if out.overflow {
            return Err(Error::Capacity {
                buffer: Buffer::Boundary,
                needed: k,
                capacity: cap,
            });
        }
        self.n_ghost = n_ghost;
        self.n_bnd = k;
        let nb = k;
        let raw = &b.raw;
        if let Err(p) = grid::build(
            &self.scene.grid,
            nb,
            |p| (raw.x[p], raw.y[p]),
            b.bnd_cell_of,
            b.bnd_cell_start,
            b.bnd_perm,
        ) {
            let src = raw.source[p];
            return Err(Error::LeftDomain {
                step: self.step,
                time: self.t.to_f64(),
                particle: b
                    .id
                    .get(src as usize)
                    .map_or(src as usize, |&id| id as usize),
                x: raw.x[p].to_f64(),
                y: raw.y[p].to_f64(),
            });
        }
        // Sorted copies: gathers (each sorted slot reads its own point), in parallel chunks.
        let (perm, g) = (&b.bnd_perm[..nb], &mut b.bnd);
        let out = (
            (&mut g.x[..nb], &mut g.y[..nb]),
            (
                (&mut g.vx[..nb], &mut g.vy[..nb]),
                (&mut b.bnd_tag[..nb], &mut b.bnd_source[..nb]),
            ),
        );
        exec.for_each_split(out, &|start, ((x, y), ((vx, vy), (tag, source)))| {
            for (i, &p) in perm[start..start + x.len()].iter().enumerate() {
                let p = p as usize;
                x[i] = raw.x[p];
                y[i] = raw.y[p];
                vx[i] = raw.vx[p];
                vy[i] = raw.vy[p];
                tag[i] = raw.tag[p];
                source[i] = raw.source[p];
            }
        });
        let nw = b.bnd_m.len().min(nb);
        exec.for_each_chunk(&mut b.bnd_m[..nw], &|start, m| {
            for (m, &p) in m.iter_mut().zip(&perm[start..]) {
                *m = raw.m[p as usize];
            }
        });
        Ok(())
    }

    /// Step 5: P of every fluid particle, rho and P of every ghost (with the hydrostatic
    /// correction below the bed and the plate).
    fn fill_pressures<E: Executor>(&mut self, exec: &E) {
        let eos = self.scene.eos;
        let (n, nb) = (self.n, self.n_bnd);
        let b = &mut self.buf;
        let f = &mut b.fluid;
        let rho_f = &*f.rho;
        exec.for_each_chunk(&mut f.p[..n], &|start, out| {
            for (p, &rho) in out.iter_mut().zip(&rho_f[start..]) {
                *p = eos.pressure(rho);
            }
        });
        let g = self.scene.g.filter(|_| self.scene.hydrostatic_ghosts);
        let (p_f, y_f, source, y_g) = (&*f.p, &*f.y, &*b.bnd_source, &*b.bnd.y);
        // Ghost k of fluid particle a: below a wall by dy, the hydrostatic pressure
        // P_a + rho_a g dy and the density that gives it. Dummies: `dummy_fields`.
        exec.for_each_chunk_pair(
            &mut b.bnd.p[..nb],
            &mut b.bnd.rho[..nb],
            &|start, p_out, rho_out| {
                for (i, (p_g, rho_g)) in p_out.iter_mut().zip(rho_out.iter_mut()).enumerate() {
                    let k = start + i;
                    let Some(&rho_a) = rho_f.get(source[k] as usize) else {
                        continue;
                    };
                    let a = source[k] as usize;
                    let p_a = p_f[a];
                    let dy = y_f[a] - y_g[k];
                    match g {
                        Some(g) if dy > R::ZERO => {
                            let p = p_a + rho_a * g * dy;
                            *p_g = p;
                            *rho_g = eos.density_near(p, rho_a);
                        }
                        _ => {
                            *p_g = p_a;
                            *rho_g = rho_a;
                        }
                    }
                }
            },
        );
    }

    /// The fluid, the boundary points and their grids exactly as the last pair loop read them
    /// (for symplectic, the predicted half step): for benchmarks and embedders that run their
    /// own neighbour loops (`sph-host/examples/effects.rs` runs a hand-written pair loop over
    /// it).
    pub fn neighbourhood(&self) -> Neighbourhood<'_, R> {
        let (b, nb) = (&self.buf, self.n_bnd);
        let bnd = boundary_points(&b.bnd, b.bnd_m, b.bnd_tag, nb);
        view(
            &b.fluid,
            b.cell_start,
            b.region,
            bnd,
            b.bnd_cell_start,
            self.n,
            &self.scene,
        )
    }

    /// Splits the buffers into the read-only neighbourhood and the rate outputs.
    #[allow(clippy::type_complexity)]
    fn split_for_loop(&mut self) -> (Neighbourhood<'_, R>, &mut [Deriv<R>], (&mut [R], &mut [R])) {
        let (n, nb) = (self.n, self.n_bnd);
        let b = &mut self.buf;
        let bnd = boundary_points(&b.bnd, b.bnd_m, b.bnd_tag, nb);
        let nx = b.xsph_x.len().min(n);
        (
            view(
                &b.fluid,
                b.cell_start,
                b.region,
                bnd,
                b.bnd_cell_start,
                n,
                &self.scene,
            ),
            &mut b.deriv[..n],
            (&mut b.xsph_x[..nx], &mut b.xsph_y[..nx]),
        )
    }

    /// Dummy particles' pressure from the fluid around them (SPEC 2.3); their density from
    /// the pressure.
    fn dummy_fields<E: Executor>(&mut self, exec: &E) {
        if self.n_bnd == self.n_ghost {
            return;
        }
        let g = self
            .scene
            .g
            .filter(|_| self.scene.hydrostatic_ghosts)
            .unwrap_or(R::ZERO);
        let eos = self.scene.eos;
        let (n, nb) = (self.n, self.n_bnd);
        let b = &mut self.buf;
        // The dummies' own fields are written below: the view leaves the boundary out (the
        // dummy pressure reads the fluid only).
        let view = view(
            &b.fluid,
            b.cell_start,
            b.region,
            (Points::EMPTY, &[]),
            b.bnd_cell_start,
            n,
            &self.scene,
        );
        let (x, y, source) = (&*b.bnd.x, &*b.bnd.y, &*b.bnd_source);
        exec.for_each_chunk_pair(
            &mut b.bnd.p[..nb],
            &mut b.bnd.rho[..nb],
            &|start, p_out, rho_out| {
                for (i, (p, rho)) in p_out.iter_mut().zip(rho_out.iter_mut()).enumerate() {
                    let k = start + i;
                    if source[k] != u32::MAX {
                        continue;
                    }
                    let pr = view.dummy_pressure(g, x[k], y[k]);
                    *p = pr;
                    *rho = eos.density_near(pr, eos.density_near(pr, eos.rho0));
                }
            },
        );
    }

    /// Step 4: the density filter (Shepard's, SPEC 1.5, or MLS, [`crate::filter`]); the
    /// filtered densities replace the fluid's (the unfiltered ones are kept in case the step
    /// fails).
    fn shepard<E: Executor>(&mut self, exec: &E) {
        let filter = self.scene.density_filter;
        let (nb, out, _) = self.split_for_loop();
        match filter {
            DensityFilter::Shepard => {
                exec.for_each_chunk(out, &|start, chunk| nb.shepard_chunk(start, chunk))
            }
            DensityFilter::Mls => exec.for_each_chunk(out, &|start, chunk| {
                for (i, d) in chunk.iter_mut().enumerate() {
                    *d = Deriv {
                        drho: mls_density(&nb, start + i),
                        ..Deriv::ZERO
                    };
                }
            }),
        }
        let n = self.n;
        let verlet = self.scene.integrator.is_verlet();
        let b = &mut self.buf;
        let deriv = &*b.deriv;
        exec.for_each_chunk_pair(
            &mut b.fluid.rho[..n],
            &mut unfiltered(verlet, b.rho_unfiltered, &mut b.saved)[..n],
            &|start, rho, kept| {
                for (i, (r, k)) in rho.iter_mut().zip(kept.iter_mut()).enumerate() {
                    *k = *r;
                    *r = deriv[start + i].drho;
                }
            },
        );
        self.filtered_now = true;
    }

    /// Step 6: the pair loop.
    fn pair_loop<E: Executor>(&mut self, exec: &E) {
        let terms = Terms {
            visc: self.scene.viscosity,
            xsph: self.scene.xsph_eps.is_some(),
            diffusion: self.scene.density_diffusion,
        };
        let path = self.vector_path;
        let (nb, out, xs) = self.split_for_loop();
        rates_on(exec, &nb, path, terms, out, xs);
    }

    /// Step 7: `dt = C min(h/(c_s + |u|max), sqrt(h/|F|max), 0.125 h^2/nu)` (SPEC 1.6).
    /// Max-reductions are exact in any order: one parallel pass gives each chunk's maxima and
    /// whether its rates are finite, then the chunks' are combined.
    fn time_step<E: Executor>(&self, exec: &E) -> Result<R, Error> {
        let n = self.n;
        let b = &self.buf;
        let g = self.scene.g.unwrap_or(R::ZERO);
        let xsph = !b.xsph_x.is_empty();
        let f2_of = |d: &Deriv<R>| {
            let ay = d.ay - g;
            d.ax * d.ax + ay * ay
        };
        let finite_at = |s: usize| {
            let d = &b.deriv[s];
            let xs_ok = !xsph || (b.xsph_x[s].is_finite() & b.xsph_y[s].is_finite());
            f2_of(d).is_finite() & d.drho.is_finite() & xs_ok
        };
        // Branch-free over a chunk (max ignores NaN; finiteness is tracked apart).
        let chunk = |start: usize, len: usize| {
            let (mut f2max, mut u2max, mut finite) = (R::ZERO, R::ZERO, true);
            let (deriv, vx, vy) = (&b.deriv[start..start + len], &b.fluid.vx, &b.fluid.vy);
            for (d, s) in deriv.iter().zip(start..) {
                let f2 = f2_of(d);
                finite &= f2.is_finite() & d.drho.is_finite();
                f2max = f2max.max(f2);
                u2max = u2max.max(vx[s] * vx[s] + vy[s] * vy[s]);
            }
            if xsph {
                for (x, y) in b.xsph_x[start..start + len].iter().zip(&b.xsph_y[start..]) {
                    finite &= x.is_finite() & y.is_finite();
                }
            }
            (f2max, u2max, finite)
        };
        let both = |a: (R, R, bool), c: (R, R, bool)| (a.0.max(c.0), a.1.max(c.1), a.2 & c.2);
        let (f2max, u2max, finite) = exec.reduce_chunks(n, &chunk, &both, (R::ZERO, R::ZERO, true));
        if !finite {
            // The first particle (by slot) whose rates are not finite.
            if let Some(s) = (0..n).find(|&s| !finite_at(s)) {
                let f2 = f2_of(&b.deriv[s]).to_f64();
                return Err(self.numerical(b.id[s] as usize, Quantity::Rate, f2));
            }
        }
        let h = self.scene.kernel.h;
        let mut dt = h / (self.scene.eos.c_s + u2max.sqrt());
        if f2max > R::ZERO {
            dt = dt.min((h / f2max.sqrt()).sqrt());
        }
        if let crate::scene::ViscosityModel::Laminar { nu, .. } = self.scene.viscosity {
            dt = dt.min(R::from_f64(0.125) * h * h / nu);
        }
        let dt = self.scene.cfl * dt;
        if !(dt.is_finite() && dt > R::ZERO) {
            return Err(self.numerical(0, Quantity::TimeStep, dt.to_f64()));
        }
        Ok(dt)
    }

    fn numerical(&self, particle: usize, quantity: Quantity, value: f64) -> Error {
        Error::Numerical {
            step: self.step,
            time: self.t.to_f64(),
            particle,
            quantity,
            value,
        }
    }

    /// Moves the fluid to its new state at `t_new` (`update_fluid`, with the limits of this
    /// scene); returns the wall reflections.
    fn update<E: Executor>(
        &mut self,
        exec: &E,
        t_new: R,
        walls: &Walls<R>,
        new_state: impl Fn(&Old<R>, &Deriv<R>, (R, R)) -> NewState<R> + Sync,
        keep: Keep,
    ) -> Result<u64, Error> {
        let lim = Limits {
            rho_min: self.scene.rho_min,
            rho_max: self.scene.rho_max,
            length: self.scene.length,
            height: self.scene.height,
            step: self.step,
            time: t_new.to_f64(),
        };
        update_fluid(exec, &mut self.buf, self.n, &lim, walls, new_state, keep)
    }

    /// Step 8, explicit Euler or Verlet with XSPH (SPEC 1.6), checked before it is written: a
    /// failed check leaves the state untouched. Then step 9, the sort.
    ///
    /// Euler: `u' = u + dt F`, `rho' = rho + dt D`, `r' = r + dt u_hat + dt^2/2 F`,
    /// `u_hat = u + eps sum_b (m_b/rho_bar)(u_b - u_a) W_ab`. Verlet: `u' = u_prev + 2 dt F`,
    /// `rho' = rho_prev + 2 dt D`, the same position update.
    fn integrate<E: Executor>(&mut self, exec: &E, dt: R, filtered: bool) -> Result<(), Error> {
        let t_new = self.t + dt;
        let walls = self.walls_at(t_new);
        let half_dt2 = dt * dt * R::from_f64(0.5);
        let eps = self.scene.xsph_eps.unwrap_or(R::ZERO);
        let g = self.scene.g.unwrap_or(R::ZERO);
        let xsph = self.scene.xsph_eps.is_some();
        // Leapfrog from the previous step, except on Euler steps: the first, every N-th, and
        // those that just filtered the density (the previous density was not filtered).
        let (leapfrog, keep) = match self.scene.integrator {
            Integrator::Verlet { euler_every } => (
                !filtered && !self.step.is_multiple_of(euler_every as u64),
                Keep::Previous,
            ),
            Integrator::Euler | Integrator::Symplectic => (false, Keep::Nothing),
        };
        let two_dt = dt + dt;
        let new_state = |o: &Old<R>, d: &Deriv<R>, xs: (R, R)| {
            let (ax, ay) = (d.ax, d.ay - g);
            let (ux, uy) = if xsph {
                (o.vx + eps * xs.0, o.vy + eps * xs.1)
            } else {
                (o.vx, o.vy)
            };
            let (vx, vy, rho) = if leapfrog {
                (
                    o.kept_vx + two_dt * ax,
                    o.kept_vy + two_dt * ay,
                    o.kept_rho + two_dt * d.drho,
                )
            } else {
                (o.vx + dt * ax, o.vy + dt * ay, o.rho + dt * d.drho)
            };
            let mut q = (
                o.x + dt * ux + half_dt2 * ax,
                o.y + dt * uy + half_dt2 * ay,
                vx,
                vy,
            );
            let hit = walls.contain(o.x, &mut q);
            (q.0, q.1, q.2, q.3, rho, hit)
        };
        let reflections = self.update(exec, t_new, &walls, new_state, keep)?;
        self.t = t_new;
        // Saturating: a restored checkpoint may hold any counts.
        self.step = self.step.saturating_add(1);
        self.reflections = self.reflections.saturating_add(reflections);
        self.sort_fluid(exec) // 9. neighbour grid for the next step
    }

    /// Step 8, symplectic position Verlet (DualSPHysics style, second order): 8a predictor
    /// to t + dt/2 and its sort; steps 1, 2, 5 and 6 again at the predicted state (the plate
    /// at t + dt/2, its ghosts, equation of state and pair loop); 8c corrector to t + dt, then
    /// step 9. The state at t is kept in `buf.saved` and put back (and the half step's sort
    /// undone) if anything after the predictor fails, so a failed step leaves the state
    /// untouched. The time step is the one of step 7 (from the rates at t), as in
    /// DualSPHysics.
    fn symplectic<E: Executor>(&mut self, exec: &E, dt: R) -> Result<(), Error> {
        let half = dt * R::from_f64(0.5);
        let t_half = self.t + half;
        let predicted = self.predict(exec, half)?; // 8a. predictor (checked before written)
        if let Err(e) = self.sort_fluid(exec) {
            self.restore_start();
            self.sort_fluid(exec)?;
            return Err(e);
        }
        let result = self
            .rates_at(exec, t_half) // 8b. rates at the half step
            .and_then(|()| self.correct(exec, dt)); // 8c. corrector
        match result {
            Ok(corrected) => {
                self.t += dt;
                self.step = self.step.saturating_add(1);
                self.reflections = self.reflections.saturating_add(predicted + corrected);
                self.sort_fluid(exec) // 9. neighbour grid for the next step
            }
            Err(e) => {
                // The state at t, sorted again: the slots it had (the order is a function
                // of the positions).
                self.restore_start();
                self.sort_fluid(exec)?;
                Err(e)
            }
        }
    }

    /// 8a: `r* = r + dt/2 u_hat`, `u* = u + dt/2 F`, `rho* = rho + dt/2 D` with the rates at
    /// t (`u_hat` as in Euler: XSPH moves the particles); the state at t goes to `buf.saved`.
    /// Returns the wall reflections.
    fn predict<E: Executor>(&mut self, exec: &E, half: R) -> Result<u64, Error> {
        let t_half = self.t + half;
        let walls = self.walls_at(t_half);
        let eps = self.scene.xsph_eps.unwrap_or(R::ZERO);
        let g = self.scene.g.unwrap_or(R::ZERO);
        let xsph = self.scene.xsph_eps.is_some();
        let new_state = |o: &Old<R>, d: &Deriv<R>, xs: (R, R)| {
            let (ax, ay) = (d.ax, d.ay - g);
            let (ux, uy) = if xsph {
                (o.vx + eps * xs.0, o.vy + eps * xs.1)
            } else {
                (o.vx, o.vy)
            };
            let mut q = (
                o.x + half * ux,
                o.y + half * uy,
                o.vx + half * ax,
                o.vy + half * ay,
            );
            let hit = walls.contain(o.x, &mut q);
            (q.0, q.1, q.2, q.3, o.rho + half * d.drho, hit)
        };
        self.update(exec, t_half, &walls, new_state, Keep::Start)
    }

    /// 8b: the rates at the predicted state (steps 1, 2, 5 and 6 at t + dt/2). The gauges
    /// and the Shepard filter are not repeated: they belong to the state at t.
    fn rates_at<E: Executor>(&mut self, exec: &E, t_half: R) -> Result<(), Error> {
        let walls = self.walls_at(t_half); // 1. plate motion at t + dt/2
        self.boundary_points(exec, &walls)?; // 2. regions and ghosts of the predicted state
        self.fill_pressures(exec); // 5. equation of state, ghost and dummy fields
        self.dummy_fields(exec);
        self.pair_loop(exec); // 6. pair loop
        Ok(())
    }

    /// 8c: `u' = u + dt F*`, `r' = r* + dt/2 (u' + eps xsph*)`,
    /// `rho' = rho (2 - e)/(2 + e)` with `e = -(D*/rho*) dt` (DualSPHysics's form: the
    /// (1,1) Pade approximant of the exact `rho exp(-e)` of `d rho/dt = (D/rho) rho`, second
    /// order like `rho + dt D*`, and positive for any |e| < 2), where `*` marks the half step.
    /// Returns the wall reflections.
    fn correct<E: Executor>(&mut self, exec: &E, dt: R) -> Result<u64, Error> {
        let t_new = self.t + dt;
        let walls = self.walls_at(t_new);
        let half = dt * R::from_f64(0.5);
        let two = R::ONE + R::ONE;
        let eps = self.scene.xsph_eps.unwrap_or(R::ZERO);
        let g = self.scene.g.unwrap_or(R::ZERO);
        let xsph = self.scene.xsph_eps.is_some();
        let new_state = |o: &Old<R>, d: &Deriv<R>, xs: (R, R)| {
            let (ax, ay) = (d.ax, d.ay - g);
            let (vx, vy) = (o.kept_vx + dt * ax, o.kept_vy + dt * ay);
            let (ux, uy) = if xsph {
                (vx + eps * xs.0, vy + eps * xs.1)
            } else {
                (vx, vy)
            };
            let e = -(d.drho / o.rho) * dt;
            let rho = o.kept_rho * (two - e) / (two + e);
            let mut q = (o.x + half * ux, o.y + half * uy, vx, vy);
            let hit = walls.contain(o.x, &mut q);
            (q.0, q.1, q.2, q.3, rho, hit)
        };
        self.update(exec, t_new, &walls, new_state, Keep::Nothing)
    }

    /// Puts back the state at the start of the step after a failed symplectic step (in the
    /// slots of the current order; the caller undoes the half step's sort).
    fn restore_start(&mut self) {
        let eos = self.scene.eos;
        let (f, s0) = (&mut self.buf.fluid, &self.buf.saved);
        for i in 0..self.n {
            f.x[i] = s0.x[i];
            f.y[i] = s0.y[i];
            f.vx[i] = s0.vx[i];
            f.vy[i] = s0.vy[i];
            f.rho[i] = s0.rho[i];
            f.p[i] = eos.pressure(f.rho[i]);
        }
    }

    /// Step 3: samples the gauges when `t` has reached the next sample time
    /// (`k * interval`, k = 0, 1, ...). Uses the grid of the state at `t`.
    fn sample_gauges(&mut self, walls: &Walls<R>) -> bool {
        self.sample = None;
        if self.scene.gauges.is_empty() {
            return false;
        }
        let (interval, t) = (self.scene.gauge_interval, self.t);
        let beyond = |k: u64| interval * R::from_f64(k as f64) > t;
        if beyond(self.next_sample) {
            return false; // not due yet
        }
        // The next sample is the first k with `interval * k > t`. That test is monotone in k,
        // so bisection finds the same k as counting up one interval at a time, in at most 64
        // tests however far behind the schedule is (a restored checkpoint can put t anywhere).
        let (mut lo, mut hi) = (self.next_sample, u64::MAX);
        if beyond(hi) {
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if beyond(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
        }
        self.next_sample = hi;
        let sample = self.measure_gauges(walls);
        self.sample = Some(sample);
        true
    }

    fn measure_gauges(&self, walls: &Walls<R>) -> GaugeSample<R> {
        let nb = self.neighbourhood();
        let dy = self.scene.dx / R::from_u32(10);
        let threshold = R::from_f64(SURFACE_DENSITY);
        let mut y = Vec::new();
        for &x in &self.scene.gauges {
            let _ = y.push(surface_height(
                &nb,
                x,
                walls.floor(x),
                self.scene.height,
                dy,
                threshold,
            ));
        }
        GaugeSample { t: self.t, y }
    }
}

/// The first `nb` sorted boundary points (with their masses, if they carry any) and their tags.
fn boundary_points<'s, R>(
    bnd: &'s crate::particles::Fields<'_, R>,
    m: &'s [R],
    tag: &'s [u8],
    nb: usize,
) -> (Points<'s, R>, &'s [u8]) {
    (
        Points::of(bnd, nb).with_masses(&m[..m.len().min(nb)]),
        &tag[..nb],
    )
}

/// The neighbourhood of the pair loops: the first `n` fluid slots with their cell table and
/// regions, and the given boundary points (fields and tags) with theirs.
fn view<'s, R: Real>(
    fluid: &'s crate::particles::Fields<'_, R>,
    cell_start: &'s [u32],
    region: &'s [u8],
    (bnd, bnd_tag): (Points<'s, R>, &'s [u8]),
    bnd_cell_start: &'s [u32],
    n: usize,
    scene: &Scene<R>,
) -> Neighbourhood<'s, R> {
    Neighbourhood {
        fluid: Points::of(fluid, n),
        cell_start,
        region: &region[..n],
        bnd,
        bnd_tag,
        bnd_cell_start,
        m: scene.mass(),
        geo: scene.grid,
        kernel: scene.kernel,
    }
}

/// Where the Shepard filter keeps the unfiltered density: with Verlet (whose filtered steps
/// are Euler steps) the previous step's density, dead during such a step; else its own array.
fn unfiltered<'b, R>(
    verlet: bool,
    own: &'b mut [R],
    saved: &'b mut crate::particles::Saved<'_, R>,
) -> &'b mut [R] {
    if verlet {
        saved.rho
    } else {
        own
    }
}

/// `to[s] = from[perm[s]]` for every slot `s` of `perm`, in parallel chunks.
fn permute_into<R: Real, E: Executor>(exec: &E, perm: &[u32], from: &[R], to: &mut [R]) {
    let n = perm.len();
    exec.for_each_chunk(&mut to[..n], &|start, out| {
        for (o, &p) in out.iter_mut().zip(&perm[start..]) {
            *o = from[p as usize];
        }
    });
}

/// What a new particle state must respect: finite, density within bounds, inside the tank
/// and above the floor. `step` and `time` go into the error.
struct Limits<R> {
    rho_min: R,
    rho_max: R,
    length: R,
    height: R,
    step: u64,
    time: f64,
}

/// A particle's new state: x, y, vx, vy, rho, and whether the wall safety net reflected it.
type NewState<R> = (R, R, R, R, R, bool);

/// What an integrator's `new_state` reads of one particle: its state at the start of the
/// update and what the integrator kept (zero where it keeps nothing).
struct Old<R> {
    x: R,
    y: R,
    vx: R,
    vy: R,
    rho: R,
    kept_vx: R,
    kept_vy: R,
    kept_rho: R,
}

impl<R: Real> Old<R> {
    /// Slot `s` of the fluid and of what the integrator kept.
    #[inline(always)]
    fn at(
        f: &crate::particles::Fields<'_, R>,
        sv: &crate::particles::Saved<'_, R>,
        s: usize,
    ) -> Self {
        let kept = |a: &[R]| a.get(s).copied().unwrap_or(R::ZERO);
        Old {
            x: f.x[s],
            y: f.y[s],
            vx: f.vx[s],
            vy: f.vy[s],
            rho: f.rho[s],
            kept_vx: kept(sv.vx),
            kept_vy: kept(sv.vy),
            kept_rho: kept(sv.rho),
        }
    }
}

/// What the update saves of the old state before it writes the new one.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Keep {
    /// Nothing (Euler, the symplectic corrector).
    Nothing,
    /// Velocity and density: Verlet's previous step.
    Previous,
    /// Position, velocity and density: the symplectic step's start.
    Start,
}

/// Fluid particle `n` of the starting state at rest at (x, y), numbered `n`, with the
/// hydrostatic density of its depth.
fn place_at_rest<R: Real>(
    buf: &mut Buffers<'_, R>,
    ib: &crate::scene::InitBlock,
    n: usize,
    x: f64,
    y: f64,
) {
    let rho = Tait::<f64>::hydrostatic_density(ib.rho0, ib.c_s, ib.g, ib.depth - y);
    let f = &mut buf.fluid;
    f.x[n] = R::from_f64(x);
    f.y[n] = R::from_f64(y);
    f.vx[n] = R::ZERO;
    f.vy[n] = R::ZERO;
    f.rho[n] = R::from_f64(rho);
    buf.id[n] = n as u32;
}

/// Flag bits of the update, per slot in `Buffers::perm` (the sort index, free between sorts).
const REFLECTED: u32 = 1;
const FAILED: u32 = 2;

/// The error for particle `p` whose new state is `(x, y, vx, vy, rho)`, if it breaks `lim`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn check<R: Real>(
    lim: &Limits<R>,
    walls: &Walls<R>,
    p: usize,
    x: R,
    y: R,
    vx: R,
    vy: R,
    rho: R,
) -> Option<Error> {
    let err = |quantity, value| Error::Numerical {
        step: lim.step,
        time: lim.time,
        particle: p,
        quantity,
        value,
    };
    if !(x.is_finite() && y.is_finite()) {
        Some(err(Quantity::Position, x.to_f64()))
    } else if !(vx.is_finite() && vy.is_finite()) {
        Some(err(Quantity::Velocity, vx.to_f64()))
    } else if !(rho.is_finite() && rho >= lim.rho_min && rho <= lim.rho_max) {
        Some(err(Quantity::Density, rho.to_f64()))
    } else if x < R::ZERO || x > lim.length || y > lim.height || y < walls.floor(x) {
        Some(Error::LeftDomain {
            step: lim.step,
            time: lim.time,
            particle: p,
            x: x.to_f64(),
            y: y.to_f64(),
        })
    } else {
        None
    }
}

/// The two passes of every update, both in parallel chunks. Pass 1: each fluid particle's
/// new state (`new_state(old state, rates, XSPH sums)`) and its check into flags, the new
/// state into storage free during the update (density and velocity over the slot's rates,
/// each slot read before it is written; the positions into the free pair, the XSPH sums or
/// the spare arrays, [`Buffers::spare_x`]); nothing
/// of the state is written. The first failure by particle number (a min-reduction, exact in
/// any order) is returned as the error. Pass 2, when nothing failed: the arrays trade places
/// (the new positions become the state, the old ones free, or kept by `keep`; what `keep`
/// asks of the old velocity and density becomes the kept arrays) and the new velocity and
/// density are copied from the rates, each slot its own. Returns the wall reflections.
fn update_fluid<R: Real, E: Executor>(
    exec: &E,
    b: &mut Buffers<'_, R>,
    n: usize,
    lim: &Limits<R>,
    walls: &Walls<R>,
    new_state: impl Fn(&Old<R>, &Deriv<R>, (R, R)) -> NewState<R> + Sync,
    keep: Keep,
) -> Result<u64, Error> {
    let xsph = !b.xsph_x.is_empty();
    // Pass 1: new states into free storage, checks into flags.
    {
        let (f, sv) = (&b.fluid, &b.saved);
        let (nx, ny) = if xsph {
            (&mut *b.xsph_x, &mut *b.xsph_y)
        } else {
            (&mut *b.spare_x, &mut *b.spare_y)
        };
        let chunk = (
            &mut b.perm[..n],
            (&mut b.deriv[..n], (&mut nx[..n], &mut ny[..n])),
        );
        exec.for_each_split(chunk, &|start, (flags, (deriv, (nx, ny)))| {
            for (i, fl) in flags.iter_mut().enumerate() {
                let o = Old::at(f, sv, start + i);
                let xs = if xsph {
                    (nx[i], ny[i])
                } else {
                    (R::ZERO, R::ZERO)
                };
                let (x, y, vx, vy, rho, hit) = new_state(&o, &deriv[i], xs);
                let bad = check(lim, walls, 0, x, y, vx, vy, rho).is_some();
                *fl = (hit as u32 * REFLECTED) | (bad as u32 * FAILED);
                deriv[i] = Deriv {
                    drho: rho,
                    ax: vx,
                    ay: vy,
                };
                nx[i] = x;
                ny[i] = y;
            }
        });
    }
    let mut first: Option<(u32, usize)> = None;
    let mut reflections = 0u64;
    for (s, &fl) in b.perm[..n].iter().enumerate() {
        reflections += (fl & REFLECTED) as u64;
        let id = b.id[s];
        if fl & FAILED != 0 && first.is_none_or(|(q, _)| id < q) {
            first = Some((id, s));
        }
    }
    let (f, sv) = (&mut b.fluid, &mut b.saved);
    let (nx, ny) = if xsph {
        (&mut b.xsph_x, &mut b.xsph_y)
    } else {
        (&mut b.spare_x, &mut b.spare_y)
    };
    if let Some((id, s)) = first {
        let d = &b.deriv[s];
        if let Some(e) = check(lim, walls, id as usize, nx[s], ny[s], d.ax, d.ay, d.drho) {
            return Err(e);
        }
    }
    // Pass 2: the new positions take the state's place (the old ones go where `keep` asks,
    // or become free), the old velocity and density become the kept ones if asked (the
    // arrays they replace, free, receive the new ones).
    if keep == Keep::Start {
        core::mem::swap(&mut sv.x, &mut f.x);
        core::mem::swap(&mut sv.y, &mut f.y);
    }
    core::mem::swap(&mut f.x, nx);
    core::mem::swap(&mut f.y, ny);
    if keep != Keep::Nothing {
        core::mem::swap(&mut sv.vx, &mut f.vx);
        core::mem::swap(&mut sv.vy, &mut f.vy);
        core::mem::swap(&mut sv.rho, &mut f.rho);
    }
    let deriv = &b.deriv[..n];
    let chunk = (&mut f.vx[..n], (&mut f.vy[..n], &mut f.rho[..n]));
    exec.for_each_split(chunk, &|start, (vx, (vy, rho))| {
        for (i, d) in deriv[start..start + vx.len()].iter().enumerate() {
            vx[i] = d.ax;
            vy[i] = d.ay;
            rho[i] = d.drho;
        }
    });
    Ok(reflections)
}

/// Appends raw boundary points, counting past the capacity so the error can say how many
/// were needed.
struct BoundaryWriter<'w, 'a, R> {
    raw: &'w mut crate::particles::RawBoundary<'a, R>,
    k: usize,
    overflow: bool,
}

impl<R: Real> BoundaryWriter<'_, '_, R> {
    /// Appends `g` made from fluid slot `source` (`u32::MAX` for a dummy), its mass its share
    /// of the particles' mass `m`.
    #[inline]
    fn push(&mut self, g: Ghost<R>, source: u32, m: R) {
        let k = self.k;
        if let Some(slot) = self.raw.m.get_mut(k) {
            *slot = m * g.w;
        }
        if k < self.raw.x.len() {
            self.raw.x[k] = g.x;
            self.raw.y[k] = g.y;
            self.raw.vx[k] = g.vx;
            self.raw.vy[k] = g.vy;
            self.raw.tag[k] = g.tag;
            self.raw.source[k] = source;
        } else {
            self.overflow = true;
        }
        self.k += 1;
    }
}
