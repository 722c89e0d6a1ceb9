//! The pair loop takes up to eight particles of one cell through the stencil together
//! (`sph_kernel::forces`, "Lanes"). Contract: each particle's rates have the same bits as a
//! loop that visits its neighbours one particle at a time, in the documented order (the
//! stencil's fluid runs, then its boundary runs, each in cell order), with the same terms.
//! Checked against such a loop written here, on a plate scene (tagged ghosts at the plate's
//! edge) while the plate rises, at every step.

use sph_kernel::forces::{rates, Neighbourhood};
use sph_kernel::scene::ViscosityModel;
use sph_kernel::{Deriv, PlateConfig, Scene, SceneConfig, Sequential};
use sph_tests::{still_water, Heap};

/// Continuity and the pressure gradient (SPEC 1.2, 1.3) of fluid particle `s`, one neighbour
/// at a time, the same arithmetic as `terms::continuity` and `terms::pressure`.
fn one_at_a_time(nb: &Neighbourhood<'_, f64>, s: usize) -> Deriv<f64> {
    let (k, f) = (&nb.kernel, &nb.fluid);
    let (xa, ya, vxa, vya, rho_a, p_a) = (f.x[s], f.y[s], f.vx[s], f.vy[s], f.rho[s], f.p[s]);
    let reg = nb.region[s];
    let cell = nb
        .geo
        .cell(xa, ya)
        .expect("a fluid particle is in the grid");
    let (mut drho, mut ax, mut ay) = (0.0, 0.0, 0.0);
    for (pts, starts, tags) in [
        (&nb.fluid, nb.cell_start, None),
        (&nb.bnd, nb.bnd_cell_start, Some(nb.bnd_tag)),
    ] {
        for (lo, hi) in nb.geo.stencil(cell, starts) {
            for b in lo..hi {
                let (rx, ry) = (xa - pts.x[b], ya - pts.y[b]);
                let r2 = rx * rx + ry * ry;
                let t = tags.map_or(0, |t| t[b]);
                if r2 < k.support2 && (t == 0 || t == reg) {
                    let q = k.q(r2.sqrt());
                    let (_, fk) = k.t_and_f(q);
                    let (ux, uy) = (vxa - pts.vx[b], vya - pts.vy[b]);
                    drho += nb.m * fk * (ux * rx + uy * ry);
                    let c = nb.m * (p_a + pts.p[b]) / (rho_a * pts.rho[b]) * fk;
                    ax -= c * rx;
                    ay -= c * ry;
                }
            }
        }
    }
    Deriv { drho, ax, ay }
}

#[test]
fn grouped_particles_get_the_bits_of_one_at_a_time() {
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
    let (mut groups_of_eight, mut tagged) = (0usize, 0usize);
    for _ in 0..60 {
        sim.step(&Sequential).unwrap();
        let nb = sim.neighbourhood();
        let n = nb.fluid.x.len();
        let mut out = vec![Deriv::ZERO; n];
        rates(
            &nb,
            ViscosityModel::None,
            false,
            0,
            &mut out,
            (&mut [], &mut []),
        );
        for (s, d) in out.iter().enumerate() {
            let r = one_at_a_time(&nb, s);
            assert!(
                [d.drho, d.ax, d.ay]
                    .iter()
                    .zip([r.drho, r.ax, r.ay])
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "step {}: slot {s}: grouped {d:?}, one at a time {r:?}",
                sim.steps()
            );
        }
        // The scene exercises what the contract is about: cells with eight or more particles
        // (groups of eight) and ghosts seen by one region only.
        for c in 0..nb.cell_start.len() - 1 {
            groups_of_eight += ((nb.cell_start[c + 1] - nb.cell_start[c]) / 8) as usize;
        }
        tagged += nb.bnd_tag.iter().filter(|&&t| t != 0).count();
    }
    assert!(groups_of_eight > 1000, "{groups_of_eight} groups of eight");
    assert!(
        tagged > 0,
        "no tagged ghost: the plate never formed an edge"
    );
}
