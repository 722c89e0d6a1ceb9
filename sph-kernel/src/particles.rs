//! Struct-of-arrays particle storage over caller-provided buffers.
//!
//! The kernel never allocates. A caller hands it four flat buffers (reals, u32s, u8s and
//! per-point derivatives) whose sizes [`Sizes`] computes from the scene; [`Buffers::split`]
//! carves them into named arrays. The host passes heap vectors of any size; an embedded program
//! can use [`Storage`], whose capacity is a const generic. Never build a large [`Storage`] on
//! the stack (a 250,000-particle store overflows a 2 MiB thread stack): put it in a `static`,
//! or allocate it zeroed on the heap.
//!
//! Layout: the fluid particles are stored **in cell order** (sorted by the neighbour-grid cell
//! of their position, ties by their previous slot), re-sorted at the end of every step, so the
//! pair loop reads its neighbours from contiguous runs of the fluid arrays themselves (no
//! sorted copies, no index indirection). Each particle carries its number (`id`, its index in
//! the initial lattice) so output and errors can name it. Boundary points (ghosts, dummies)
//! are generated each step into raw arrays and gathered into cell order on a grid of their
//! own. Every fluid particle has the scene's mass, so none is stored; boundary points carry a
//! mass (raw and sorted) only in a scene with a mirrored ramp, whose ghosts under the ramp's
//! top carry a share of their particle's ([`crate::boundary::Ghost::w`]).
//!
//! Per fluid particle this is 6 reals of state and pressure, the rates (3 reals) and a free
//! pair (2 reals: the XSPH sums with XSPH, else two spare arrays), what the integrator keeps
//! (3 reals for Verlet, 5 for symplectic, none for Euler), the unfiltered density when the
//! Shepard filter is on with Euler or symplectic, the id and a sort index (2 u32) and the
//! region byte: 121 bytes for the dam break with Verlet and Shepard in f64. Several arrays
//! hold something else while they are dead:
//! - The rates and the free pair are dead from the update to the next pair loop: the update
//!   computes each new state into them (velocity and density over the slot's rates, the
//!   positions into the pair), then they trade places with the state's arrays, so a failed
//!   step leaves the state untouched without computing it twice; the sort gathers each array
//!   into the pair's first, which then takes its place.
//! - With Verlet a filtered step is an Euler step (SPEC 1.6), so the previous step's density
//!   is dead during it: the Shepard filter keeps the unfiltered density there (8 bytes).
//! - The sort index is dead between sorts: it holds each particle's ghost count and the
//!   update's flags (1 byte).
//!
//! The fluid's pressure is stored although it is a function of the density: computed per
//! candidate in the pair loop instead (8 bytes less) the loop ran 5-10 % slower (README,
//! "Performance").

use crate::arith::Arith;
use crate::error::{Buffer, Error};

/// Real-valued fields per fluid particle always present (x, y, vx, vy, rho, p).
pub const REAL_FIELDS_FLUID: usize = 6;
/// Real-valued fields per boundary point: raw (x, y, vx, vy) and sorted (x, y, vx, vy, rho, p).
pub const REAL_FIELDS_POINT: usize = 10;

/// Rates of one fluid particle from the pair loop, in the fluid's (cell) order. `repr(C)`:
/// the vector paths add a register's lanes to `drho` and `ax` as one pair ([`crate::simd`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Deriv<R> {
    /// d rho / dt \[kg/m^3/s\] (SPEC 1.2); the Shepard pass stores the filtered density here.
    pub drho: R,
    /// du/dt \[m/s^2\] (SPEC 1.3).
    pub ax: R,
    /// dv/dt \[m/s^2\].
    pub ay: R,
}

impl<R: Arith> Deriv<R> {
    /// All zero.
    pub const ZERO: Self = Deriv {
        drho: R::ZERO,
        ax: R::ZERO,
        ay: R::ZERO,
    };
}

