//! Cell-linked-list neighbour grid, rebuilt every step by a stable counting sort.
//!
//! Square cells of side `cs` slightly larger than the support radius 2h cover the tank plus a
//! margin for boundary points, with one extra empty cell on every side so that the 3x3 stencil
//! of any occupied cell stays inside the grid. Cells are numbered row by row
//! (`c = cy * nx + cx`); points are sorted by (cell, point index), so the neighbours of a point
//! are three contiguous runs in sorted order (cells `cx-1..=cx+1` of rows `cy-1`, `cy`, `cy+1`)
//! visited in that fixed order. The order depends only on the data, never on the thread count.
//!
//! Why `cs = 2h (1 + 1e-6)`: the computed cell of a point is rounded; a margin above 2h
//! guarantees that two points closer than 2h never land two cells apart.

use crate::real::{Arith, Real};

/// Geometry of the grid: origin, cell size, counts.
#[derive(Clone, Copy, Debug)]
pub struct GridGeometry<R> {
    /// Lower-left corner of cell (0, 0) \[m\].
    pub x_min: R,
    /// Lower-left corner of cell (0, 0) \[m\].
    pub y_min: R,
    /// Cell side \[m\].
    pub cs: R,
    /// The origin and 1/cs in f64: cells are computed in f64 whatever the real type, so that
    /// the margin of `cs` over 2h also holds in f32 (rounding 2^-24 there exceeds it).
    x_min64: f64,
    y_min64: f64,
    inv_cs64: f64,
    /// Cells along x.
    pub nx: u32,
    /// Cells along y.
    pub ny: u32,
}

impl<R: Real> GridGeometry<R> {
    /// A grid over the tank `[0, length] x [0, height]` with room for boundary points within
    /// `max(2h, 2 dx)` outside it.
    pub fn new(length: f64, height: f64, h: f64, dx: f64) -> Self {
        Self::with_floor(length, height, 0.0, h, dx)
    }

