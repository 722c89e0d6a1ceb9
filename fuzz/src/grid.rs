//! Target `grid`: `grid::build` and `GridGeometry::stencil` against brute force.

use crate::ensure;
use crate::num::{log_range, non_finite, range, small_ulps, ulps};
use arbitrary::Arbitrary;
use sph_kernel::grid::{build, GridGeometry};
use sph_kernel::Real;

/// The fuzzer's raw input.
#[derive(Arbitrary, Debug, Clone)]
pub struct Input {
    /// Build the grid in f32 instead of f64.
    pub f32: bool,
    /// Tank length.
    pub length: u32,
    /// Tank height.
    pub height: u32,
    /// Spacing.
    pub dx: u32,
    /// h / dx.
    pub hod: u32,
    /// Points.
    pub points: Vec<PointIn>,
}

/// A raw point.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct PointIn {
    /// How to place it.
    pub kind: u8,
    /// Values.
    pub a: u32,
    /// Values.
    pub b: u32,
    /// Fine adjustment.
    pub c: u8,
}

/// Decoded geometry parameters and points (in f64; converted to the run's type).
#[derive(Debug, Clone)]
pub struct Case {
    /// f32 grid.
    pub f32: bool,
    /// length, height, h, dx.
    pub geo: (f64, f64, f64, f64),
    /// Points.
    pub points: Vec<(f64, f64)>,
}

impl Input {
    /// Decodes: a tank up to 8 m x 1 m (often the paper's 7.5 m), h from 1 to 3 dx, at most 400 points placed in the
    /// grid, on cell borders, at exactly 2h from another point, coincident, outside, or NaN.
    pub fn decode(&self) -> Case {
        let length = if self.length.is_multiple_of(4) {
            7.5
        } else {
            range(self.length, 0.05, 8.0)
        };
        let height = range(self.height, 0.05, 1.0);
        let dx = log_range(self.dx, 0.003, 0.05);
        let hod = range(self.hod, 1.0, 3.0);
        let h = hod * dx;
        let geo = GridGeometry::<f64>::new(length, height, h, dx);
        let (cs, x0, y0) = (geo.cs, geo.x_min, geo.y_min);
        let (xe, ye) = (x0 + geo.nx as f64 * cs, y0 + geo.ny as f64 * cs);
        let margin = (2.0 * h).max(2.0 * dx);
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for p in self.points.iter().take(400) {
            let prev = pts.last().copied().unwrap_or((0.5 * length, 0.5 * height));
            let pt = match p.kind % 12 {
                // Anywhere in the tank plus its margin.
                0..=2 => (
                    range(p.a, -margin, length + margin),
                    range(p.b, -margin, height + margin),
                ),
                // On a cell border (a few ulps either side).
                3 => {
                    let i = (p.a % geo.nx.max(1)) as f64;
                    let j = (p.b % geo.ny.max(1)) as f64;
                    let k = small_ulps(p.c);
                    (ulps(x0 + i * cs, k), ulps(y0 + j * cs, k))
                }
                // Exactly 2h (+- ulps) from the previous point, along an axis or a diagonal.
                4 => {
                    let d = ulps(2.0 * h, small_ulps(p.c));
                    match p.a % 4 {
                        0 => (prev.0 + d, prev.1),
                        1 => (prev.0, prev.1 + d),
                        2 => (prev.0 - d, prev.1),
                        _ => {
                            let s = d / core::f64::consts::SQRT_2;
                            (prev.0 + s, prev.1 - s)
                        }
                    }
                }
                // Just below 2h in the run's precision.
                5 => {
                    let d = 2.0 * h * (1.0 - ((p.c % 64) as f64 + 1.0) * 2f64.powi(-24));
                    // Straddling a cell border: start a few f32 ulps below the border.
                    let i = (p.b % geo.nx.max(1)) as f64;
                    let xa = x0 + i * cs - (p.c / 64) as f64 * 1.2e-7 * (1.0 + x0.abs() + i * cs);
                    match p.a % 3 {
                        0 => (prev.0 + d, prev.1),
                        1 => (prev.0, prev.1 + d),
                        _ => {
                            pts.push((xa, prev.1));
                            (xa + d, prev.1)
                        }
                    }
                }
                // Coincident with, or much closer than dx to, the previous point.
                6 => (
                    prev.0 + range(p.a, -1e-9, 1e-9),
                    prev.1 + range(p.b, -1e-9, 1e-9),
                ),
                // Near the outer edges of the usable grid.
                7 => (
                    ulps(
                        if p.a % 2 == 0 { x0 + cs } else { xe - cs },
                        small_ulps(p.c),
                    ),
                    range(p.b, y0, ye),
                ),
                8 => (
                    range(p.a, x0, xe),
                    ulps(
                        if p.b % 2 == 0 { y0 + cs } else { ye - cs },
                        small_ulps(p.c),
                    ),
                ),
                // Outside the grid, or not finite.
                9 => (range(p.a, -10.0, 10.0), range(p.b, -10.0, 10.0)),
                10 if p.c >= 200 => (non_finite(p.c), range(p.b, 0.0, height)),
                10 => (range(p.a, 0.0, length), non_finite(p.c)),
                // Exactly the margin corners.
                _ => (
                    if p.a % 2 == 0 {
                        -margin
                    } else {
                        length + margin
                    },
                    if p.b % 2 == 0 {
                        -margin
                    } else {
                        height + margin
                    },
                ),
            };
            pts.push(pt);
        }
        Case {
            f32: self.f32,
            geo: (length, height, h, dx),
            points: pts,
        }
    }
}

