//! The order of the rates' sums (`sph_kernel::forces::rates_on`). Contract: each fluid pair is
//! computed once for both particles. The fluid goes by cell rows, the even rows first, then
//! the odd ones, each row's particles in slot order; a particle lists its fluid neighbours
//! ahead of it (the rest of its cell and the cell to its right, then the three cells of the
//! row above, in slot order), then its boundary neighbours (the whole 3x3 stencil, each row in
//! cell order; a tagged boundary point only for its region). Each source's neighbours are
//! dealt into eight lanes, the k-th to lane `k % 8`, each lane summing its terms in order; a
//! fluid pair's share of b (the same continuity term, the opposite force) is added to b's
//! slot at once; when the particle is done its lanes, combined as
//! `((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7))`, are added to its slot. Checked against
//! that order written out here, one neighbour at a time with the kernel's own pair terms, on a
//! plate scene (tagged ghosts at the plate's edge) while the plate rises, at every step and on
//! every vector path this CPU has.

use sph_kernel::forces::{rates, Neighbourhood};
use sph_kernel::scene::ViscosityModel;
use sph_kernel::simd::One;
use sph_kernel::terms::{continuity, pressure, Neighbour, Own, Pair};
use sph_kernel::{Deriv, PlateConfig, Scene, SceneConfig, Sequential};
use sph_tests::{still_water, Heap};

/// Continuity and the pressure gradient (SPEC 1.2, 1.3) of every fluid particle in the order
/// of the contract, one neighbour at a time. Also returns how many fluid neighbours each
/// particle has (ahead of it and behind).
fn each_pair_once(nb: &Neighbourhood<'_, f64>) -> (Vec<Deriv<f64>>, Vec<usize>) {
    let (k, f) = (&nb.kernel, &nb.fluid);
    let n = f.x.len();
    let mut out = vec![Deriv::ZERO; n];
    let mut count = vec![0usize; n];
    let cell = |s: usize| {
        nb.geo
            .cell(f.x[s], f.y[s])
            .expect("a fluid particle is in the grid")
    };
    let tree = |l: [f64; 8]| ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
    for parity in 0..2 {
        for s in (0..n).filter(|&s| (cell(s) / nb.geo.nx) % 2 == parity) {
            let (xa, ya) = (f.x[s], f.y[s]);
            let a = Own {
                rho: One(f.rho[s]),
                p: One(f.p[s]),
                vx: One(f.vx[s]),
                vy: One(f.vy[s]),
            };
            let reg = nb.region[s];
            let [_, own, above] = nb.geo.stencil(cell(s), nb.cell_start);
            let bnd = nb.geo.stencil(cell(s), nb.bnd_cell_start);
            let ahead = [(s + 1, own.1), above];
            let (mut drho, mut ax, mut ay) = ([0.0; 8], [0.0; 8], [0.0; 8]);
            for (pts, runs, tags) in [
                (&nb.fluid, &ahead[..], None),
                (&nb.bnd, &bnd[..], Some(nb.bnd_tag)),
            ] {
                let mut lane = 0;
                for &(lo, hi) in runs {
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
                            let c = continuity(&pr).0;
                            let (fx, fy) = pressure(&a, &pr);
                            drho[lane] += c;
                            ax[lane] -= fx.0;
                            ay[lane] -= fy.0;
                            lane = (lane + 1) % 8;
                            if tags.is_none() {
                                let o = &mut out[b];
                                o.drho += c;
                                o.ax += fx.0;
                                o.ay += fy.0;
                                count[s] += 1;
                                count[b] += 1;
                            }
                        }
                    }
                }
            }
            let o = &mut out[s];
            o.drho += tree(drho);
            o.ax += tree(ax);
            o.ay += tree(ay);
        }
    }
    (out, count)
}

#[test]
fn the_rates_sum_each_pair_once_in_the_documented_order_on_every_path() {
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
        let (reference, counts) = each_pair_once(&nb);
        for &path in &paths {
            let mut out = vec![Deriv::ZERO; n];
            rates(
                &nb,
                path,
                ViscosityModel::None,
                false,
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