/// The fields shared by the fluid and the sorted boundary points.
pub struct Fields<'a, R> {
    /// Position x \[m\].
    pub x: &'a mut [R],
    /// Position y \[m\].
    pub y: &'a mut [R],
    /// Velocity x \[m/s\].
    pub vx: &'a mut [R],
    /// Velocity y \[m/s\].
    pub vy: &'a mut [R],
    /// Density \[kg/m^3\].
    pub rho: &'a mut [R],
    /// Pressure \[Pa\].
    pub p: &'a mut [R],
}

/// What the integrator keeps of the fluid between or within steps: the previous step's
/// velocity and density (Verlet, SPEC 1.6), or the state at the start of the step while the
/// fluid arrays hold the predicted half step (symplectic: the corrector starts from it and a
/// failed step puts it back). Arrays a scheme does not use are empty ([`Sizes`]).
pub struct Saved<'a, R> {
    /// Position x \[m\] at t (symplectic only).
    pub x: &'a mut [R],
    /// Position y \[m\] at t (symplectic only).
    pub y: &'a mut [R],
    /// Velocity x \[m/s\]: at step n-1 (Verlet) or at t (symplectic).
    pub vx: &'a mut [R],
    /// Velocity y \[m/s\].
    pub vy: &'a mut [R],
    /// Density \[kg/m^3\].
    pub rho: &'a mut [R],
}

/// Boundary points as generated (ghosts in fluid order, then dummies), before their sort.
pub struct RawBoundary<'a, R> {
    /// Position x \[m\].
    pub x: &'a mut [R],
    /// Position y \[m\].
    pub y: &'a mut [R],
    /// Velocity x \[m/s\].
    pub vx: &'a mut [R],
    /// Velocity y \[m/s\].
    pub vy: &'a mut [R],
    /// Visibility tag: 0 = seen by all, k = seen by region k only.
    pub tag: &'a mut [u8],
    /// Fluid slot a ghost mirrors (`u32::MAX` for a dummy).
    pub source: &'a mut [u32],
    /// Mass \[kg/m\] (empty unless the scene has images of less than a particle's mass).
    pub m: &'a mut [R],
}

/// All buffers of a simulation, carved from four flat slices.
pub struct Buffers<'a, R> {
    /// Fluid particles in cell order (see the module docs).
    pub fluid: Fields<'a, R>,
    /// Number of the particle in each fluid slot.
    pub id: &'a mut [u32],
    /// What the integrator keeps.
    pub saved: Saved<'a, R>,
    /// The density before the Shepard filter of the current step, restored if the step fails
    /// (empty without the filter, and with Verlet, which keeps it in `saved.rho`).
    pub rho_unfiltered: &'a mut [R],
    /// Region of each fluid particle near the plate's edge (SPEC 2.2); 0 elsewhere.
    pub region: &'a mut [u8],
    /// Rates of the fluid (and scratch of the Shepard filter; the update's new velocity and
    /// density).
    pub deriv: &'a mut [Deriv<R>],
    /// XSPH correction sums \[m/s\] (SPEC 1.6, without eps), x and y (empty without XSPH).
    pub xsph_x: &'a mut [R],
    /// XSPH correction sums, y.
    pub xsph_y: &'a mut [R],
    /// Two spare per-particle arrays without XSPH (empty with it, the XSPH sums serve): with
    /// them the free pair, free from the time step to the next pair loop. The update writes
    /// the new positions there, then they trade places with the state's; the sort gathers
    /// into them.
    pub spare_x: &'a mut [R],
    /// The second spare array.
    pub spare_y: &'a mut [R],
    /// Fluid sort: new slot -> old slot. Free between sorts, it is the per-slot scratch of
    /// the step: each particle's ghost count, then the update's flags (reflected, failed).
    pub perm: &'a mut [u32],
    /// Start of each cell's fluid run (length cells + 1).
    pub cell_start: &'a mut [u32],
    /// Boundary points as generated.
    pub raw: RawBoundary<'a, R>,
    /// Boundary points in cell order.
    pub bnd: Fields<'a, R>,
    /// Tag of each sorted boundary point.
    pub bnd_tag: &'a mut [u8],
    /// Mass of each sorted boundary point \[kg/m\] (empty as `raw.m`).
    pub bnd_m: &'a mut [R],
    /// Source fluid slot of each sorted boundary point (`u32::MAX` for a dummy).
    pub bnd_source: &'a mut [u32],
    /// Boundary sort: sorted index -> raw index.
    pub bnd_perm: &'a mut [u32],
    /// Cell of each raw boundary point.
    pub bnd_cell_of: &'a mut [u32],
    /// Start of each cell's boundary run (length cells + 1).
    pub bnd_cell_start: &'a mut [u32],
}

