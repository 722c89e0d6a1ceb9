//! Pressure probes and the pressure force on a wall, from the fluid particles around a point.
//!
//! A probe reads the pressure at a fixed point as a laboratory pressure sensor does: an
//! SPH interpolation of the fluid particles' pressures within 2h of the point, normalised by
//! the kernel's fill (Shepard) and corrected for the hydrostatic difference between each
//! particle and the probe:
//!
//! ```text
//! p(x) = sum_b (P_b + rho_b g (y_b - y)) W(x - x_b) V_b / sum_b W(x - x_b) V_b,   V_b = m / rho_b
//! fill(x) = sum_b W(x - x_b) V_b            (1 in the bulk, about 1/2 on a flat wall)
//! ```
//!
//! `P_b` is the Tait pressure of the particle's current density (SPEC 1.4), not the pressure
//! stored at the start of the last step. The hydrostatic term is that of the dummy pressure
//! (SPEC 2.3; Adami, Hu & Adams 2012, J. Comput. Phys. 231, 7057, eq. 27 with the wall's
//! acceleration left out): inside the fluid its weighted sum vanishes by symmetry, and at a
//! wall, where the kernel is cut and the particles all lie on one side, it moves each
//! particle's pressure to the probe's height, so a hydrostatic field is read exactly even on
//! the bed (a Shepard average alone would read the pressure at the particles' centroid, about
//! 0.4 h above the bed). Units: x, y in m, P in Pa, fill dimensionless.
//!
//! The force per unit width on a straight wall segment is the integral of the probe pressure
//! along it, `F = int max(0, p) ds` \[N/m\], by the midpoint rule; negative readings (above
//! the free surface the hydrostatic correction extrapolates below zero) count as zero, as for
//! the dummy pressure of SPEC 2.3: a wall pushes, it does not pull.
//!
//! [`FluidField::shepard_at`] is the same interpolation of any per-particle value (the
//! velocity, the density), as `sph measure` reads fields at points.
//!
//! The neighbours of a point are those of the 3x3 cell stencil of its cell
//! ([`GridGeometry::stencil`] over the fluid's cell table), visited in cell order, so the
//! reading has the same bits for any thread count. No allocation, no panics: a point outside
//! the grid, or tables shorter than the grid needs, give `None`.

use crate::eos::Tait;
use crate::grid::GridGeometry;
use crate::real::Real;
use crate::wendland::WendlandC2;

/// The fluid as a probe reads it: positions and densities in cell order with the cell table
/// of those positions (as the simulation holds them between steps), and the scene's
/// constants.
#[derive(Clone, Copy)]
pub struct FluidField<'s, R> {
    /// Positions x \[m\], in cell order.
    pub x: &'s [R],
    /// Positions y \[m\], in cell order.
    pub y: &'s [R],
    /// Densities \[kg/m^3\], in cell order.
    pub rho: &'s [R],
    /// Start of each cell's run of particles (`geo.cells() + 1` entries).
    pub cell_start: &'s [u32],
    /// The grid the cell table belongs to.
    pub geo: GridGeometry<R>,
    /// The kernel.
    pub kernel: WendlandC2<R>,
    /// The equation of state (pressure from density).
    pub eos: Tait<R>,
    /// Mass of every particle \[kg/m\].
    pub m: R,
    /// Gravity \[m/s^2\] (zero when off).
    pub g: R,
}

/// One probe reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading<R> {
    /// Pressure \[Pa\]; zero where no particle is within 2h (`fill == 0`).
    pub p: R,
    /// Kernel fill `sum_b W V_b`: 1 in the bulk, about 1/2 on a wall, 0 in the dry.
    pub fill: R,
}

