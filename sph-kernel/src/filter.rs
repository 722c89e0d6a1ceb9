//! The first-order density filter: moving least squares (MLS), a scene's alternative to the
//! Shepard filter of SPEC 1.5 ([`crate::scene::DensityFilter`]).
//!
//! The Shepard filter `rho_a = sum_b m_b W_ab / sum_b V_b W_ab` (with `V_b = m_b / rho_b`) is a
//! weighted mean of the densities around a: it keeps a constant density, and a linear one
//! where the neighbourhood is symmetric. At a free surface the neighbourhood lies below the
//! particle, where the hydrostatic density is higher, so every filter raises the top rows'
//! density and pressure; the extra pressure pushes the top row up, away from the row below
//! (docs/reports/validation.md, "Still water").
//!
//! MLS (Colagrossi & Landrini 2003, J. Comput. Phys. 191; Dalrymple & Rogers 2006) corrects
//! the kernel to first order: `rho_a = sum_b m_b W_ab (beta . p_ab)`, `p_ab = (1, x_ab, y_ab)`,
//! `beta = A^-1 (1, 0, 0)`, `A = sum_b V_b W_ab p_ab p_ab^T` (b including a), so any field
//! linear in x and y is kept exactly, a truncated neighbourhood included. Coordinates are in
//! units of h (the entries of A are of order one in every numeric type). Where A is nearly
//! singular (a particle with its neighbours on one line, or none) the filter falls back to
//! Shepard's value.
//!
//! The loop visits the fluid of the 3x3 cell stencil, then the boundary points, in cell order
//! (the order of the other pair loops), and respects SPEC 2.2: a boundary point tagged k is
//! seen only by fluid of region k.

use crate::forces::Neighbourhood;
use crate::real::Real;

/// Relative size of det A under which A counts as singular (det A <= A_00 A_11 A_22 for a
/// positive definite A, equality for a neighbourhood symmetric about a).
const SINGULAR: f64 = 1.0e-3;

/// Calls `visit(rx, ry, m_b W_ab, rho_b)` for every point b within 2h of fluid slot `s` that
/// it may see (itself included), with `r_ab = (rx, ry)`; `false` if `s` is outside the grid.
#[inline(always)]
fn for_neighbours<R: Real>(
    nb: &Neighbourhood<'_, R>,
    s: usize,
    mut visit: impl FnMut(R, R, R, R),
) -> bool {
    let (xa, ya) = (nb.fluid.x[s], nb.fluid.y[s]);
    let Some(cell) = nb.geo.cell(xa, ya) else {
        return false;
    };
    let k = &nb.kernel;
    let reg = nb.region.get(s).copied().unwrap_or(0);
    for (pts, starts, tags) in [
        (&nb.fluid, nb.cell_start, None),
        (&nb.bnd, nb.bnd_cell_start, Some(nb.bnd_tag)),
    ] {
        if starts.len() < nb.geo.cells() + 1 {
            continue;
        }
        for (lo, hi) in nb.geo.stencil(cell, starts) {
            for b in lo..hi.min(pts.x.len()) {
                if let Some(t) = tags.and_then(|t| t.get(b)) {
                    if *t != 0 && *t != reg {
                        continue;
                    }
                }
                let (rx, ry) = (xa - pts.x[b], ya - pts.y[b]);
                let r2 = rx * rx + ry * ry;
                if r2 >= k.support2 {
                    continue;
                }
                let q = k.q(r2.sqrt());
                let (t, _) = k.t_and_f(q);
                visit(rx, ry, pts.mass(b, nb.m) * k.w_qt(q, t), pts.rho[b]);
            }
        }
    }
    true
}

