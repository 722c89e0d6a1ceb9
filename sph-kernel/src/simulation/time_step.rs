//! Step 7: the time step from the CFL bound.

use super::Simulation;
use crate::error::{Error, Quantity};
use crate::parallel::Executor;
use crate::particles::Deriv;
use crate::real::Real;

impl<'a, R: Real> Simulation<'a, R> {
    /// Step 7: `dt = C min(h/(c_s + |u|max), sqrt(h/|F|max), 0.125 h^2/nu)` (SPEC 1.6).
    /// Max-reductions are exact in any order: one parallel pass gives each chunk's maxima and
    /// whether its rates are finite, then the chunks' are combined.
    pub(super) fn time_step<E: Executor>(&self, exec: &E) -> Result<R, Error> {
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
}