fn take<'a, T>(buf: &mut &'a mut [T], n: usize) -> &'a mut [T] {
    let (head, tail) = core::mem::take(buf).split_at_mut(n);
    *buf = tail;
    head
}

fn fields<'a, R>(buf: &mut &'a mut [R], n: usize) -> Fields<'a, R> {
    Fields {
        x: take(buf, n),
        y: take(buf, n),
        vx: take(buf, n),
        vy: take(buf, n),
        rho: take(buf, n),
        p: take(buf, n),
    }
}

fn need(buffer: Buffer, needed: usize, capacity: usize) -> Result<(), Error> {
    if capacity < needed {
        Err(Error::Capacity {
            buffer,
            needed,
            capacity,
        })
    } else {
        Ok(())
    }
}

impl<'a, R: Arith> Buffers<'a, R> {
    /// Carves the buffers for `sizes` out of the four slices (longer slices are fine).
    pub fn split(
        reals: &'a mut [R],
        u32s: &'a mut [u32],
        u8s: &'a mut [u8],
        deriv: &'a mut [Deriv<R>],
        sizes: Sizes,
    ) -> Result<Self, Error> {
        need(Buffer::Fluid, sizes.reals(), reals.len())?;
        need(Buffer::Sorted, sizes.u32s(), u32s.len())?;
        need(Buffer::Boundary, sizes.u8s(), u8s.len())?;
        need(Buffer::Sorted, sizes.derivs(), deriv.len())?;
        let (nf, nb) = (sizes.fluid, sizes.boundary);
        let (sp, sv) = (sizes.saved_positions, sizes.saved_velocities);
        let mut r = reals;
        let mut u = u32s;
        let mut b = u8s;
        Ok(Buffers {
            fluid: fields(&mut r, nf),
            id: take(&mut u, nf),
            saved: Saved {
                x: take(&mut r, sp),
                y: take(&mut r, sp),
                vx: take(&mut r, sv),
                vy: take(&mut r, sv),
                rho: take(&mut r, sv),
            },
            rho_unfiltered: take(&mut r, sizes.unfiltered),
            region: take(&mut b, nf),
            deriv: &mut deriv[..nf],
            xsph_x: take(&mut r, sizes.xsph),
            xsph_y: take(&mut r, sizes.xsph),
            spare_x: take(&mut r, sizes.spare),
            spare_y: take(&mut r, sizes.spare),
            perm: take(&mut u, nf),
            cell_start: take(&mut u, sizes.cells + 1),
            raw: RawBoundary {
                x: take(&mut r, nb),
                y: take(&mut r, nb),
                vx: take(&mut r, nb),
                vy: take(&mut r, nb),
                tag: take(&mut b, nb),
                source: take(&mut u, nb),
                m: take(&mut r, sizes.weighted),
            },
            bnd: fields(&mut r, nb),
            bnd_tag: take(&mut b, nb),
            bnd_m: take(&mut r, sizes.weighted),
            bnd_source: take(&mut u, nb),
            bnd_perm: take(&mut u, nb),
            bnd_cell_of: take(&mut u, nb),
            bnd_cell_start: take(&mut u, sizes.cells + 1),
        })
    }
}

