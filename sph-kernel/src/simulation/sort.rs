//! Step 9: the fluid sorted into the cell order of its positions.

use super::Simulation;
use crate::error::Error;
use crate::grid;
use crate::parallel::Executor;
use crate::real::Real;

impl<'a, R: Real> Simulation<'a, R> {
    /// Step 9 (and 8a): the fluid into the cell order of its positions, ties by particle
    /// number. The order is a function of the positions alone (not of the previous order), so
    /// putting a state back and sorting it again gives its slots back exactly. A stable
    /// counting sort by cell, then each cell's short run ordered by particle number
    /// (insertion sort: the runs are nearly in order), give the permutation (`buf.perm`: new
    /// slot -> old slot). Every per-particle array that lives across the phases of a step is
    /// gathered in parallel into a free array of its length, which then takes its place (the
    /// first of the free pair: the XSPH sums, or the spare arrays without XSPH).
    pub(super) fn sort_fluid<E: Executor>(&mut self, exec: &E) -> Result<(), Error> {
        let n = self.n;
        let b = &mut self.buf;
        let geo = self.scene.grid;
        // Each particle's cell, in parallel chunks (u32::MAX: outside the grid).
        {
            let (x, y) = (&*b.fluid.x, &*b.fluid.y);
            exec.for_each_chunk(&mut b.perm[..n], &|start, out| {
                for (i, c) in out.iter_mut().enumerate() {
                    *c = geo.cell(x[start + i], y[start + i]).unwrap_or(u32::MAX);
                }
            });
        }
        if let Some(s) = b.perm[..n].iter().position(|&c| c == u32::MAX) {
            return Err(Error::LeftDomain {
                step: self.step,
                time: self.t.to_f64(),
                particle: b.id[s] as usize,
                x: b.fluid.x[s].to_f64(),
                y: b.fluid.y[s].to_f64(),
            });
        }
        grid::sort_cells_in_place(geo.cells(), &mut b.perm[..n], b.cell_start);
        let (perm, id, starts) = (&mut b.perm[..n], &*b.id, &*b.cell_start);
        for c in 0..self.scene.grid.cells() {
            let run = &mut perm[starts[c] as usize..starts[c + 1] as usize];
            for k in 1..run.len() {
                let p = run[k];
                let mut j = k;
                while j > 0 && id[run[j - 1] as usize] > id[p as usize] {
                    run[j] = run[j - 1];
                    j -= 1;
                }
                run[j] = p;
            }
        }
        let perm = &*perm;
        let (f, sv) = (&mut b.fluid, &mut b.saved);
        let kept = [
            &mut f.x,
            &mut f.y,
            &mut f.vx,
            &mut f.vy,
            &mut f.rho,
            &mut f.p,
            &mut sv.vx,
            &mut sv.vy,
            &mut sv.rho,
            &mut sv.x,
            &mut sv.y,
        ];
        // The free pair (the XSPH sums or the spare arrays) is free until the next pair loop:
        // each array is gathered into it, and then takes its place (one pass, no copy back).
        let free = if b.xsph_x.is_empty() {
            &mut b.spare_x
        } else {
            &mut b.xsph_x
        };
        for a in kept {
            if !a.is_empty() {
                permute_into(exec, perm, a, free);
                core::mem::swap(a, free);
            }
        }
        // The particle numbers last, through the sort index itself (no longer needed), which
        // then takes their place.
        {
            let id = &*b.id;
            exec.for_each_chunk(&mut b.perm[..n], &|_, chunk| {
                for p in chunk.iter_mut() {
                    *p = id[*p as usize];
                }
            });
        }
        if b.perm.len() == b.id.len() {
            core::mem::swap(&mut b.perm, &mut b.id);
        } else {
            b.id[..n].copy_from_slice(&b.perm[..n]);
        }
        self.sorted = true;
        Ok(())
    }
}

/// `to[s] = from[perm[s]]` for every slot `s` of `perm`, in parallel chunks.
pub(super) fn permute_into<R: Real, E: Executor>(exec: &E, perm: &[u32], from: &[R], to: &mut [R]) {
    let n = perm.len();
    exec.for_each_chunk(&mut to[..n], &|start, out| {
        for (o, &p) in out.iter_mut().zip(&perm[start..]) {
            *o = from[p as usize];
        }
    });
}
