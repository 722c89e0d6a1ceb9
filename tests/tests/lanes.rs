//! The order of the rates' sums (`sph_kernel::simd`, "The order of sums"). Contract: a
//! particle's neighbours, in the documented order (the stencil's fluid runs, then its boundary
//! runs, each in cell order; a tagged boundary point only for its region), are dealt into eight
//! lanes per source, the k-th to lane `k % 8`; each lane sums its terms in order; the lanes are
//! combined as `((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7))`. Checked against that order
//! written out here, one neighbour at a time with the kernel's own pair terms, on a plate scene
//! (tagged ghosts at the plate's edge) while the plate rises, at every step and on every
//! vector path this CPU has.

use sph_kernel::forces::{rates, Neighbourhood};
use sph_kernel::scene::ViscosityModel;
use sph_kernel::simd::One;
use sph_kernel::terms::{continuity, pressure, Neighbour, Own, Pair};
use sph_kernel::{Deriv, PlateConfig, Scene, SceneConfig, Sequential};
use sph_tests::{still_water, Heap};

/// Continuity and the pressure gradient (SPEC 1.2, 1.3) of fluid particle `s`, one neighbour
/// at a time into eight lanes, combined by the tree.
/// Also returns how many fluid neighbours the particle has.
fn lane_blocked(nb: &Neighbourhood<'_, f64>, s: usize) -> (Deriv<f64>, usize) {
    let (k, f) = (&nb.kernel, &nb.fluid);
    let (xa, ya) = (f.x[s], f.y[s]);
    let a = Own {
        rho: One(f.rho[s]),
        p: One(f.p[s]),
        vx: One(f.vx[s]),
        vy: One(f.vy[s]),
    };
    let reg = nb.region[s];
    let cell = nb
        .geo
        .cell(xa, ya)
        .expect("a fluid particle is in the grid");
    let (mut drho, mut ax, mut ay) = ([0.0; 8], [0.0; 8], [0.0; 8]);
    let mut fluid_neighbours = 0;
    for (pts, starts, tags) in [
        (&nb.fluid, nb.cell_start, None),
        (&nb.bnd, nb.bnd_cell_start, Some(nb.bnd_tag)),
    ] {
        let mut lane = 0;
        for (lo, hi) in nb.geo.stencil(cell, starts) {
            for b in lo..hi {
                let (rx, ry) = (xa - pts.x[b], ya - pts.y[b]);
                let r2 = rx * rx + ry * ry;
                let t = tags.map_or(0, |t| t[b]);
                if r2 < k.support2 && (t == 0 || t == reg) {
                    let nbr = Neighbour {
                        rx: One(rx),
                        ry: One(ry),
                        r2: One(r2),
                        m: One(nb.m),
                        rho: One(pts.rho[b]),
                        p: One(pts.p[b]),
                        vx: One(pts.vx[b]),
                        vy: One(pts.vy[b]),
                    };
                    let pr = Pair::new(k, &a, &nbr);
                    drho[lane] += continuity(&pr).0;
                    let mut acc = (One(ax[lane]), One(ay[lane]));
                    pressure(&a, &pr, &mut acc);
                    (ax[lane], ay[lane]) = (acc.0 .0, acc.1 .0);
                    lane = (lane + 1) % 8;
                    fluid_neighbours += tags.is_none() as usize;
                }
            }
        }
    }
    let tree = |l: [f64; 8]| ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
    let d = Deriv {
        drho: tree(drho),
        ax: tree(ax),
        ay: tree(ay),
    };
    (d, fluid_neighbours)
}

#[test]
fn the_rates_are_lane_blocked_sums_in_stencil_order_on_every_path() {
    // The plate starts rising at once (an edge, so tagged ghosts, from the first steps).
    let motion = [(0.0, 0.0), (0.02, 0.01), (1.0, 0.01)];
    let cfg = SceneConfig {
        tank_length: 1.2,
        tank_height: 0.6,
        fluid_x1: 1.2,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.4,
            motion: &motion,
        }),
        ..still_water(0.01)
    };
    let scene = Scene::<f64>::new(&cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    let paths = sph_tests::vector_paths("the lane-blocked order");
    let (mut past_eight, mut tagged) = (0usize, 0usize);
    for _ in 0..60 {
        sim.step(&Sequential).unwrap();
        let nb = sim.neighbourhood();
        let n = nb.fluid.x.len();
        let (reference, counts): (Vec<Deriv<f64>>, Vec<usize>) =
            (0..n).map(|s| lane_blocked(&nb, s)).unzip();
        for &path in &paths {
            let mut out = vec![Deriv::ZERO; n];
            rates(
                &nb,
                path,
                ViscosityModel::None,
                false,
                0,
                &mut out,
                (&mut [], &mut []),
            );
            for (s, (d, r)) in out.iter().zip(&reference).enumerate() {
                assert!(
                    [d.drho, d.ax, d.ay]
                        .iter()
                        .zip([r.drho, r.ax, r.ay])
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "step {}: slot {s}, path {}: loop {d:?}, lane-blocked order {r:?}",
                    sim.steps(),
                    path.path().name()
                );
            }
        }
        // The scene exercises what the contract is about: particles with more than eight
        // neighbours (every lane used, and used again) and ghosts seen by one region only.
        past_eight += counts.iter().filter(|&&c| c > 8).count();
        tagged += nb.bnd_tag.iter().filter(|&&t| t != 0).count();
    }
    assert!(
        past_eight > 1000,
        "{past_eight} particles with more than eight neighbours"
    );
    assert!(
        tagged > 0,
        "no tagged ghost: the plate never formed an edge"
    );
}
