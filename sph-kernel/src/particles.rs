//! Struct-of-arrays particle storage over caller-provided buffers.
//!
//! The kernel never allocates. A caller hands it four flat buffers (reals, u32s, u8s and
//! per-point derivatives) whose sizes [`Sizes`] computes from the scene; [`Buffers::split`]
//! carves them into named arrays. The host passes heap vectors of any size; an embedded program
//! can use [`Storage`], whose capacity is a const generic. Never build a large [`Storage`] on
//! the stack (a 250,000-particle store overflows a 2 MiB thread stack): put it in a `static`,
//! or allocate it zeroed on the heap.
//!
//! Layout: fluid particles (the state) in their own arrays, indexed by particle number `i`;
//! boundary points (ghosts, dummies) in arrays of the same fields; then a copy of all points
//! sorted by grid cell (see [`crate::grid`]), which is what the neighbour loops read.

use crate::error::{Buffer, Error};
use crate::real::Real;
use crate::scene::Sizes;

/// Real-valued fields per fluid particle (x, y, vx, vy, rho, p, m, and the previous step's
/// vx, vy, rho for the Verlet integrator, and the density before the Shepard filter).
pub const REAL_FIELDS_FLUID: usize = 11;
/// Real-valued fields per boundary or sorted point (x, y, vx, vy, rho, p, m).
pub const REAL_FIELDS_POINT: usize = 7;
/// Real-valued fields per fluid particle kept by the symplectic integrator while the fluid
/// arrays hold its predicted half step (x, y, vx, vy, rho at the start of the step).
pub const REAL_FIELDS_START: usize = 5;

/// Rates of one fluid particle from the pair loop, stored in sorted order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deriv<R> {
    /// d rho / dt \[kg/m^3/s\] (SPEC 1.2); the Shepard pass stores the filtered density here.
    pub drho: R,
    /// du/dt \[m/s^2\] (SPEC 1.3).
    pub ax: R,
    /// dv/dt \[m/s^2\].
    pub ay: R,
    /// XSPH correction sum, x \[m/s\] (SPEC 1.6, without eps).
    pub ux: R,
    /// XSPH correction sum, y \[m/s\].
    pub uy: R,
}

impl<R: Real> Deriv<R> {
    /// All zero.
    pub const ZERO: Self = Deriv {
        drho: R::ZERO,
        ax: R::ZERO,
        ay: R::ZERO,
        ux: R::ZERO,
        uy: R::ZERO,
    };
}

/// The fields shared by fluid, boundary and sorted arrays.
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
    /// Mass \[kg/m\].
    pub m: &'a mut [R],
}

/// The fluid state one step back, for the Verlet (leapfrog) integrator.
pub struct Prev<'a, R> {
    /// Velocity x \[m/s\] at step n-1.
    pub vx: &'a mut [R],
    /// Velocity y \[m/s\] at step n-1.
    pub vy: &'a mut [R],
    /// Density \[kg/m^3\] at step n-1.
    pub rho: &'a mut [R],
    /// Density before the Shepard filter of the current step, restored if the step fails.
    pub rho_unfiltered: &'a mut [R],
}

/// The fluid state at the start of the step, kept by the symplectic integrator while the
/// fluid arrays hold the predicted state at t + dt/2 (the corrector starts from it, and a
/// failed step puts it back). Empty for the other integrators ([`Sizes::start`]).
pub struct Start<'a, R> {
    /// Position x \[m\] at t.
    pub x: &'a mut [R],
    /// Position y \[m\] at t.
    pub y: &'a mut [R],
    /// Velocity x \[m/s\] at t.
    pub vx: &'a mut [R],
    /// Velocity y \[m/s\] at t.
    pub vy: &'a mut [R],
    /// Density \[kg/m^3\] at t.
    pub rho: &'a mut [R],
}

/// All buffers of a simulation, carved from four flat slices.
pub struct Buffers<'a, R> {
    /// Fluid particles, by particle number.
    pub fluid: Fields<'a, R>,
    /// Previous step's fluid velocity and density (Verlet, SPEC 1.6).
    pub prev: Prev<'a, R>,
    /// The state at the start of the step (symplectic integrator only, else empty).
    pub start: Start<'a, R>,
    /// Region of each fluid particle near the plate's edge (SPEC 2.2); 0 elsewhere.
    pub region: &'a mut [u8],
    /// Boundary points (ghosts, then dummies).
    pub bnd: Fields<'a, R>,
    /// For each boundary point, the fluid particle it mirrors (ghosts).
    pub source: &'a mut [u32],
    /// Visibility tag of each boundary point: 0 = seen by all, k = seen by region k only.
    pub tag: &'a mut [u8],
    /// All points sorted by cell.
    pub sorted: Fields<'a, R>,
    /// Tag of each sorted point (0 for fluid particles).
    pub sorted_tag: &'a mut [u8],
    /// Per sorted point, scratch of the update: bit 0 the wall safety net reflected the
    /// particle, bit 1 its new state failed the check.
    pub flags: &'a mut [u8],
    /// Sorted index -> point index (fluid `i`, or `n_fluid + k` for boundary point `k`).
    pub perm: &'a mut [u32],
    /// Cell of each point (unsorted order).
    pub cell_of: &'a mut [u32],
    /// Start of each cell in sorted order (length cells + 1).
    pub cell_start: &'a mut [u32],
    /// Rates in sorted order.
    pub deriv: &'a mut [Deriv<R>],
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
        m: take(buf, n),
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

impl<'a, R: Real> Buffers<'a, R> {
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
        let (nf, nb, np) = (sizes.fluid, sizes.boundary, sizes.points());
        let mut r = reals;
        let mut u = u32s;
        let mut b = u8s;
        Ok(Buffers {
            fluid: fields(&mut r, nf),
            prev: Prev {
                vx: take(&mut r, nf),
                vy: take(&mut r, nf),
                rho: take(&mut r, nf),
                rho_unfiltered: take(&mut r, nf),
            },
            start: Start {
                x: take(&mut r, sizes.start),
                y: take(&mut r, sizes.start),
                vx: take(&mut r, sizes.start),
                vy: take(&mut r, sizes.start),
                rho: take(&mut r, sizes.start),
            },
            region: take(&mut b, nf),
            bnd: fields(&mut r, nb),
            source: take(&mut u, nb),
            tag: take(&mut b, nb),
            sorted: fields(&mut r, np),
            sorted_tag: take(&mut b, np),
            flags: take(&mut b, np),
            perm: take(&mut u, np),
            cell_of: take(&mut u, np),
            cell_start: take(&mut u, sizes.cells + 1),
            deriv: &mut deriv[..np],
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

impl<R: Real, const NR: usize, const NU: usize, const NB: usize, const ND: usize>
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

impl<R: Real, const NR: usize, const NU: usize, const NB: usize, const ND: usize> Default
    for Storage<R, NR, NU, NB, ND>
{
    fn default() -> Self {
        Self::new()
    }
}
