//! Step 2: each fluid particle's region, its ghosts, the dummies, and their sort onto the
//! boundary cell table.

use super::Simulation;
use crate::boundary::{Ghost, Walls};
use crate::error::{Buffer, Error};
use crate::forces::Points;
use crate::grid;
use crate::parallel::Executor;
use crate::real::Real;
use crate::scene::WallMethod;

impl<'a, R: Real> Simulation<'a, R> {
    /// Step 2: regions (SPEC 2.2) and ghost geometry (SPEC 2.1) for every fluid particle, the
    /// dummies, and their sort onto the boundary cell table with the gathered fields.
    pub(super) fn boundary_points<E: Executor>(
        &mut self,
        exec: &E,
        walls: &Walls<R>,
    ) -> Result<(), Error> {
        let mirror_walls = self.scene.walls == WallMethod::Ghost;
        let edge = self.scene.edge;
        let n = self.n;
        let b = &mut self.buf;
        // Pass 1, in parallel chunks: each particle's region and how many ghosts it has (in
        // the sort index, free between sorts). Most particles are far from every wall.
        {
            let f = &b.fluid;
            exec.for_each_chunk_pair(
                &mut b.region[..n],
                &mut b.perm[..n],
                &|start, reg, count| {
                    for (i, (r, c)) in reg.iter_mut().zip(count.iter_mut()).enumerate() {
                        let s = start + i;
                        if !mirror_walls {
                            *r = crate::boundary::region::NONE;
                            *c = 0;
                            continue;
                        }
                        let (x, y) = (f.x[s], f.y[s]);
                        *r = walls.region(x, y);
                        let mut k = 0u32;
                        walls.ghosts_with(x, y, f.vx[s], f.vy[s], *r, edge, |_| k += 1);
                        *c = k;
                    }
                },
            );
        }
        // Pass 2, in particle order: the ghosts of the particles that have some.
        let mass = self.scene.mass();
        let mut out = BoundaryWriter {
            raw: &mut b.raw,
            k: 0,
            overflow: false,
        };
        for i in 0..n {
            if b.perm[i] == 0 {
                continue;
            }
            let (x, y) = (b.fluid.x[i], b.fluid.y[i]);
            let (vx, vy, reg) = (b.fluid.vx[i], b.fluid.vy[i], b.region[i]);
            walls.ghosts_with(x, y, vx, vy, reg, edge, |g| out.push(g, i as u32, mass));
        }
        let n_ghost = out.k;
        crate::dummies::dummies(walls, &self.scene.dummies, |x, y, vx, vy| {
            out.push(Ghost::whole(x, y, vx, vy, 0), u32::MAX, mass)
        });
        let (k, cap) = (out.k, out.raw.x.len());
        if out.overflow {
            return Err(Error::Capacity {
                buffer: Buffer::Boundary,
                needed: k,
                capacity: cap,
            });
        }
        self.n_ghost = n_ghost;
        self.n_bnd = k;
        let nb = k;
        let raw = &b.raw;
        if let Err(p) = grid::build(
            &self.scene.grid,
            nb,
            |p| (raw.x[p], raw.y[p]),
            b.bnd_cell_of,
            b.bnd_cell_start,
            b.bnd_perm,
        ) {
            let src = raw.source[p];
            return Err(Error::LeftDomain {
                step: self.step,
                time: self.t.to_f64(),
                particle: b
                    .id
                    .get(src as usize)
                    .map_or(src as usize, |&id| id as usize),
                x: raw.x[p].to_f64(),
                y: raw.y[p].to_f64(),
            });
        }
        // Sorted copies: gathers (each sorted slot reads its own point), in parallel chunks.
        let (perm, g) = (&b.bnd_perm[..nb], &mut b.bnd);
        let out = (
            (&mut g.x[..nb], &mut g.y[..nb]),
            (
                (&mut g.vx[..nb], &mut g.vy[..nb]),
                (&mut b.bnd_tag[..nb], &mut b.bnd_source[..nb]),
            ),
        );
        exec.for_each_split(out, &|start, ((x, y), ((vx, vy), (tag, source)))| {
            for (i, &p) in perm[start..start + x.len()].iter().enumerate() {
                let p = p as usize;
                x[i] = raw.x[p];
                y[i] = raw.y[p];
                vx[i] = raw.vx[p];
                vy[i] = raw.vy[p];
                tag[i] = raw.tag[p];
                source[i] = raw.source[p];
            }
        });
        let nw = b.bnd_m.len().min(nb);
        exec.for_each_chunk(&mut b.bnd_m[..nw], &|start, m| {
            for (m, &p) in m.iter_mut().zip(&perm[start..]) {
                *m = raw.m[p as usize];
            }
        });
        Ok(())
    }
}

/// The first `nb` sorted boundary points (with their masses, if they carry any) and their tags.
pub(super) fn boundary_points<'s, R>(
    bnd: &'s crate::particles::Fields<'_, R>,
    m: &'s [R],
    tag: &'s [u8],
    nb: usize,
) -> (Points<'s, R>, &'s [u8]) {
    (
        Points::of(bnd, nb).with_masses(&m[..m.len().min(nb)]),
        &tag[..nb],
    )
}

/// Appends raw boundary points, counting past the capacity so the error can say how many
/// were needed.
pub(super) struct BoundaryWriter<'w, 'a, R> {
    raw: &'w mut crate::particles::RawBoundary<'a, R>,
    k: usize,
    overflow: bool,
}

impl<R: Real> BoundaryWriter<'_, '_, R> {
    /// Appends `g` made from fluid slot `source` (`u32::MAX` for a dummy), its mass its share
    /// of the particles' mass `m`.
    #[inline]
    pub(super) fn push(&mut self, g: Ghost<R>, source: u32, m: R) {
        let k = self.k;
        if let Some(slot) = self.raw.m.get_mut(k) {
            *slot = m * g.w;
        }
        if k < self.raw.x.len() {
            self.raw.x[k] = g.x;
            self.raw.y[k] = g.y;
            self.raw.vx[k] = g.vx;
            self.raw.vy[k] = g.vy;
            self.raw.tag[k] = g.tag;
            self.raw.source[k] = source;
        } else {
            self.overflow = true;
        }
        self.k += 1;
    }
}
