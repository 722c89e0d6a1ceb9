//! The order of the rates' sums (`sph_kernel::forces::rates_on`). Contract: each fluid pair is
//! computed once for both particles. The fluid goes by cell rows, the even rows first, then
//! the odd ones, each row's particles in slot order by clusters: up to four consecutive
//! particles of one cell, from the cell's first. A cluster takes its candidates one at a time:
//! the fluid ahead of its first member (the rest of its cell and the cell to its right, then
//! the three cells of the row above, in slot order), each candidate a neighbour of the members
//! before it within 2h, then the boundary points of the whole 3x3 stencil (each row in cell
//! order; a tagged point only for the members of its region). Each member sums its own terms
//! in candidate order; a fluid candidate's shares (the same continuity term, the opposite
//! force) from the members, as lanes 0-3 with 0 where it is not a neighbour, combined as
//! `(l0 + l1) + (l2 + l3)`, are added to its slot; when the cluster is done, each member's sums
//! are added to its slot. Checked against that order
//! written out here, one pair at a time with the kernel's own pair terms, on a plate scene
//! (tagged ghosts at the plate's edge) while the plate rises, at every step and on every vector
//! path this CPU has, in f64 and in f32.

use sph_kernel::forces::{rates, Neighbourhood};
use sph_kernel::scene::ViscosityModel;
use sph_kernel::simd::One;
use sph_kernel::terms::{continuity, pressure, Neighbour, Own, Pair};
use sph_kernel::{Deriv, PlateConfig, Real, Scene, SceneConfig, Sequential};

/// Members of a cluster, in every precision.
const CLUSTER: usize = 4;
use sph_tests::{still_water, Heap};

/// Continuity and the pressure gradient (SPEC 1.2, 1.3) of every fluid particle in the order
/// of the contract, one pair at a time. Also returns each cluster's size.
fn each_pair_once<R: Real>(nb: &Neighbourhood<'_, R>) -> (Vec<Deriv<R>>, Vec<usize>) {
    let (k, f) = (&nb.kernel, &nb.fluid);
    let n = f.x.len();
    let mut out = vec![Deriv::ZERO; n];
    let mut sizes = Vec::new();
    let cell = |s: usize| {
        nb.geo
            .cell(f.x[s], f.y[s])
            .expect("a fluid particle is in the grid")
    };
    let tree = |l: [R; CLUSTER]| (l[0] + l[1]) + (l[2] + l[3]);
    for parity in 0..2 {
        let mut s = 0;
        while s < n {
            let c = cell(s);
            let first = nb.cell_start[c as usize] as usize;
            let end = nb.cell_start[c as usize + 1] as usize;
            let len = (end - s).min(4);
            assert_eq!(
                (s - first) % 4,
                0,
                "a cluster starts 4k slots into its cell"
            );
            if (c / nb.geo.nx) % 2 != parity {
                s += len;
                continue;
            }
            sizes.push(len);
            let a: Vec<Own<One<R>>> = (s..s + len)
                .map(|i| Own {
                    rho: One(f.rho[i]),
                    p: One(f.p[i]),
                    vx: One(f.vx[i]),
                    vy: One(f.vy[i]),
                })
                .collect();
            let [_, own, above] = nb.geo.stencil(c, nb.cell_start);
            let bnd = nb.geo.stencil(c, nb.bnd_cell_start);
            let ahead = [(s + 1, own.1), above];
            let (mut drho, mut ax, mut ay) =
                ([R::ZERO; CLUSTER], [R::ZERO; CLUSTER], [R::ZERO; CLUSTER]);
            for (pts, runs, tags) in [
                (&nb.fluid, &ahead[..], None),
                (&nb.bnd, &bnd[..], Some(nb.bnd_tag)),
            ] {
                for &(lo, hi) in runs {
                    for b in lo..hi {
                        let t = tags.map_or(0, |t| t[b]);
                        let mut share = [[R::ZERO; CLUSTER]; 3];
                        let mut any = false;
                        for l in 0..len {
                            let i = s + l;
                            let (rx, ry) = (f.x[i] - pts.x[b], f.y[i] - pts.y[b]);
                            let r2 = rx * rx + ry * ry;
                            let seen = t == 0 || t == nb.region[i];
                            if (tags.is_some() || i < b) && seen && r2 < k.support2 {
                                let nbr = Neighbour {
                                    rx: One(rx),
                                    ry: One(ry),
                                    r2: One(r2),
                                    m: One(pts.m.get(b).copied().unwrap_or(nb.m)),
                                    rho: One(pts.rho[b]),
                                    p: One(pts.p[b]),
                                    vx: One(pts.vx[b]),
                                    vy: One(pts.vy[b]),
                                };
                                let pr = Pair::new(k, &a[l], &nbr);
                                let c = continuity(&pr).0;
                                let (fx, fy) = pressure(&a[l], &pr);
                                drho[l] += c;
                                ax[l] -= fx.0;
                                ay[l] -= fy.0;
                                share[0][l] = c;
                                share[1][l] = fx.0;
                                share[2][l] = fy.0;
                                any = true;
                            }
                        }
                        if tags.is_none() && any {
                            let o = &mut out[b];
                            o.drho += tree(share[0]);
                            o.ax += tree(share[1]);
                            o.ay += tree(share[2]);
                        }
                    }
                }
            }
            for l in 0..len {
                let o = &mut out[s + l];
                o.drho += drho[l];
                o.ax += ax[l];
                o.ay += ay[l];
            }
            s += len;
        }
    }
    (out, sizes)
}

fn each_pair_once_in_the_documented_order<R: Real>() {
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
        // Cells of 2.6 dx: rows of two and three particles, so clusters of every size.
        h_over_dx: 1.3,
        ..still_water(0.01)
    };
    let scene = Scene::<R>::new(&cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    let paths = sph_tests::vector_paths("the cluster order");
    let (mut sizes, mut tagged) = ([0usize; 9], 0usize);
    for _ in 0..60 {
        sim.step(&Sequential).unwrap();
        let nb = sim.neighbourhood();
        let n = nb.fluid.x.len();
        let (reference, clusters) = each_pair_once(&nb);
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
                        .all(|(a, b)| a.to_f64().to_bits() == b.to_f64().to_bits()),
                    "step {}: slot {s}, path {}: loop {d:?}, cluster order {r:?}",
                    sim.steps(),
                    path.path().name()
                );
            }
        }
        // The scene exercises what the contract is about: clusters of every size (a register
        // partly or wholly used) and ghosts seen by one region only.
        for len in clusters {
            sizes[len] += 1;
        }
        tagged += nb.bnd_tag.iter().filter(|&&t| t != 0).count();
    }
    // Clusters of every size.
    let c = CLUSTER;
    let every = if c == 4 { 1..=4 } else { c..=c };
    for len in every {
        assert!(sizes[len] > 0, "no cluster of {len}: {sizes:?}");
    }
    assert!(
        sizes[1..c].iter().any(|&k| k > 0),
        "no partial cluster: {sizes:?}"
    );
    assert!(
        tagged > 0,
        "no tagged ghost: the plate never formed an edge"
    );
}

#[test]
fn the_rates_sum_each_pair_once_in_the_documented_order_on_every_path() {
    each_pair_once_in_the_documented_order::<f64>();
}

#[test]
fn in_f32_the_rates_sum_in_the_documented_order_on_every_path() {
    each_pair_once_in_the_documented_order::<f32>();
}