/// Checks `build` and the stencil for the decoded case, in f32 or f64.
pub fn check_case(c: &Case) -> Result<(), String> {
    if c.f32 {
        check::<f32>(c)
    } else {
        check::<f64>(c)
    }
}

/// The invariants: the error is the first point outside the grid; points of the tank plus
/// its margin are always inside; on success the order is a stable sort by cell, and the
/// neighbours within 2h found through the stencil equal brute force.
pub fn check<R: Real + core::fmt::Debug>(c: &Case) -> Result<(), String> {
    let (length, height, h, dx) = c.geo;
    let geo = GridGeometry::<R>::new(length, height, h, dx);
    let pts: Vec<(R, R)> = c
        .points
        .iter()
        .map(|&(x, y)| (R::from_f64(x), R::from_f64(y)))
        .collect();
    let n = pts.len();
    let cells = geo.cells();
    let mut cell_of = vec![0u32; n];
    let mut start = vec![0u32; cells + 1];
    let mut perm = vec![0u32; n];
    let res = build(&geo, n, |p| pts[p], &mut cell_of, &mut start, &mut perm);
    let margin = (2.0 * h).max(2.0 * dx);
    for (p, &(x, y)) in pts.iter().enumerate() {
        let (xf, yf) = (x.to_f64(), y.to_f64());
        if xf >= -margin && xf <= length + margin && yf >= -margin && yf <= height + margin {
            ensure!(
                geo.cell(x, y).is_some(),
                "point {p} ({xf:e}, {yf:e}) within the margin {margin:e} of the tank {length} x {height} has no cell: {geo:?}"
            );
        }
    }
    let first_out = pts.iter().position(|&(x, y)| geo.cell(x, y).is_none());
    match (res, first_out) {
        (Err(p), Some(q)) => {
            ensure!(p == q, "build reported point {p}, the first outside is {q}");
            return Ok(());
        }
        (Ok(()), None) => {}
        (r, q) => return Err(format!("build gave {r:?}, first outside point {q:?}")),
    }
    // perm: a permutation, sorted by (cell, index); cell_of as computed; cell_start consistent.
    let mut seen = vec![false; n];
    for s in 0..n {
        let p = perm[s] as usize;
        ensure!(p < n && !seen[p], "perm is not a permutation: {perm:?}");
        seen[p] = true;
        ensure!(
            Some(cell_of[p]) == geo.cell(pts[p].0, pts[p].1),
            "cell_of[{p}] wrong"
        );
        if s > 0 {
            let q = perm[s - 1] as usize;
            ensure!(
                (cell_of[q], q) < (cell_of[p], p),
                "not sorted by (cell, index) at {s}"
            );
        }
        let cp = cell_of[p] as usize;
        ensure!(
            (start[cp] as usize) <= s && s < start[cp + 1] as usize,
            "cell_start does not bracket sorted index {s} of cell {cp}"
        );
    }
    ensure!(start[cells] as usize == n, "cell_start[cells] != n");
    let support2 = R::from_f64(4.0 * h * h);
    for a in 0..n {
        let mut grid_nb = Vec::new();
        for (lo, hi) in geo.stencil(cell_of[a], &start) {
            for &b in &perm[lo..hi] {
                let b = b as usize;
                let (rx, ry) = (pts[a].0 - pts[b].0, pts[a].1 - pts[b].1);
                if rx * rx + ry * ry < support2 {
                    grid_nb.push(b);
                }
            }
        }
        let mut brute = Vec::new();
        for b in 0..n {
            let (rx, ry) = (pts[a].0 - pts[b].0, pts[a].1 - pts[b].1);
            if rx * rx + ry * ry < support2 {
                brute.push(b);
            }
        }
        let mut sorted = grid_nb.clone();
        sorted.sort_unstable();
        sorted.dedup();
        ensure!(
            sorted.len() == grid_nb.len(),
            "point {a}: a neighbour visited twice"
        );
        if sorted != brute {
            let missing: Vec<_> = brute
                .iter()
                .filter(|b| !sorted.contains(b))
                .map(|&b| (b, pts[b], cell_of[b]))
                .collect();
            return Err(format!(
                "point {a} at {:?} (cell {}): stencil neighbours differ from brute force; missing {missing:?}; geometry {geo:?}, h {h:e}",
                pts[a], cell_of[a]
            ));
        }
    }
    Ok(())
}
