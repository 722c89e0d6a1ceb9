//! What an embedding program reads (the fluid, the boundary points, the gauges) and drives
//! (single particles, the plate, the vector path).

use super::{FluidView, GaugeSample, Simulation};
use crate::error::{Error, SceneError};
use crate::motion::{PlateSegment, PlateState};
use crate::probe::FluidField;
use crate::real::Real;
use crate::scene::Scene;
use crate::simd::Checked;

impl<'a, R: Real> Simulation<'a, R> {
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
    /// [`crate::simd::VectorPath::best`]). Every path gives the same bits; this changes only the speed.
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
    /// ([`crate::boundary::Walls::contain`]).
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
}
