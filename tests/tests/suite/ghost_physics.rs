//! What the pair loop reads from the ghosts, checked on a running plate scene against SPEC 2.1
//! and 2.2 (not against a second implementation of the loop):
//! - the hydrostatic correction: a ghost below the bed or the plate's top carries
//!   `P_g = P_a + rho_a g (y_a - y_g)` (higher than its fluid particle's pressure) and a density
//!   that gives that pressure under the Tait equation; a ghost across a vertical wall carries
//!   `P_a` and `rho_a` unchanged;
//! - the edge-region visibility rule: a ghost tagged with region k is seen by the fluid of region
//!   k only. Perturbing the pressure of the ghosts of one tag must change the rates of some
//!   particles of that region and of no particle of another region.

use sph_kernel::boundary::region;
use sph_kernel::forces::{rates, Neighbourhood, Points};
use sph_kernel::scene::ViscosityModel;
use sph_kernel::{Deriv, PlateConfig, Scene, SceneConfig, Sequential, Simulation};
use sph_tests::{still_water, Heap};
use std::collections::HashMap;

const G: f64 = 9.81;
/// The plate's final height: it rises over the first 0.02 s and then stays.
const TOP: f64 = 0.01;
const MOTION: [(f64, f64); 3] = [(0.0, 0.0), (0.02, TOP), (1.0, TOP)];

fn plate_scene() -> SceneConfig<'static> {
    SceneConfig {
        tank_length: 1.2,
        tank_height: 0.6,
        fluid_x1: 1.2,
        g: G,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.4,
            motion: &MOTION,
        }),
        ..still_water(0.01)
    }
}

/// Runs `f` on the plate scene after the plate has stopped (t > 0.04 s), with the Tait B.
fn after_the_rise(f: impl FnOnce(&Simulation<'_, f64>, f64)) {
    let scene = Scene::<f64>::new(&plate_scene()).unwrap();
    let b = scene.eos.b;
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    while sim.time() < 0.04 {
        sim.step(&Sequential).unwrap();
    }
    f(&sim, b);
}

#[test]
fn ghosts_below_the_bed_and_the_plate_carry_the_hydrostatic_pressure() {
    // The fluid has moved on since the ghosts were made, but a ghost across a tank wall
    // (x < 0 or x > length, at its particle's height) carries its particle's P_a, rho_a and
    // y_a unchanged; the other ghosts of the same particle below a horizontal wall (the bed,
    // or the plate's top left of x = 0.4) must carry P_a + rho_a g (y_a - y_g).
    after_the_rise(|sim, b| {
        let g = sim.boundary();
        let length = sim.scene().length;
        let mut of_particle: HashMap<u32, Vec<usize>> = HashMap::new();
        for k in 0..g.x.len() {
            of_particle.entry(g.id[k]).or_default().push(k);
        }
        let level = |x_a: f64| if x_a < 0.4 { TOP } else { 0.0 };
        let (mut checked, mut particles) = (0, 0);
        for ks in of_particle.values() {
            let wall = ks.iter().copied().find(|&k| {
                let x_a = if g.x[k] < 0.0 {
                    -g.x[k]
                } else {
                    2.0 * length - g.x[k]
                };
                (g.x[k] < 0.0 || g.x[k] > length) && g.y[k] >= level(x_a)
            });
            let Some(r) = wall else { continue };
            let (p_a, rho_a, y_a) = (g.p[r], g.rho[r], g.y[r]);
            particles += 1;
            for &k in ks.iter().filter(|&&k| g.y[k] < y_a) {
                let dy = y_a - g.y[k];
                let expected = p_a + rho_a * G * dy;
                let tol = 1e-12 * expected.abs().max(b * 1e-3);
                assert!(
                    (g.p[k] - expected).abs() <= tol,
                    "ghost ({}, {}) of a particle at height {y_a}: P {} against \
                     P_a + rho_a g dy = {expected} (P_a {p_a})",
                    g.x[k],
                    g.y[k],
                    g.p[k]
                );
                // Its density gives that pressure under P = B ((rho/rho0)^7 - 1).
                let p_of_rho = b * ((g.rho[k] / 1000.0).powi(7) - 1.0);
                assert!(
                    (p_of_rho - expected).abs() < 1e-8 * b,
                    "ghost ({}, {}): density {} gives P {p_of_rho}, not {expected}",
                    g.x[k],
                    g.y[k],
                    g.rho[k]
                );
                checked += 1;
            }
        }
        // 2h = 0.03 m, dx = 0.01 m: about 3 x 3 particles in each bottom corner (over the
        // plate at the left wall, over the bed at the right one), each with a bottom and a
        // corner ghost.
        println!(
            "{checked} ghosts below a wall checked, of {particles} particles near a tank wall"
        );
        assert!(checked >= 24, "only {checked} ghosts checked");
    });
}

/// The rates of all fluid particles for the neighbourhood `nb` (continuity and pressure).
fn all_rates(nb: &Neighbourhood<'_, f64>) -> Vec<Deriv<f64>> {
    let mut out = vec![Deriv::ZERO; nb.fluid.x.len()];
    rates(
        nb,
        sph_kernel::VectorPath::best(),
        ViscosityModel::None,
        false,
        &mut out,
        (&mut [], &mut []),
    );
    out
}

#[test]
fn a_tagged_ghost_is_seen_by_its_own_region_only() {
    after_the_rise(|sim, _| {
        let nb = &sim.neighbourhood();
        let base = all_rates(nb);
        let tags = [region::TOP, region::RIGHT_FACE, region::RIGHT_DIAG];
        for tag in tags {
            // 10 kPa more on every ghost of this tag (a few times the hydrostatic pressure).
            let p: Vec<f64> = (0..nb.bnd.p.len())
                .map(|k| nb.bnd.p[k] + if nb.bnd_tag[k] == tag { 1e4 } else { 0.0 })
                .collect();
            let seen = nb.bnd_tag.iter().filter(|&&t| t == tag).count();
            assert!(seen > 0, "no ghost of tag {tag}");
            let moved = Neighbourhood {
                bnd: Points { p: &p, ..nb.bnd },
                ..*nb
            };
            let after = all_rates(&moved);
            let mut changed = 0;
            for (s, (a, b)) in base.iter().zip(&after).enumerate() {
                let scale = a.ax.hypot(a.ay).max(1.0);
                let differs = (a.ax - b.ax).abs() > 1e-12 * scale
                    || (a.ay - b.ay).abs() > 1e-12 * scale
                    || (a.drho - b.drho).abs() > 1e-12 * a.drho.abs().max(1.0);
                let reg = nb.region[s];
                if reg == tag {
                    changed += differs as usize;
                } else {
                    assert!(
                        !differs,
                        "particle {s} of region {reg} at ({}, {}) sees ghosts of region {tag}",
                        nb.fluid.x[s], nb.fluid.y[s]
                    );
                }
            }
            println!("tag {tag}: {seen} ghosts, {changed} particles of the region see them");
            assert!(changed > 0, "no particle of region {tag} sees its ghosts");
        }
    });
}
