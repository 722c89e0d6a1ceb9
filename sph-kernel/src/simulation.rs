//! The simulation: a validated scene, caller-provided buffers, and the step.
//!
//! The step runs in this fixed order (SPEC sections in brackets):
//! 1. plate motion: the plate's top and velocity at t \[3.2\];
//! 2. regions and ghosts: each fluid particle's edge region, its mirror particles \[2.1, 2.2\];
//! 3. neighbour grid: counting sort of all points by cell, sorted copy of positions,
//!    velocities, masses and tags;
//! 4. gauges, when a sample is due: free-surface height at each gauge \[3.4\];
//! 5. Shepard filter, every N steps \[1.5\];
//! 6. equation of state for the fluid, ghost density and pressure with the hydrostatic
//!    correction \[1.4, 2.1\];
//! 7. pair loop: continuity, momentum, viscosity, XSPH \[1.2, 1.3, 1.6\];
//! 8. time step from the CFL bound \[1.6\];
//! 9. update (explicit Euler with XSPH, or Verlet), checked before it is written \[1.6\];
//!    the symplectic integrator instead moves to a predicted half step (9a), runs steps 1-3,
//!    6 and 7 again there (9b: plate, ghosts, grid, equation of state and pair loop at
//!    t + dt/2) and corrects from the state at t (9c).
//!
//! A step that fails (non-finite value, density out of bounds, particle outside the fluid
//! domain) returns an error and leaves the state as it was before the step: the last good
//! state stays readable.

use crate::boundary::Walls;
use crate::checksum::Fnv1a;
use crate::eos::Tait;
use crate::error::{Buffer, CheckpointError, Error, Quantity};
use crate::forces::{rates, Neighbourhood};
use crate::gauge::{surface_height, SURFACE_DENSITY};
use crate::grid;
use crate::parallel::Executor;
use crate::particles::{Buffers, Deriv};
use crate::real::Real;
use crate::scene::{Integrator, Scene, WallMethod, MAX_GAUGES};
use heapless::Vec;

const CHECKPOINT_VERSION: u32 = 1;
const CHECKPOINT_HEADER: usize = 4 + 4 + 4 + 4 * 8;
const CHECKPOINT_FIELDS: usize = 9;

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