impl<R: Real> FluidField<'_, R> {
    /// The probe reading at (x, y); `None` if the point is outside the grid or the tables are
    /// shorter than the grid needs.
    pub fn pressure_at(&self, x: R, y: R) -> Option<Reading<R>> {
        let (eos, g) = (self.eos, self.g);
        let (p, fill) =
            self.shepard_at(x, y, |_, yb, rho| eos.pressure(rho) + rho * g * (yb - y))?;
        Some(Reading { p, fill })
    }

    /// The Shepard interpolation at (x, y) of a value of each fluid particle,
    /// `sum_b v_b W V_b / sum_b W V_b` (0 where no particle is within 2h), and the fill
    /// `sum_b W V_b`, over the stencil in cell order as [`FluidField::pressure_at`] (which is
    /// this with `v_b = P_b + rho_b g (y_b - y)`). `value(b, y_b, rho_b)` gives particle b's
    /// value (`b` is its slot, the index into `x`, `y`, `rho`: a field of the simulation in the
    /// same storage order, e.g. `FluidView::vx`). `None` if the point is outside the grid or
    /// the tables are shorter than the grid needs.
    pub fn shepard_at(
        &self,
        x: R,
        y: R,
        mut value: impl FnMut(usize, R, R) -> R,
    ) -> Option<(R, R)> {
        let cell = self.geo.cell(x, y)?;
        // The stencil reads the table up to the cell after the next row's last.
        if self.cell_start.len() <= self.geo.cells() {
            return None;
        }
        let n = self.x.len().min(self.y.len()).min(self.rho.len());
        let k = &self.kernel;
        let (mut num, mut den) = (R::ZERO, R::ZERO);
        for (lo, hi) in self.geo.stencil(cell, self.cell_start) {
            if lo > hi || hi > n {
                return None;
            }
            for b in lo..hi {
                let (xb, yb, rho) = (self.x[b], self.y[b], self.rho[b]);
                let (rx, ry) = (x - xb, y - yb);
                let r2 = rx * rx + ry * ry;
                if r2 >= k.support2 || rho <= R::ZERO {
                    continue;
                }
                let wv = k.w(r2.sqrt()) * self.m / rho;
                num += value(b, yb, rho) * wv;
                den += wv;
            }
        }
        let v = if den > R::ZERO { num / den } else { R::ZERO };
        Some((v, den))
    }

    /// The pressure force per unit width \[N/m\] on the straight segment from `a` to `b`:
    /// `int max(0, p) ds` by the midpoint rule over `pieces` equal pieces (at least one).
    /// `None` if a midpoint is outside the grid.
    pub fn wall_force(&self, a: (R, R), b: (R, R), pieces: u32) -> Option<R> {
        let pieces = pieces.max(1);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let ds = (dx * dx + dy * dy).sqrt() / R::from_u32(pieces);
        let two = R::ONE + R::ONE;
        let mut f = R::ZERO;
        for i in 0..pieces {
            let s = (R::from_u32(i) + R::ONE / two) / R::from_u32(pieces);
            let r = self.pressure_at(a.0 + dx * s, a.1 + dy * s)?;
            f += r.p.max(R::ZERO) * ds;
        }
        Some(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid;

    /// A still block of particles on the lattice `((i + 1/2) dx, (j + 1/2) dx)`, `0 <= x < l`,
    /// `0 <= y < d`, with the hydrostatic Tait density; the field's tables are filled in.
    struct Block {
        x: [f64; 4096],
        y: [f64; 4096],
        rho: [f64; 4096],
        start: [u32; 8192],
        n: usize,
        geo: GridGeometry<f64>,
    }

    const DX: f64 = 0.01;
    const H: f64 = 1.5 * DX;
    const G: f64 = 9.81;

    fn block(l: f64, d: f64) -> Block {
        let eos = Tait::<f64>::new(1000.0, 20.0);
        let geo = GridGeometry::<f64>::new(l, d + 0.1, H, DX);
        let (nx, ny) = ((l / DX).round() as usize, (d / DX).round() as usize);
        let mut raw = ([0.0; 4096], [0.0; 4096]);
        let mut n = 0;
        for i in 0..nx {
            for j in 0..ny {
                raw.0[n] = (i as f64 + 0.5) * DX;
                raw.1[n] = (j as f64 + 0.5) * DX;
                n += 1;
            }
        }
        let (mut cell_of, mut perm) = ([0u32; 4096], [0u32; 4096]);
        let mut b = Block {
            x: [0.0; 4096],
            y: [0.0; 4096],
            rho: [0.0; 4096],
            start: [0; 8192],
            n,
            geo,
        };
        assert!(geo.cells() < 8192);
        grid::build(
            &geo,
            n,
            |p| (raw.0[p], raw.1[p]),
            &mut cell_of,
            &mut b.start,
            &mut perm,
        )
        .unwrap();
        for (s, &p) in perm[..n].iter().enumerate() {
            let p = p as usize;
            b.x[s] = raw.0[p];
            b.y[s] = raw.1[p];
            // The density whose Tait pressure is rho0 g (d - y).
            b.rho[s] = eos.density_near(1000.0 * G * (d - raw.1[p]), 1000.0);
        }
        b
    }

    fn field(b: &Block) -> FluidField<'_, f64> {
        FluidField {
            x: &b.x[..b.n],
            y: &b.y[..b.n],
            rho: &b.rho[..b.n],
            cell_start: &b.start,
            geo: b.geo,
            kernel: WendlandC2::new(H),
            eos: Tait::new(1000.0, 20.0),
            m: 1000.0 * DX * DX,
            g: G,
        }
    }

    #[test]
    fn hydrostatic_pressure_is_read_in_the_bulk_and_on_the_bed() {
        let b = block(0.4, 0.3);
        let f = field(&b);
        for &(x, y) in &[
            (0.2, 0.15),
            (0.2, 0.05),
            (0.2, 0.0),
            (0.0, 0.1),
            (0.13, 0.25),
        ] {
            let r = f.pressure_at(x, y).unwrap();
            let exact = 1000.0 * G * (0.3 - y);
            assert!(
                (r.p - exact).abs() < 0.005 * exact,
                "({x}, {y}): {} against {exact}",
                r.p
            );
        }
        let bulk = f.pressure_at(0.2, 0.15).unwrap().fill;
        assert!((bulk - 1.0).abs() < 0.01, "fill in the bulk {bulk}");
        let wall = f.pressure_at(0.0, 0.15).unwrap().fill;
        assert!((wall - 0.5).abs() < 0.03, "fill on a wall {wall}");
    }

    #[test]
    fn a_shepard_average_alone_would_read_the_bed_low() {
        // What the hydrostatic term is for: without it the bed reads the centroid's pressure.
        let b = block(0.4, 0.3);
        let f = FluidField {
            g: 0.0,
            ..field(&b)
        };
        let r = f.pressure_at(0.2, 0.0).unwrap();
        assert!(r.p < 0.98 * 1000.0 * G * 0.3, "{}", r.p);
    }

    #[test]
    fn wall_forces_are_the_hydrostatic_ones() {
        let (l, d) = (0.4, 0.3);
        let b = block(l, d);
        let f = field(&b);
        let side = f.wall_force((0.0, 0.0), (0.0, 0.4), 80).unwrap();
        let exact = 0.5 * 1000.0 * G * d * d;
        assert!(
            (side - exact).abs() < 0.01 * exact,
            "{side} against {exact}"
        );
        let bed = f.wall_force((0.0, 0.0), (l, 0.0), 80).unwrap();
        let exact = 1000.0 * G * d * l;
        assert!((bed - exact).abs() < 0.01 * exact, "{bed} against {exact}");
    }

    #[test]
    fn dry_points_read_zero_and_outside_points_none() {
        let b = block(0.4, 0.3);
        let f = field(&b);
        let r = f.pressure_at(0.2, 0.39).unwrap();
        assert_eq!(r, Reading { p: 0.0, fill: 0.0 });
        assert_eq!(f.pressure_at(5.0, 0.1), None);
        assert_eq!(f.pressure_at(f64::NAN, 0.1), None);
        assert_eq!(f.wall_force((0.0, 0.0), (5.0, 0.0), 10), None);
        // Tables shorter than the grid: None, not a panic.
        let short = FluidField {
            cell_start: &b.start[..10],
            ..f
        };
        assert_eq!(short.pressure_at(0.2, 0.1), None);
        let few = FluidField { x: &b.x[..3], ..f };
        assert_eq!(few.pressure_at(0.2, 0.1), None);
    }
}
