//! Measuring a state that was set rather than stepped to (a restored checkpoint, a saved
//! snapshot, particles placed with `set_particle`): [`Simulation::prepare`] rebuilds what a step
//! builds before its instruments read the state, without stepping, and
//! [`Simulation::surface_height_at`] is a gauge at any x.

use super::Simulation;
use crate::boundary::Walls;
use crate::error::Error;
use crate::forces::Neighbourhood;
use crate::gauge::{surface_height, SURFACE_DENSITY};
use crate::parallel::Executor;
use crate::real::Real;

impl<R: Real> Simulation<'_, R> {
    /// Rebuilds, for the current state and without stepping, what a step builds before it
    /// measures (steps 0, 1, 2 and 5 of [`Simulation::step`]): the fluid in the cell order of
    /// its positions with its cell table, the plate at the current time, each particle's edge
    /// region, the ghosts and dummies on their cell table, the fluid's pressure from its
    /// density, the ghosts' and dummies' density and pressure. Afterwards
    /// [`Simulation::neighbourhood`], [`Simulation::fluid_field`] (the probes),
    /// [`Simulation::boundary`], [`Simulation::plate_force`] and
    /// [`Simulation::surface_height_at`] read what the next step would read at this state: a
    /// state restored from a checkpoint or rebuilt from a snapshot is measured as the run
    /// measured it. Positions, velocities, densities, the time and the step count are not
    /// changed, and a step after it gives the same bits as a step without it.
    ///
    /// Errors: a particle outside the grid ([`Error::LeftDomain`]), more boundary points than
    /// the buffers hold ([`Error::Capacity`]); the fluid is then left in its storage order.
    pub fn prepare<E: Executor>(&mut self, exec: &E) -> Result<(), Error> {
        if !self.sorted {
            self.sort_fluid(exec)?;
        }
        let walls = self.walls_at(self.t);
        self.boundary_points(exec, &walls)?;
        self.fill_pressures(exec);
        self.dummy_fields(exec);
        Ok(())
    }

    /// The free-surface height \[m\] that a gauge at `x` reads now (SPEC 3.4,
    /// [`crate::gauge`]): the detector of the step's gauges, between the solid under `x` (the
    /// bed, the plate at the current time or the ramp) and the tank's top, every dx/10. Valid
    /// between steps or after [`Simulation::prepare`], when the fluid is in the cell order of
    /// its positions; at the scene's gauge positions it equals the sample the next step takes
    /// ([`Simulation::gauge_sample`]) when one is due.
    pub fn surface_height_at(&self, x: R) -> R {
        self.gauge_height(&self.neighbourhood(), &self.walls_at(self.t), x)
    }

    /// The gauge at `x` over the neighbourhood `nb`, with the walls `walls` (both of the
    /// state at the sample's time).
    pub(super) fn gauge_height(&self, nb: &Neighbourhood<'_, R>, walls: &Walls<R>, x: R) -> R {
        surface_height(
            nb,
            x,
            walls.floor(x),
            self.scene.height,
            self.scene.dx / R::from_u32(10),
            R::from_f64(SURFACE_DENSITY),
        )
    }
}