/// Read-only view of the fluid state.
#[derive(Clone, Copy)]
pub struct FluidView<'s, R> {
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
    /// Mass \[kg/m\].
    pub m: &'s [R],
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
        };
        let m = sim.scene.mass();
        let mut n = 0;
        for j in 0..ny {
            let y = (j as f64 + 0.5) * sy;
            let rho = Tait::<f64>::hydrostatic_density(ib.rho0, ib.c_s, ib.g, ib.depth - y);
            for i in 0..nx {
                let x = ib.x0 + (i as f64 + 0.5) * sx;
                if x >= ib.plate_x0 && x < ib.plate_x1 && y < ib.plate_top0 {
                    continue;
                }
                if let Some(r) = ib.ramp {
                    // Inside the ramp, or closer than dx/2 to its slope.
                    let h = r.height * (1.0 - (x - r.x0) / r.length);
                    let cos = r.length / libm::sqrt(r.length * r.length + r.height * r.height);
                    if x >= r.x0 && x <= r.x0 + r.length && (y - h) * cos < 0.5 * ib.dx {
                        continue;
                    }
                }
                let f = &mut sim.buf.fluid;
                f.x[n] = R::from_f64(x);
                f.y[n] = R::from_f64(y);
                f.vx[n] = R::ZERO;
                f.vy[n] = R::ZERO;
                f.rho[n] = R::from_f64(rho);
                f.m[n] = m;
                n += 1;
            }
        }
        sim.n = n;
        for i in 0..n {
            sim.buf.fluid.p[i] = sim.scene.eos.pressure(sim.buf.fluid.rho[i]);
        }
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
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// Sets particle `i`'s state (for tests and embedders that place particles themselves,
    /// e.g. exactly on a wall or a region border). The previous-step values of the Verlet
    /// integrator are set to the same velocity and density. `false` if `i` is out of range.
    pub fn set_particle(&mut self, i: usize, x: R, y: R, vx: R, vy: R, rho: R) -> bool {
        if i >= self.n {
            return false;
        }
        let (f, pr) = (&mut self.buf.fluid, &mut self.buf.prev);
        f.x[i] = x;
        f.y[i] = y;
        f.vx[i] = vx;
        f.vy[i] = vy;
        f.rho[i] = rho;
        f.p[i] = self.scene.eos.pressure(rho);
        pr.vx[i] = vx;
        pr.vy[i] = vy;
        pr.rho[i] = rho;
        true
    }

    /// The fluid state.
    pub fn fluid(&self) -> FluidView<'_, R> {
        let f = &self.buf.fluid;
        let n = self.n;
        FluidView {
            x: &f.x[..n],
            y: &f.y[..n],
            vx: &f.vx[..n],
            vy: &f.vy[..n],
            rho: &f.rho[..n],
            p: &f.p[..n],
            m: &f.m[..n],
        }
    }
    /// Ghost and dummy points of the last step (the same fields as the fluid).
    pub fn boundary(&self) -> FluidView<'_, R> {
        let b = &self.buf.bnd;
        let n = self.n_bnd;
        FluidView {
            x: &b.x[..n],
            y: &b.y[..n],
            vx: &b.vx[..n],
            vy: &b.vy[..n],
            rho: &b.rho[..n],
            p: &b.p[..n],
            m: &b.m[..n],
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

    /// The walls at time `t`.
    fn walls_at(&self, t: R) -> Walls<R> {
        Walls {
            length: self.scene.length,
            reach: self.scene.kernel.h + self.scene.kernel.h,
            plate: self
                .scene
                .plate
                .as_ref()
                .map(|p| (p.x0, p.x1, p.motion.state(t))),
            ramp: self.scene.ramp,
        }
    }

    /// Feeds the state's byte stream (see [`crate::checksum`]) to `sink`.
    pub fn visit_state(&self, mut sink: impl FnMut(&[u8])) {
        let mut b = [0u8; 16];
        sink(&self.step.to_le_bytes());
        self.t.write_le_bytes(&mut b);
        sink(&b[..R::BYTES]);
        sink(&(self.n as u64).to_le_bytes());
        let f = self.fluid();
        for i in 0..self.n {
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
        CHECKPOINT_HEADER + R::BYTES * (1 + CHECKPOINT_FIELDS * self.n)
    }

    /// Writes everything the next steps depend on (little endian): a header (magic `SPHK`,
    /// format version, size of the real type, particle count, step, next gauge sample, wall
    /// reflections), the time, then per particle `x, y, vx, vy, rho`, the previous step's
    /// `vx, vy, rho` (Verlet) and `m`. Everything else is rebuilt at the start of a step, so a
    /// run restored from a checkpoint continues bit for bit.
    pub fn write_checkpoint(&self, mut sink: impl FnMut(&[u8])) {
        sink(b"SPHK");
        sink(&CHECKPOINT_VERSION.to_le_bytes());
        sink(&(R::BYTES as u32).to_le_bytes());
        for v in [self.n as u64, self.step, self.next_sample, self.reflections] {
            sink(&v.to_le_bytes());
        }
        let mut b = [0u8; 16];
        let mut put = |v: R| {
            v.write_le_bytes(&mut b);
            sink(&b[..R::BYTES]);
        };
        put(self.t);
        let (f, pr) = (&self.buf.fluid, &self.buf.prev);
        for i in 0..self.n {
            for v in [
                f.x[i], f.y[i], f.vx[i], f.vy[i], f.rho[i], pr.vx[i], pr.vy[i], pr.rho[i], f.m[i],
            ] {
                put(v);
            }
        }
    }

    /// Restores a checkpoint written by [`Simulation::write_checkpoint`] for the same scene.
    /// Nothing is changed unless the whole checkpoint is accepted.
    pub fn restore_checkpoint(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let bad = |e| Err(Error::Checkpoint(e));
        if bytes.len() < CHECKPOINT_HEADER {
            return bad(CheckpointError::Length);
        }
        let u32_at =
            |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        let u64_at = |o: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&bytes[o..o + 8]);
            u64::from_le_bytes(a)
        };
        if &bytes[..4] != b"SPHK" || u32_at(4) != CHECKPOINT_VERSION {
            return bad(CheckpointError::Format);
        }
        if u32_at(8) as usize != R::BYTES {
            return bad(CheckpointError::Precision);
        }
        if u64_at(12) != self.n as u64 {
            return bad(CheckpointError::Particles);
        }
        if bytes.len() != self.checkpoint_len() {
            return bad(CheckpointError::Length);
        }
        self.step = u64_at(20);
        self.next_sample = u64_at(28);
        self.reflections = u64_at(36);
        let mut o = CHECKPOINT_HEADER;
        let mut get = || {
            let v = R::read_le_bytes(&bytes[o..o + R::BYTES]);
            o += R::BYTES;
            v
        };
        self.t = get();
        let (f, pr) = (&mut self.buf.fluid, &mut self.buf.prev);
        for i in 0..self.n {
            f.x[i] = get();
            f.y[i] = get();
            f.vx[i] = get();
            f.vy[i] = get();
            f.rho[i] = get();
            pr.vx[i] = get();
            pr.vy[i] = get();
            pr.rho[i] = get();
            f.m[i] = get();
        }
        let eos = self.scene.eos;
        for i in 0..self.n {
            f.p[i] = eos.pressure(f.rho[i]);
        }
        self.sample = None;
        Ok(())
    }

    /// Advances one time step (see the module docs for the order).
    pub fn step<E: Executor>(&mut self, exec: &E) -> Result<StepInfo<R>, Error> {
        let next_sample = self.next_sample;
        let filtered = match self.scene.shepard_period {
            Some(n) => self.step > 0 && self.step.is_multiple_of(n as u64),
            None => false,
        };
        let result = self.advance(exec, filtered);
        if result.is_err() {
            // A failed step leaves the state as it was: the gauge schedule, and the density
            // if the Shepard filter had replaced it.
            self.next_sample = next_sample;
            self.sample = None;
            if filtered {
                let (f, pr) = (&mut self.buf.fluid, &self.buf.prev);
                for i in 0..self.n {
                    f.rho[i] = pr.rho_unfiltered[i];
                    f.p[i] = self.scene.eos.pressure(f.rho[i]);
                }
            }
        }
        result
    }

    fn advance<E: Executor>(&mut self, exec: &E, filtered: bool) -> Result<StepInfo<R>, Error> {
        let walls = self.walls_at(self.t); // 1. plate motion
        self.ghosts(&walls)?; // 2. regions and ghosts
        self.sort(exec)?; // 3. neighbour grid
        let sampled = self.sample_gauges(&walls); // 4. gauges
        if filtered {
            self.fill_pressures(exec); // 5. Shepard filter
            self.dummy_fields(exec);
            self.shepard(exec);
        }
        self.fill_pressures(exec); // 6. equation of state, ghost and dummy fields
        self.dummy_fields(exec);
        self.pair_loop(exec); // 7. pair loop
        let dt = self.time_step()?; // 8. time step
                                    // 9. update (symplectic: 9a predictor, 9b rates at the half step, 9c corrector)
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

    /// Step 2: regions (SPEC 2.2) and ghost geometry (SPEC 2.1) for every fluid particle.
    fn ghosts(&mut self, walls: &Walls<R>) -> Result<(), Error> {
        let mirror_walls = self.scene.walls == WallMethod::Ghost;
        let b = &mut self.buf;
        let mut out = BoundaryWriter {
            bnd: &mut b.bnd,
            tag: b.tag,
            source: b.source,
            k: 0,
            overflow: false,
        };
        for i in 0..self.n {
            let (x, y) = (b.fluid.x[i], b.fluid.y[i]);
            if !mirror_walls {
                b.region[i] = crate::boundary::region::NONE;
                continue;
            }
            let reg = walls.region(x, y);
            b.region[i] = reg;
            let m = b.fluid.m[i];
            walls.ghosts(x, y, b.fluid.vx[i], b.fluid.vy[i], reg, |g| {
                out.push(g.x, g.y, g.vx, g.vy, m, g.tag, i as u32)
            });
        }
        let n_ghost = out.k;
        let m = self.scene.mass();
        crate::dummies::dummies(walls, &self.scene.dummies, |x, y, vx, vy| {
            out.push(x, y, vx, vy, m, 0, u32::MAX)
        });
        let (k, cap) = (out.k, out.bnd.x.len());
        if out.overflow {
            return Err(Error::Capacity {
                buffer: Buffer::Boundary,
                needed: k,
                capacity: cap,
            });
        }
        self.n_ghost = n_ghost;
        self.n_bnd = k;
        Ok(())
    }

    /// Step 3: counting sort of all points; sorted copies of the geometric fields.
    fn sort<E: Executor>(&mut self, exec: &E) -> Result<(), Error> {
        let n = self.n;
        let total = n + self.n_bnd;
        let b = &mut self.buf;
        if b.perm.len() < total {
            return Err(Error::Capacity {
                buffer: Buffer::Sorted,
                needed: total,
                capacity: b.perm.len(),
            });
        }
        let (f, g) = (&b.fluid, &b.bnd);
        let pos = |p: usize| {
            if p < n {
                (f.x[p], f.y[p])
            } else {
                (g.x[p - n], g.y[p - n])
            }
        };
        if let Err(p) = grid::build(
            &self.scene.grid,
            total,
            pos,
            b.cell_of,
            b.cell_start,
            b.perm,
        ) {
            let (x, y) = pos(p);
            let particle = if p < n { p } else { b.source[p - n] as usize };
            return Err(Error::LeftDomain {
                step: self.step,
                time: self.t.to_f64(),
                particle,
                x: x.to_f64(),
                y: y.to_f64(),
            });
        }
        // Sorted copies: gathers (each sorted slot reads its own point), run in parallel.
        let (perm, s) = (&b.perm[..total], &mut b.sorted);
        gather(exec, &mut s.x[..total], perm, n, f.x, g.x);
        gather(exec, &mut s.y[..total], perm, n, f.y, g.y);
        gather(exec, &mut s.vx[..total], perm, n, f.vx, g.vx);
        gather(exec, &mut s.vy[..total], perm, n, f.vy, g.vy);
        gather(exec, &mut s.m[..total], perm, n, f.m, g.m);
        let tag = &*b.tag;
        exec.for_each_chunk(&mut b.sorted_tag[..total], &|start, out| {
            for (o, &p) in out.iter_mut().zip(&perm[start..]) {
                let p = p as usize;
                *o = if p < n { 0 } else { tag[p - n] };
            }
        });
        Ok(())
    }

    /// Step 6: P of every fluid particle, rho and P of every ghost (with the hydrostatic
    /// correction below the bed and the plate), and their sorted copies.
    fn fill_pressures<E: Executor>(&mut self, exec: &E) {
        let eos = self.scene.eos;
        let (n, n_ghost) = (self.n, self.n_ghost);
        let b = &mut self.buf;
        let f = &mut b.fluid;
        let rho_f = &*f.rho;
        exec.for_each_chunk(&mut f.p[..n], &|start, out| {
            for (p, &rho) in out.iter_mut().zip(&rho_f[start..]) {
                *p = eos.pressure(rho);
            }
        });
        let g = self.scene.g.filter(|_| self.scene.hydrostatic_ghosts);
        let (p_f, y_f, source, y_g) = (&*f.p, &*f.y, &*b.source, &*b.bnd.y);
        // Ghost k of fluid particle a: below a wall by dy, the hydrostatic pressure
        // P_a + rho_a g dy and the density that gives it.
        exec.for_each_chunk_pair(
            &mut b.bnd.p[..n_ghost],
            &mut b.bnd.rho[..n_ghost],
            &|start, p_out, rho_out| {
                for (i, (p_g, rho_g)) in p_out.iter_mut().zip(rho_out.iter_mut()).enumerate() {
                    let k = start + i;
                    let a = source[k] as usize;
                    let (rho_a, p_a) = (rho_f[a], p_f[a]);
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
        let total = n + self.n_bnd;
        let perm = &b.perm[..total];
        gather(
            exec,
            &mut b.sorted.rho[..total],
            perm,
            n,
            rho_f,
            &*b.bnd.rho,
        );
        gather(exec, &mut b.sorted.p[..total], perm, n, p_f, &*b.bnd.p);
    }

    /// The sorted points and the grid exactly as the last pair loop read them (for symplectic,
    /// the predicted half step): for benchmarks and embedders that run their own neighbour
    /// loops (`sph-host/examples/effects.rs` runs a hand-written pair loop over it).
    pub fn neighbourhood(&self) -> Neighbourhood<'_, R> {
        let b = &self.buf;
        view(
            &b.sorted,
            b.sorted_tag,
            b.perm,
            b.cell_of,
            b.cell_start,
            b.region,
            self.n,
            self.n + self.n_ghost,
            &self.scene,
        )
    }

    /// Splits the buffers into the read-only neighbourhood and the derivative output.
    fn split_for_loop(&mut self) -> (Neighbourhood<'_, R>, &mut [Deriv<R>]) {
        let total = self.n + self.n_bnd;
        let b = &mut self.buf;
        let nb = view(
            &b.sorted,
            b.sorted_tag,
            b.perm,
            b.cell_of,
            b.cell_start,
            b.region,
            self.n,
            self.n + self.n_ghost,
            &self.scene,
        );
        (nb, &mut b.deriv[..total])
    }

    /// Dummy particles' pressure from the fluid around them (SPEC 2.3), into their sorted
    /// copies; their density from the pressure.
    fn dummy_fields<E: Executor>(&mut self, exec: &E) {
        if self.n_bnd == self.n_ghost {
            return;
        }
        let g = self
            .scene
            .g
            .filter(|_| self.scene.hydrostatic_ghosts)
            .unwrap_or(R::ZERO);
        let (nb, out) = self.split_for_loop();
        exec.for_each_chunk(out, &|start, chunk| {
            nb.dummy_pressure_chunk(g, start, chunk)
        });
        let eos = self.scene.eos;
        let (n, d0) = (self.n, self.n + self.n_ghost);
        let b = &mut self.buf;
        for s in 0..n + self.n_bnd {
            let p = b.perm[s] as usize;
            if p >= d0 {
                let pr = b.deriv[s].drho;
                let rho = eos.density_near(pr, eos.density_near(pr, eos.rho0));
                b.sorted.p[s] = pr;
                b.sorted.rho[s] = rho;
                b.bnd.p[p - n] = pr;
                b.bnd.rho[p - n] = rho;
            }
        }
    }

    /// Step 5: Shepard filter; the filtered densities replace the fluid's.
    fn shepard<E: Executor>(&mut self, exec: &E) {
        let (nb, out) = self.split_for_loop();
        exec.for_each_chunk(out, &|start, chunk| nb.shepard_chunk(start, chunk));
        let total = self.n + self.n_bnd;
        let b = &mut self.buf;
        for s in 0..total {
            let p = b.perm[s] as usize;
            if p < self.n {
                // The unfiltered density is kept in case the step fails.
                b.prev.rho_unfiltered[p] = b.fluid.rho[p];
                b.fluid.rho[p] = b.deriv[s].drho;
            }
        }
    }

    /// Step 7: the pair loop.
    fn pair_loop<E: Executor>(&mut self, exec: &E) {
        let visc = self.scene.viscosity;
        let xsph = self.scene.xsph_eps.is_some();
        let (nb, out) = self.split_for_loop();
        exec.for_each_chunk(out, &|start, chunk| rates(&nb, visc, xsph, start, chunk));
    }

    /// Step 8: `dt = C min(h/(c_s + |u|max), sqrt(h/|F|max), 0.125 h^2/nu)` (SPEC 1.6).
    /// Max-reductions are exact in any order.
    fn time_step(&self) -> Result<R, Error> {
        let total = self.n + self.n_bnd;
        let b = &self.buf;
        let g = self.scene.g.unwrap_or(R::ZERO);
        let mut f2max = R::ZERO;
        for s in 0..total {
            let p = b.perm[s] as usize;
            if p >= self.n {
                continue;
            }
            let d = &b.deriv[s];
            let ay = d.ay - g;
            let f2 = d.ax * d.ax + ay * ay;
            if !(f2.is_finite() && d.drho.is_finite() && d.ux.is_finite() && d.uy.is_finite()) {
                return Err(self.numerical(p, Quantity::Rate, f2.to_f64()));
            }
            f2max = f2max.max(f2);
        }
        let mut u2max = R::ZERO;
        for i in 0..self.n {
            let (vx, vy) = (b.fluid.vx[i], b.fluid.vy[i]);
            u2max = u2max.max(vx * vx + vy * vy);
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
        new_state: impl Fn(&Old<'_, '_, R>, usize, &Deriv<R>) -> NewState<R> + Sync,
        keep: impl Fn(&mut Buffers<'_, R>, usize),
    ) -> Result<u64, Error> {
        let lim = Limits {
            rho_min: self.scene.rho_min,
            rho_max: self.scene.rho_max,
            length: self.scene.length,
            height: self.scene.height,
            step: self.step,
            time: t_new.to_f64(),
        };
        let total = self.n + self.n_bnd;
        update_fluid(
            exec,
            &mut self.buf,
            self.n,
            total,
            &lim,
            walls,
            new_state,
            keep,
        )
    }

    /// Step 9, explicit Euler or Verlet with XSPH (SPEC 1.6), checked before it is written: a
    /// failed check leaves the state untouched.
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
        let leapfrog = match self.scene.integrator {
            Integrator::Verlet { euler_every } => {
                !filtered && !self.step.is_multiple_of(euler_every as u64)
            }
            Integrator::Euler | Integrator::Symplectic => false,
        };
        let two_dt = dt + dt;
        let new_state = |o: &Old<'_, '_, R>, p: usize, d: &Deriv<R>| {
            let (f, prev) = (o.fluid, o.prev);
            let (ax, ay) = (d.ax, d.ay - g);
            let (ux, uy) = if xsph {
                (f.vx[p] + eps * d.ux, f.vy[p] + eps * d.uy)
            } else {
                (f.vx[p], f.vy[p])
            };
            let (vx, vy, rho) = if leapfrog {
                (
                    prev.vx[p] + two_dt * ax,
                    prev.vy[p] + two_dt * ay,
                    prev.rho[p] + two_dt * d.drho,
                )
            } else {
                (f.vx[p] + dt * ax, f.vy[p] + dt * ay, f.rho[p] + dt * d.drho)
            };
            let mut q = (
                f.x[p] + dt * ux + half_dt2 * ax,
                f.y[p] + dt * uy + half_dt2 * ay,
                vx,
                vy,
            );
            let hit = walls.contain(f.x[p], &mut q);
            (q.0, q.1, q.2, q.3, rho, hit)
        };
        let keep_prev = |b: &mut Buffers<'_, R>, p: usize| {
            b.prev.vx[p] = b.fluid.vx[p];
            b.prev.vy[p] = b.fluid.vy[p];
            b.prev.rho[p] = b.fluid.rho[p];
        };
        let reflections = self.update(exec, t_new, &walls, new_state, keep_prev)?;
        self.t = t_new;
        self.step += 1;
        self.reflections += reflections;
        Ok(())
    }

    /// Step 9, symplectic position Verlet (DualSPHysics style, second order): 9a predictor
    /// to t + dt/2; steps 1-3, 6 and 7 again at the predicted state (the plate at t + dt/2,
    /// its ghosts, grid, equation of state and pair loop); 9c corrector to t + dt. The state
    /// at t is kept in `buf.start` and put back if anything after the predictor fails, so a
    /// failed step leaves the state untouched. The time step is the one of step 8 (from the
    /// rates at t), as in DualSPHysics.
    fn symplectic<E: Executor>(&mut self, exec: &E, dt: R) -> Result<(), Error> {
        let half = dt * R::from_f64(0.5);
        let t_half = self.t + half;
        let predicted = self.predict(exec, half)?; // 9a. predictor (checked before written)
        let result = self
            .rates_at(exec, t_half) // 9b. rates at the half step
            .and_then(|()| self.correct(exec, dt)); // 9c. corrector
        match result {
            Ok(corrected) => {
                self.t += dt;
                self.step += 1;
                self.reflections += predicted + corrected;
                Ok(())
            }
            Err(e) => {
                self.restore_start();
                Err(e)
            }
        }
    }

    /// 9a: `r* = r + dt/2 u_hat`, `u* = u + dt/2 F`, `rho* = rho + dt/2 D` with the rates at
    /// t (`u_hat` as in Euler: XSPH moves the particles); the state at t goes to `buf.start`.
    /// Returns the wall reflections.
    fn predict<E: Executor>(&mut self, exec: &E, half: R) -> Result<u64, Error> {
        let t_half = self.t + half;
        let walls = self.walls_at(t_half);
        let eps = self.scene.xsph_eps.unwrap_or(R::ZERO);
        let g = self.scene.g.unwrap_or(R::ZERO);
        let xsph = self.scene.xsph_eps.is_some();
        let new_state = |o: &Old<'_, '_, R>, p: usize, d: &Deriv<R>| {
            let f = o.fluid;
            let (ax, ay) = (d.ax, d.ay - g);
            let (ux, uy) = if xsph {
                (f.vx[p] + eps * d.ux, f.vy[p] + eps * d.uy)
            } else {
                (f.vx[p], f.vy[p])
            };
            let mut q = (
                f.x[p] + half * ux,
                f.y[p] + half * uy,
                f.vx[p] + half * ax,
                f.vy[p] + half * ay,
            );
            let hit = walls.contain(f.x[p], &mut q);
            (q.0, q.1, q.2, q.3, f.rho[p] + half * d.drho, hit)
        };
        let keep_start = |b: &mut Buffers<'_, R>, p: usize| {
            b.start.x[p] = b.fluid.x[p];
            b.start.y[p] = b.fluid.y[p];
            b.start.vx[p] = b.fluid.vx[p];
            b.start.vy[p] = b.fluid.vy[p];
            b.start.rho[p] = b.fluid.rho[p];
        };
        self.update(exec, t_half, &walls, new_state, keep_start)
    }

    /// 9b: the rates at the predicted state (steps 1-3, 6 and 7 at t + dt/2). The gauges and
    /// the Shepard filter are not repeated: they belong to the state at t.
    fn rates_at<E: Executor>(&mut self, exec: &E, t_half: R) -> Result<(), Error> {
        let walls = self.walls_at(t_half); // 1. plate motion at t + dt/2
        self.ghosts(&walls)?; // 2. regions and ghosts of the predicted state
        self.sort(exec)?; // 3. neighbour grid
        self.fill_pressures(exec); // 6. equation of state, ghost and dummy fields
        self.dummy_fields(exec);
        self.pair_loop(exec); // 7. pair loop
        Ok(())
    }

    /// 9c: `u' = u + dt F*`, `r' = r* + dt/2 (u' + eps xsph*)`,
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
        let new_state = |o: &Old<'_, '_, R>, p: usize, d: &Deriv<R>| {
            let (s0, f) = (o.start, o.fluid);
            let (ax, ay) = (d.ax, d.ay - g);
            let (vx, vy) = (s0.vx[p] + dt * ax, s0.vy[p] + dt * ay);
            let (ux, uy) = if xsph {
                (vx + eps * d.ux, vy + eps * d.uy)
            } else {
                (vx, vy)
            };
            let e = -(d.drho / f.rho[p]) * dt;
            let rho = s0.rho[p] * (two - e) / (two + e);
            let mut q = (f.x[p] + half * ux, f.y[p] + half * uy, vx, vy);
            let hit = walls.contain(f.x[p], &mut q);
            (q.0, q.1, q.2, q.3, rho, hit)
        };
        self.update(exec, t_new, &walls, new_state, |_, _| {})
    }

    /// Puts back the state at the start of the step after a failed symplectic step.
    fn restore_start(&mut self) {
        let eos = self.scene.eos;
        let (f, s0) = (&mut self.buf.fluid, &self.buf.start);
        for i in 0..self.n {
            f.x[i] = s0.x[i];
            f.y[i] = s0.y[i];
            f.vx[i] = s0.vx[i];
            f.vy[i] = s0.vy[i];
            f.rho[i] = s0.rho[i];
            f.p[i] = eos.pressure(f.rho[i]);
        }
    }

    /// Step 4: samples the gauges when `t` has reached the next sample time
    /// (`k * interval`, k = 0, 1, ...). Uses the grid just built for the state at `t`.
    fn sample_gauges(&mut self, walls: &Walls<R>) -> bool {
        self.sample = None;
        if self.scene.gauges.is_empty() {
            return false;
        }
        let due = self.scene.gauge_interval * R::from_f64(self.next_sample as f64);
        if self.t < due {
            return false;
        }
        while self.scene.gauge_interval * R::from_f64(self.next_sample as f64) <= self.t {
            self.next_sample += 1;
        }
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

/// `out[k] = point perm[k]`'s value, from `fluid` (points below `n`) or `bnd` (the rest): a
/// gather, so the executor may run it in chunks.
fn gather<R: Real, E: Executor>(
    exec: &E,
    out: &mut [R],
    perm: &[u32],
    n: usize,
    fluid: &[R],
    bnd: &[R],
) {
    exec.for_each_chunk(out, &|start, out| {
        for (o, &p) in out.iter_mut().zip(&perm[start..]) {
            let p = p as usize;
            *o = if p < n { fluid[p] } else { bnd[p - n] };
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

/// What an integrator's `new_state` reads: the state at the start of the update.
struct Old<'s, 'a, R> {
    fluid: &'s crate::particles::Fields<'a, R>,
    prev: &'s crate::particles::Prev<'a, R>,
    start: &'s crate::particles::Start<'a, R>,
}

/// Flag bits of `Buffers::flags`.
const REFLECTED: u8 = 1;
const FAILED: u8 = 2;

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

/// The two passes of every update. Pass 1, in parallel chunks: each fluid particle's new
/// state (`new_state(old state, particle, its rates)`) replaces its rates in `deriv` (a gather:
/// each sorted slot from its own rates and particle), with its flags. Then the first failure
/// in particle-index order (a min-reduction, exact in any order) is returned, with nothing of
/// the state written. Pass 2 calls `keep(buffers, particle)` (to save what the integrator
/// needs of the old state) and writes the new states. Returns the wall reflections.
#[allow(clippy::too_many_arguments)]
fn update_fluid<R: Real, E: Executor>(
    exec: &E,
    b: &mut Buffers<'_, R>,
    n: usize,
    total: usize,
    lim: &Limits<R>,
    walls: &Walls<R>,
    new_state: impl Fn(&Old<'_, '_, R>, usize, &Deriv<R>) -> NewState<R> + Sync,
    keep: impl Fn(&mut Buffers<'_, R>, usize),
) -> Result<u64, Error> {
    // Pass 1: new states and checks.
    {
        let old = Old {
            fluid: &b.fluid,
            prev: &b.prev,
            start: &b.start,
        };
        let perm = &b.perm[..total];
        exec.for_each_chunk_pair(
            &mut b.deriv[..total],
            &mut b.flags[..total],
            &|start, derivs, flags| {
                for (i, (d, fl)) in derivs.iter_mut().zip(flags.iter_mut()).enumerate() {
                    let p = perm[start + i] as usize;
                    if p >= n {
                        *fl = 0;
                        continue;
                    }
                    let (x, y, vx, vy, rho, hit) = new_state(&old, p, d);
                    let bad = check(lim, walls, p, x, y, vx, vy, rho).is_some();
                    *d = Deriv {
                        drho: rho,
                        ax: x,
                        ay: y,
                        ux: vx,
                        uy: vy,
                    };
                    *fl = (hit as u8 * REFLECTED) | (bad as u8 * FAILED);
                }
            },
        );
    }
    let (perm, flags, deriv) = (&b.perm[..total], &b.flags[..total], &b.deriv[..total]);
    let mut first: Option<(usize, usize)> = None;
    for (s, (&p, &fl)) in perm.iter().zip(flags).enumerate() {
        let p = p as usize;
        if fl & FAILED != 0 && first.is_none_or(|(q, _)| p < q) {
            first = Some((p, s));
        }
    }
    if let Some((p, s)) = first {
        let d = &deriv[s];
        if let Some(e) = check(lim, walls, p, d.ax, d.ay, d.ux, d.uy, d.drho) {
            return Err(e);
        }
    }
    // Pass 2: write.
    let mut reflections = 0u64;
    for s in 0..total {
        let p = b.perm[s] as usize;
        if p >= n {
            continue;
        }
        reflections += (b.flags[s] & REFLECTED) as u64;
        keep(b, p);
        let d = b.deriv[s];
        let f = &mut b.fluid;
        f.x[p] = d.ax;
        f.y[p] = d.ay;
        f.vx[p] = d.ux;
        f.vy[p] = d.uy;
        f.rho[p] = d.drho;
    }
    Ok(reflections)
}

/// The read-only neighbourhood over the sorted buffers.
#[allow(clippy::too_many_arguments)]
fn view<'s, R: Real>(
    sorted: &'s crate::particles::Fields<'_, R>,
    tag: &'s [u8],
    perm: &'s [u32],
    cell_of: &'s [u32],
    cell_start: &'s [u32],
    region: &'s [u8],
    n_fluid: usize,
    dummy_start: usize,
    scene: &Scene<R>,
) -> Neighbourhood<'s, R> {
    Neighbourhood {
        x: &*sorted.x,
        y: &*sorted.y,
        vx: &*sorted.vx,
        vy: &*sorted.vy,
        rho: &*sorted.rho,
        p: &*sorted.p,
        m: &*sorted.m,
        tag,
        perm,
        cell_of,
        cell_start,
        region,
        n_fluid,
        dummy_start,
        geo: scene.grid,
        kernel: scene.kernel,
    }
}

/// Appends boundary points, counting past the capacity so the error can say how many were
/// needed.
struct BoundaryWriter<'w, 'a, R> {
    bnd: &'w mut crate::particles::Fields<'a, R>,
    tag: &'w mut [u8],
    source: &'w mut [u32],
    k: usize,
    overflow: bool,
}

impl<R: Real> BoundaryWriter<'_, '_, R> {
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn push(&mut self, x: R, y: R, vx: R, vy: R, m: R, tag: u8, source: u32) {
        let k = self.k;
        if k < self.bnd.x.len() {
            self.bnd.x[k] = x;
            self.bnd.y[k] = y;
            self.bnd.vx[k] = vx;
            self.bnd.vy[k] = vy;
            self.bnd.m[k] = m;
            self.tag[k] = tag;
            self.source[k] = source;
        } else {
            self.overflow = true;
        }
        self.k += 1;
    }
}
