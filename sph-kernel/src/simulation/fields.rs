//! Step 5: the equation of state for the fluid, and the fields of the ghosts and dummies.

use super::{view, Simulation};
use crate::forces::Points;
use crate::parallel::Executor;
use crate::real::Real;

impl<'a, R: Real> Simulation<'a, R> {
    /// Step 5: P of every fluid particle, rho and P of every ghost (with the hydrostatic
    /// correction below the bed and the plate).
    pub(super) fn fill_pressures<E: Executor>(&mut self, exec: &E) {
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

    /// Dummy particles' pressure from the fluid around them (SPEC 2.3); their density from
    /// the pressure.
    pub(super) fn dummy_fields<E: Executor>(&mut self, exec: &E) {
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
}
