//! Step 6: the pair loop over the neighbourhood (rates of density, velocity and position).

use super::{boundary_points, Simulation};
use crate::forces::{rates_on, Neighbourhood, Points, Terms};
use crate::parallel::Executor;
use crate::particles::Deriv;
use crate::real::Real;
use crate::scene::Scene;

impl<'a, R: Real> Simulation<'a, R> {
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
    pub(super) fn split_for_loop(
        &mut self,
    ) -> (Neighbourhood<'_, R>, &mut [Deriv<R>], (&mut [R], &mut [R])) {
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

    /// Step 6: the pair loop.
    pub(super) fn pair_loop<E: Executor>(&mut self, exec: &E) {
        let terms = Terms {
            visc: self.scene.viscosity,
            xsph: self.scene.xsph_eps.is_some(),
            diffusion: self.scene.density_diffusion,
        };
        let path = self.vector_path;
        let (nb, out, xs) = self.split_for_loop();
        rates_on(exec, &nb, path, terms, out, xs);
    }
}

/// The neighbourhood of the pair loops: the first `n` fluid slots with their cell table and
/// regions, and the given boundary points (fields and tags) with theirs.
pub(super) fn view<'s, R: Real>(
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