/// Owned storage with const-generic capacity, for programs without an allocator.
///
/// The four capacities are entry counts of the flat buffers; compute them from the scene with
/// [`Sizes::reals`], [`Sizes::u32s`], [`Sizes::u8s`] and [`Sizes::derivs`] (all `const fn`).
pub struct Storage<R, const NR: usize, const NU: usize, const NB: usize, const ND: usize> {
    reals: [R; NR],
    u32s: [u32; NU],
    u8s: [u8; NB],
    deriv: [Deriv<R>; ND],
}

impl<R: Arith, const NR: usize, const NU: usize, const NB: usize, const ND: usize>
    Storage<R, NR, NU, NB, ND>
{
    /// Zeroed storage (a `const fn`, so it can initialise a `static`).
    pub const fn new() -> Self {
        Storage {
            reals: [R::ZERO; NR],
            u32s: [0; NU],
            u8s: [0; NB],
            deriv: [Deriv::ZERO; ND],
        }
    }

    /// The buffers for a scene of these sizes, or a capacity error.
    pub fn buffers(&mut self, sizes: Sizes) -> Result<Buffers<'_, R>, Error> {
        Buffers::split(
            &mut self.reals,
            &mut self.u32s,
            &mut self.u8s,
            &mut self.deriv,
            sizes,
        )
    }
}

impl<R: Arith, const NR: usize, const NU: usize, const NB: usize, const ND: usize> Default
    for Storage<R, NR, NU, NB, ND>
{
    fn default() -> Self {
        Self::new()
    }
}

/// Buffer sizes a scene needs (see [`Buffers`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// Fluid particles.
    pub fluid: usize,
    /// Boundary points (ghosts and dummies) at most.
    pub boundary: usize,
    /// Cells of the neighbour grid.
    pub cells: usize,
    /// Fluid particles whose step-start position is kept ([`Saved`]): the
    /// fluid count with the symplectic integrator, else 0.
    pub saved_positions: usize,
    /// Fluid particles whose velocity and density are kept: the fluid count with Verlet
    /// (the previous step) and symplectic (the step's start), 0 with Euler.
    pub saved_velocities: usize,
    /// Fluid particles whose unfiltered density is kept apart: the fluid count with the
    /// Shepard filter on and the Euler or symplectic integrator, else 0 (Verlet keeps it in
    /// its previous step's density, see this module).
    pub unfiltered: usize,
    /// Fluid particles with XSPH sums: the fluid count with XSPH on, else 0.
    pub xsph: usize,
    /// Fluid particles with two spare reals, where the update puts the new positions (and
    /// the sort gathers): the fluid count without XSPH, else 0 (the XSPH sums serve).
    pub spare: usize,
    /// Boundary points with a mass of their own: the boundary count with a mirrored ramp
    /// (whose convex top shares its solid between two walls' images, weighted), else 0.
    pub weighted: usize,
}

impl Sizes {
    /// All points (fluid and boundary).
    pub const fn points(&self) -> usize {
        self.fluid + self.boundary
    }
    /// Entries of the real-number buffer.
    pub const fn reals(&self) -> usize {
        REAL_FIELDS_FLUID * self.fluid
            + 2 * self.saved_positions
            + 3 * self.saved_velocities
            + self.unfiltered
            + 2 * self.xsph
            + 2 * self.spare
            + REAL_FIELDS_POINT * self.boundary
            + 2 * self.weighted
    }
    /// Entries of the u32 buffer (fluid id and sort index, two cell-start tables, boundary
    /// sources raw and sorted, sort index and cells).
    pub const fn u32s(&self) -> usize {
        2 * self.fluid + 4 * self.boundary + 2 * (self.cells + 1)
    }
    /// Entries of the u8 buffer (fluid region, boundary tags raw and sorted).
    pub const fn u8s(&self) -> usize {
        self.fluid + 2 * self.boundary
    }
    /// Entries of the derivative buffer.
    pub const fn derivs(&self) -> usize {
        self.fluid
    }
}
