//! Step 8: the update (Euler, Verlet, or the symplectic predictor and corrector), each new
//! state checked before it is written.

use super::Simulation;
use crate::boundary::Walls;
use crate::error::{Error, Quantity};
use crate::parallel::Executor;
use crate::particles::{Buffers, Deriv};
use crate::real::Real;
use crate::scene::Integrator;

impl<'a, R: Real> Simulation<'a, R> {
    /// Moves the fluid to its new state at `t_new` (`update_fluid`, with the limits of this
    /// scene); returns the wall reflections.
    pub(super) fn update<E: Executor>(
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
    pub(super) fn integrate<E: Executor>(
        &mut self,
        exec: &E,
        dt: R,
        filtered: bool,
    ) -> Result<(), Error> {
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
    pub(super) fn symplectic<E: Executor>(&mut self, exec: &E, dt: R) -> Result<(), Error> {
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
    pub(super) fn predict<E: Executor>(&mut self, exec: &E, half: R) -> Result<u64, Error> {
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
    pub(super) fn rates_at<E: Executor>(&mut self, exec: &E, t_half: R) -> Result<(), Error> {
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
    pub(super) fn correct<E: Executor>(&mut self, exec: &E, dt: R) -> Result<u64, Error> {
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
    pub(super) fn restore_start(&mut self) {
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
}

/// What a new particle state must respect: finite, density within bounds, inside the tank
/// and above the floor. `step` and `time` go into the error.
pub(super) struct Limits<R> {
    rho_min: R,
    rho_max: R,
    length: R,
    height: R,
    step: u64,
    time: f64,
}

/// A particle's new state: x, y, vx, vy, rho, and whether the wall safety net reflected it.
pub(super) type NewState<R> = (R, R, R, R, R, bool);

/// What an integrator's `new_state` reads of one particle: its state at the start of the
/// update and what the integrator kept (zero where it keeps nothing).
pub(super) struct Old<R> {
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
    pub(super) fn at(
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
pub(super) enum Keep {
    /// Nothing (Euler, the symplectic corrector).
    Nothing,
    /// Velocity and density: Verlet's previous step.
    Previous,
    /// Position, velocity and density: the symplectic step's start.
    Start,
}

/// Flag bits of the update, per slot in `Buffers::perm` (the sort index, free between sorts).
pub(super) const REFLECTED: u32 = 1;
pub(super) const FAILED: u32 = 2;

/// The error for particle `p` whose new state is `(x, y, vx, vy, rho)`, if it breaks `lim`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn check<R: Real>(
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
pub(super) fn update_fluid<R: Real, E: Executor>(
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
