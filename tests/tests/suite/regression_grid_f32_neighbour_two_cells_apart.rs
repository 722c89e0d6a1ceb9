//! Found while building the `grid` target (by a scan of cell borders in f32; the `grid` target
//! checks the same invariant with its `f32` inputs).
//!
//! grid.rs: "a margin above 2h guarantees that two points closer than 2h never land two cells
//! apart". The margin is `cs = 2h (1 + 1e-6)`. In f32 the cell coordinate
//! `(x - x_min) * inv_cs` is rounded to 2^-24 relative, i.e. about 2.4e-7 m at x ~ 2-7 m, which
//! is 2.6e-5 cells for the paper's fine resolution (dx = 0.003 m, h = 0.0045 m, cs = 0.009 m):
//! far more than the 1e-6 cell margin. Two points 0.00899994 m apart (< 2h = 0.009 m, and
//! `r^2 < support2` in f32) land in cells 223 and 225 of a row, so the 3x3 stencil misses the
//! pair and the pair loop drops the interaction (symmetrically; W there is ~1e-21 of W(0), so
//! the physical effect is negligible, but the grid no longer equals brute force in f32).
//!
//! Expected: with `precision = "f32"` the stencil finds every pair with `r^2 < support2`
//! (e.g. a relative margin of a few f32 ulps times the largest cell index, or computing the
//! cell in f64).

use sph_kernel::grid::GridGeometry;

#[test]
fn grid_f32_neighbour_two_cells_apart() {
    let (h, dx) = (0.0045, 0.003);
    let geo = GridGeometry::<f32>::new(7.5, 0.6, h, dx);
    let (xa, xb, y) = (1.998_001_9_f32, 2.007_001_9_f32, 0.1_f32);
    let support2 = (4.0 * h * h) as f32;
    let r2 = (xb - xa) * (xb - xa);
    assert!(
        r2 < support2,
        "the pair interacts: r^2 {r2:e} < {support2:e}"
    );
    let (ca, cb) = (geo.cell(xa, y).unwrap(), geo.cell(xb, y).unwrap());
    assert!(
        cb.abs_diff(ca) <= 1,
        "points {:e} m apart (< 2h = {:e} m) in cells {ca} and {cb}: the stencil misses them",
        xb - xa,
        2.0 * h
    );
}