/// The MLS-filtered density \[kg/m^3\] of fluid slot `s`; its own density if it lies outside
/// the grid.
pub fn mls_density<R: Real>(nb: &Neighbourhood<'_, R>, s: usize) -> R {
    let inv_h = R::ONE / nb.kernel.h;
    // A (symmetric: six sums) and sum_b m_b W_ab p_ab (three sums).
    let (mut a00, mut a01, mut a02, mut a11, mut a12, mut a22) =
        (R::ZERO, R::ZERO, R::ZERO, R::ZERO, R::ZERO, R::ZERO);
    let (mut s0, mut s1, mut s2) = (R::ZERO, R::ZERO, R::ZERO);
    let inside = for_neighbours(nb, s, |rx, ry, mw, rho_b| {
        let vw = mw / rho_b;
        let (x, y) = (rx * inv_h, ry * inv_h);
        a00 += vw;
        a01 += vw * x;
        a02 += vw * y;
        a11 += vw * x * x;
        a12 += vw * x * y;
        a22 += vw * y * y;
        s0 += mw;
        s1 += mw * x;
        s2 += mw * y;
    });
    if !inside {
        return nb.fluid.rho[s];
    }
    // beta = first column of A^-1: the cofactors of the first row over det A.
    let c0 = a11 * a22 - a12 * a12;
    let c1 = a02 * a12 - a01 * a22;
    let c2 = a01 * a12 - a02 * a11;
    let det = a00 * c0 + a01 * c1 + a02 * c2;
    let scale = a00 * a11 * a22;
    if det > R::from_f64(SINGULAR) * scale && scale > R::ZERO {
        (c0 * s0 + c1 * s1 + c2 * s2) / det
    } else if a00 > R::ZERO {
        s0 / a00
    } else {
        nb.fluid.rho[s]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::Points;
    use crate::grid::GridGeometry;
    use crate::wendland::WendlandC2;

    /// A lattice block whose density is linear in y: MLS keeps it in the top row (where
    /// Shepard's mean of the rows below is higher), and in the middle.
    #[test]
    fn mls_keeps_a_linear_density_at_a_truncated_edge() {
        const N: usize = 200;
        let (dx, h) = (0.01, 0.015);
        let geo = GridGeometry::<f64>::new(0.2, 0.2, h, dx);
        let rho_at = |y: f64| 1000.0 + 5.0 * (0.1 - y) / dx;
        let at = |p: usize| (((p % 20) as f64 + 0.5) * dx, ((p / 20) as f64 + 0.5) * dx);
        // The lattice in cell order (ties by number), with its cell table.
        let cell = |p: usize| {
            let (x, y) = at(p);
            geo.cell(x, y).unwrap()
        };
        let mut order: [usize; N] = core::array::from_fn(|p| p);
        order.sort_unstable_by_key(|&p| (cell(p), p));
        let xs: [f64; N] = core::array::from_fn(|s| at(order[s]).0);
        let ys: [f64; N] = core::array::from_fn(|s| at(order[s]).1);
        let rs: [f64; N] = core::array::from_fn(|s| rho_at(ys[s]));
        let zero = [0.0; N];
        let mut cell_start = [0u32; 1024];
        assert!(geo.cells() < cell_start.len());
        for p in 0..N {
            cell_start[cell(p) as usize + 1] += 1;
        }
        for c in 0..geo.cells() {
            cell_start[c + 1] += cell_start[c];
        }
        let cell_start = &cell_start[..geo.cells() + 1];
        let region = [0u8; N];
        let bnd_start = [0u32; 1024];
        let nb = Neighbourhood {
            fluid: Points {
                x: &xs,
                y: &ys,
                vx: &zero,
                vy: &zero,
                rho: &rs,
                p: &zero,
                m: &[],
            },
            cell_start,
            region: &region,
            bnd: Points::EMPTY,
            bnd_tag: &[],
            bnd_cell_start: &bnd_start[..geo.cells() + 1],
            m: 1000.0 * dx * dx,
            geo,
            kernel: WendlandC2::new(h),
        };
        let (mut checked, mut shepard_off) = (0, 0.0f64);
        for s in 0..N {
            let (xi, yi) = (xs[s], ys[s]);
            let top = yi > 0.09;
            let middle = (0.05..0.15).contains(&xi);
            if middle && (top || (0.04..0.06).contains(&yi)) {
                let mls = mls_density(&nb, s);
                assert!(
                    (mls - rs[s]).abs() < 1e-9,
                    "({xi}, {yi}): {mls} vs {}",
                    rs[s]
                );
                checked += 1;
            }
            if middle && top {
                let mut d = [crate::particles::Deriv::ZERO; N];
                nb.shepard_chunk(0, &mut d);
                shepard_off = shepard_off.max(d[s].drho - rs[s]);
            }
        }
        assert!(checked >= 20, "{checked}");
        // Shepard, by contrast, raises the top row (by about half a row's density step).
        assert!(
            shepard_off > 1.0,
            "Shepard's top row is {shepard_off} kg/m^3 high"
        );
    }
}
