//! Step 4: the density filter (Shepard's, or the moving least squares one).

use super::Simulation;
use crate::filter::mls_density;
use crate::parallel::Executor;
use crate::particles::Deriv;
use crate::real::Real;
use crate::scene::DensityFilter;

impl<'a, R: Real> Simulation<'a, R> {
    /// Step 4: the density filter (Shepard's, SPEC 1.5, or MLS, [`crate::filter`]); the
    /// filtered densities replace the fluid's (the unfiltered ones are kept in case the step
    /// fails).
    pub(super) fn shepard<E: Executor>(&mut self, exec: &E) {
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
}

/// Where the Shepard filter keeps the unfiltered density: with Verlet (whose filtered steps
/// are Euler steps) the previous step's density, dead during such a step; else its own array.
pub(super) fn unfiltered<'b, R>(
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