    /// [`GridGeometry::new`] over `[0, length] x [-pit, height]`: a pit `pit` \[m\] deep
    /// below the bed (a sunken plate) and its margin. With `pit = 0` the grid of `new`.
    pub fn with_floor(length: f64, height: f64, pit: f64, h: f64, dx: f64) -> Self {
        let cs = 2.0 * h * (1.0 + 1e-6);
        let margin = (2.0 * h).max(2.0 * dx);
        // One padding cell, then the cells that hold the margin.
        let pad = (margin / cs + 1.0) as u32 + 1;
        let x_min = -(pad as f64) * cs;
        // Whole cells below for the pit: the cells' edges stay where they are without one.
        let below = if pit > 0.0 {
            libm::ceil(pit / cs) as u32
        } else {
            0
        };
        let y_min = -((pad + below) as f64) * cs;
        let nx = (((length + margin) - x_min) / cs) as u32 + 2;
        let ny = (((height + margin) - y_min) / cs) as u32 + 2;
        GridGeometry {
            x_min: R::from_f64(x_min),
            y_min: R::from_f64(y_min),
            cs: R::from_f64(cs),
            x_min64: x_min,
            y_min64: y_min,
            inv_cs64: 1.0 / cs,
            nx,
            ny,
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.nx as usize * self.ny as usize
    }

    /// The cell of a point, `None` if it lies outside the usable interior (or is not finite).
    #[inline]
    pub fn cell(&self, x: R, y: R) -> Option<u32> {
        let cx = ((x.to_f64() - self.x_min64) * self.inv_cs64).to_index()?;
        let cy = ((y.to_f64() - self.y_min64) * self.inv_cs64).to_index()?;
        if cx < 1 || cy < 1 || cx + 1 >= self.nx || cy + 1 >= self.ny {
            return None;
        }
        Some(cy * self.nx + cx)
    }

    /// The three sorted-index ranges holding the 3x3 stencil of `cell`.
    #[inline]
    pub fn stencil(&self, cell: u32, cell_start: &[u32]) -> [(usize, usize); 3] {
        let nx = self.nx as usize;
        let c = cell as usize;
        let row = |c0: usize| (cell_start[c0 - 1] as usize, cell_start[c0 + 2] as usize);
        [row(c - nx), row(c), row(c + nx)]
    }
}

/// Sorts `n` points by cell with a stable counting sort.
///
/// `pos(p)` gives the position of point `p`. Fills `cell_of[..n]`, `cell_start[..=cells]` and
/// `perm[..n]` (sorted index -> point). Returns the first point outside the grid as an error.
pub fn build<R: Real>(
    geo: &GridGeometry<R>,
    n: usize,
    pos: impl Fn(usize) -> (R, R),
    cell_of: &mut [u32],
    cell_start: &mut [u32],
    perm: &mut [u32],
) -> Result<(), usize> {
    for (p, c_out) in cell_of[..n].iter_mut().enumerate() {
        let (x, y) = pos(p);
        *c_out = geo.cell(x, y).ok_or(p)?;
    }
    perm[..n].copy_from_slice(&cell_of[..n]);
    sort_cells_in_place(geo.cells(), &mut perm[..n], cell_start);
    Ok(())
}

/// A stable counting sort by cell of points whose cells are already computed: `perm[..n]` holds
/// each point's cell on entry (below 2^31; a caller computes them in parallel) and the sorted
/// order (sorted index -> point) on return; fills `cell_start[..=cells]`. No scratch: the
/// destination of each point is written over its cell, then that map is inverted in place
/// (cycle by cycle, visited slots marked in the top bit).
pub fn sort_cells_in_place(cells: usize, perm: &mut [u32], cell_start: &mut [u32]) {
    let start = &mut cell_start[..=cells];
    start.fill(0);
    for &c in perm.iter() {
        start[c as usize + 1] += 1;
    }
    for c in 0..cells {
        start[c + 1] += start[c];
    }
    // Point p goes to the next free slot of its cell, in point order (stable).
    for d in perm.iter_mut() {
        let s = &mut start[*d as usize];
        *d = *s;
        *s += 1;
    }
    start.copy_within(0..cells, 1);
    start[0] = 0;
    // Invert: perm[p] = new slot of p  ->  perm[new slot] = p.
    const MARK: u32 = 1 << 31;
    for i in 0..perm.len() {
        if perm[i] & MARK != 0 {
            continue;
        }
        let (mut cur, mut to) = (i as u32, perm[i]);
        loop {
            let next = perm[to as usize];
            perm[to as usize] = cur | MARK;
            if to as usize == i {
                break;
            }
            cur = to;
            to = next;
        }
    }
    for p in perm.iter_mut() {
        *p &= !MARK;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn compare_with_brute_force(pts: &[(f64, f64)], h: f64) {
        let geo = GridGeometry::<f64>::new(1.0, 0.5, h, h / 1.3);
        let n = pts.len();
        let mut cell_of = [0u32; 2048];
        let mut start = [0u32; 8192];
        let mut perm = [0u32; 2048];
        assert!(geo.cells() < 8192);
        build(&geo, n, |p| pts[p], &mut cell_of, &mut start, &mut perm).unwrap();
        // perm is a permutation sorted by (cell, index).
        for s in 1..n {
            let (a, b) = (perm[s - 1] as usize, perm[s] as usize);
            assert!((cell_of[a], a) < (cell_of[b], b));
        }
        let support2 = 4.0 * h * h;
        for a in 0..n {
            let mut grid_nb = heapless::Vec::<usize, 2048>::new();
            for (lo, hi) in geo.stencil(cell_of[a], &start) {
                for &b in &perm[lo..hi] {
                    let b = b as usize;
                    let (dx, dy) = (pts[a].0 - pts[b].0, pts[a].1 - pts[b].1);
                    if dx * dx + dy * dy < support2 {
                        grid_nb.push(b).unwrap();
                    }
                }
            }
            let mut brute = heapless::Vec::<usize, 2048>::new();
            for b in 0..n {
                let (dx, dy) = (pts[a].0 - pts[b].0, pts[a].1 - pts[b].1);
                if dx * dx + dy * dy < support2 {
                    brute.push(b).unwrap();
                }
            }
            grid_nb.sort_unstable();
            assert_eq!(grid_nb, brute, "point {a} at {:?}", pts[a]);
        }
    }

    #[test]
    fn grid_equals_brute_force_on_random_points() {
        let mut rng = Lcg(42);
        let pts: heapless::Vec<(f64, f64), 2048> = (0..1500)
            .map(|_| (rng.next() * 1.0, rng.next() * 0.5))
            .collect();
        compare_with_brute_force(&pts, 0.013);
    }

    #[test]
    fn grid_equals_brute_force_on_cell_borders() {
        let h = 0.013;
        let geo = GridGeometry::<f64>::new(1.0, 0.5, h, h / 1.3);
        let mut pts = heapless::Vec::<(f64, f64), 2048>::new();
        // Points exactly on cell borders and at distances of exactly 2h.
        for i in 2..20 {
            for j in 2..20 {
                let x = geo.x_min + i as f64 * geo.cs;
                let y = geo.y_min + j as f64 * geo.cs;
                pts.push((x, y)).unwrap();
                pts.push((x + 2.0 * h, y)).unwrap();
                pts.push((x, y + 2.0 * h * 0.999_999_9)).unwrap();
            }
        }
        compare_with_brute_force(&pts, h);
    }

    #[test]
    fn sort_cells_in_place_orders_by_cell_then_point() {
        let mut rng = Lcg(11);
        let pts: heapless::Vec<(f64, f64), 2048> = (0..1800)
            .map(|_| (rng.next() * 1.0, rng.next() * 0.5))
            .collect();
        let geo = GridGeometry::<f64>::new(1.0, 0.5, 0.013, 0.01);
        let n = pts.len();
        let cell = |p: usize| geo.cell(pts[p].0, pts[p].1).unwrap();
        // Reference: the points sorted by (cell, point), and each cell's first sorted index.
        let mut expected: heapless::Vec<u32, 2048> = (0..n as u32).collect();
        expected.sort_unstable_by_key(|&p| (cell(p as usize), p));
        let (mut start, mut perm) = ([5u32; 8192], [0u32; 2048]);
        for (p, c) in perm[..n].iter_mut().enumerate() {
            *c = cell(p);
        }
        sort_cells_in_place(geo.cells(), &mut perm[..n], &mut start);
        assert_eq!(perm[..n], expected[..]);
        for (c, &st) in start[..geo.cells()].iter().enumerate() {
            let first = expected.partition_point(|&p| cell(p as usize) < c as u32);
            assert_eq!(st as usize, first, "cell {c}");
        }
        assert_eq!(start[geo.cells()] as usize, n);
    }

    #[test]
    fn outside_points_are_an_error() {
        let geo = GridGeometry::<f64>::new(1.0, 0.5, 0.013, 0.01);
        let pts = [(0.5, 0.2), (f64::NAN, 0.1), (5.0, 0.1)];
        let (mut c, mut s, mut p) = ([0u32; 3], [0u32; 8192], [0u32; 3]);
        assert_eq!(build(&geo, 3, |i| pts[i], &mut c, &mut s, &mut p), Err(1));
        assert!(geo.cell(5.0, 0.1).is_none());
        assert!(geo.cell(-1.0, 0.1).is_none());
    }
}
