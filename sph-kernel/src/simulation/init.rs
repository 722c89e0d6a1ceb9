//! Building the initial state: the lattice, its hydrostatic density, the buffers checked.

use super::Simulation;
use crate::eos::Tait;
use crate::error::{Buffer, Error};
use crate::particles::Buffers;
use crate::real::Real;
use crate::scene::Scene;
use crate::simd::VectorPath;

impl<'a, R: Real> Simulation<'a, R> {
    /// Builds the initial state: a lattice of particles at spacing dx with the hydrostatic
    /// density of SPEC 1.4, at rest, over the buffers.
    pub fn new(scene: Scene<R>, buf: Buffers<'a, R>) -> Result<Self, Error> {
        let ib = scene.init;
        let need = scene.sizes.fluid;
        if buf.fluid.x.len() < need {
            return Err(Error::Capacity {
                buffer: Buffer::Fluid,
                needed: need,
                capacity: buf.fluid.x.len(),
            });
        }
        // The update and the sort trade the state's arrays with the free pair and the kept
        // ones: each must hold the fluid.
        let free = if buf.xsph_x.is_empty() {
            buf.spare_x.len().min(buf.spare_y.len())
        } else {
            buf.xsph_x.len().min(buf.xsph_y.len())
        };
        let f = &buf.fluid;
        let sv = &buf.saved;
        let mut held = [
            f.x.len(),
            f.y.len(),
            f.vx.len(),
            f.vy.len(),
            f.rho.len(),
            f.p.len(),
        ]
        .into_iter()
        .chain([free, buf.perm.len(), buf.id.len(), buf.deriv.len()])
        .chain(
            [sv.vx.len(), sv.vy.len(), sv.rho.len()]
                .into_iter()
                .filter(|_| scene.sizes.saved_velocities > 0),
        )
        .chain(
            [sv.x.len(), sv.y.len()]
                .into_iter()
                .filter(|_| scene.sizes.saved_positions > 0),
        );
        if let Some(short) = held.find(|&len| len < need) {
            return Err(Error::Capacity {
                buffer: Buffer::Fluid,
                needed: need,
                capacity: short,
            });
        }
        // Where the Shepard filter keeps the unfiltered density (`unfiltered`).
        let verlet = scene.integrator.is_verlet();
        let kept = if verlet {
            buf.saved.rho.len()
        } else {
            buf.rho_unfiltered.len()
        };
        if scene.shepard_period.is_some() && kept < need {
            return Err(Error::Capacity {
                buffer: Buffer::Fluid,
                needed: need,
                capacity: kept,
            });
        }
        let (nx, ny) = crate::scene::lattice_counts(ib.x1 - ib.x0, ib.depth, ib.dx);
        let (sx, sy) = ((ib.x1 - ib.x0) / nx as f64, ib.depth / ny as f64);
        let mut sim = Simulation {
            scene,
            buf,
            n: 0,
            n_ghost: 0,
            n_bnd: 0,
            t: R::ZERO,
            step: 0,
            next_sample: 0,
            sample: None,
            reflections: 0,
            sorted: false,
            filtered_now: false,
            vector_path: VectorPath::best(),
            plate_drive: None,
        };
        let mut n = 0;
        for j in 0..ny {
            let y_row = (j as f64 + 0.5) * sy;
            for i in 0..nx {
                let x = ib.x0 + (i as f64 + 0.5) * sx;
                if x >= ib.plate_x0 && x < ib.plate_x1 && y_row < ib.plate_top0 {
                    continue;
                }
                let y = match ib.ramp {
                    // Over the mirrored ramp and its rounded foot: the column stretched between
                    // the floor and the surface, the nearest whole number of spacings, the lowest
                    // particle half a spacing above the floor. Its image across the slope then
                    // stands a spacing below it, as on the bed; the lattice cut at the slope left
                    // 0.5-1.5 spacings there, and the water above settled into the gaps.
                    Some(r) if r.foot > 0.0 && x >= r.x0 && x <= r.end() => {
                        let floor = r.floor(x).unwrap_or(0.0);
                        let column = ib.depth - floor;
                        let m = libm::round(column / sy).max(1.0);
                        if j as f64 >= m {
                            continue;
                        }
                        floor + (j as f64 + 0.5) * (column / m)
                    }
                    // Inside the ramp, or closer than dx/2 to its slope (cos = n_y).
                    Some(r) => match r.surface(x) {
                        Some(h) if (y_row - h) * r.normal().1 < 0.5 * ib.dx => continue,
                        _ => y_row,
                    },
                    None => y_row,
                };
                place_at_rest(&mut sim.buf, &ib, n, x, y);
                n += 1;
            }
        }
        // A plate that starts below the bed: its pit full of water, the lattice's columns over
        // the plate continued down, stretched to the pit's depth (the lowest particle half a
        // spacing above the floor).
        let pit = crate::scene::pit_rows(ib.plate_top0, sy);
        for j in 0..pit {
            let y = ib.plate_top0 + (j as f64 + 0.5) * (-ib.plate_top0 / pit as f64);
            for i in 0..nx {
                let x = ib.x0 + (i as f64 + 0.5) * sx;
                if !crate::scene::over_plate_start(x, ib.plate_x0, ib.plate_x1) {
                    continue;
                }
                place_at_rest(&mut sim.buf, &ib, n, x, y);
                n += 1;
            }
        }
        sim.n = n;
        let eos = sim.scene.eos;
        let (f, sv) = (&mut sim.buf.fluid, &mut sim.buf.saved);
        for i in 0..n {
            f.p[i] = eos.pressure(f.rho[i]);
        }
        // Whatever the caller's buffers held: the kept velocity and density start as the state.
        if !sv.vx.is_empty() {
            sv.vx[..n].copy_from_slice(&f.vx[..n]);
            sv.vy[..n].copy_from_slice(&f.vy[..n]);
            sv.rho[..n].copy_from_slice(&f.rho[..n]);
        }
        sim.sort_fluid(&crate::parallel::Sequential)?;
        Ok(sim)
    }
}

/// Fluid particle `n` of the starting state at rest at (x, y), numbered `n`, with the
/// hydrostatic density of its depth.
fn place_at_rest<R: Real>(
    buf: &mut Buffers<'_, R>,
    ib: &crate::scene::InitBlock,
    n: usize,
    x: f64,
    y: f64,
) {
    let rho = Tait::<f64>::hydrostatic_density(ib.rho0, ib.c_s, ib.g, ib.depth - y);
    let f = &mut buf.fluid;
    f.x[n] = R::from_f64(x);
    f.y[n] = R::from_f64(y);
    f.vx[n] = R::ZERO;
    f.vy[n] = R::ZERO;
    f.rho[n] = R::from_f64(rho);
    buf.id[n] = n as u32;
}
