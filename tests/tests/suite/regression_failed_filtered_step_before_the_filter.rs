//! Found in review. On a step that is due to run the Shepard filter, the step can
//! fail before the filter has run (step 2, the boundary points: more ghosts than the buffer
//! holds, or a ghost outside the grid). `Simulation::step` then put back "the unfiltered
//! density" anyway: a stale copy from the last filtered step (a separate array) or, once
//! Verlet kept it in its previous-step density, the previous step's density. Either way the
//! failed step changed the state, against the contract "a step that fails leaves the state as
//! it was".
//!
//! Expected: the fluid densities (the whole `visit_state` byte stream) are unchanged by a
//! filtered step that fails before its filter.

use sph_kernel::error::Buffer;
use sph_kernel::{Error, Scene, SceneConfig, Sequential, Simulation};
use sph_tests::Heap;

fn state(sim: &Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.visit_state(|b| v.extend_from_slice(b));
    v
}

#[test]
fn a_filtered_step_failing_before_its_filter_keeps_the_density() {
    // A deep tank, so that the particles moved into a corner (three ghosts each) overflow the
    // boundary buffer, sized for the walls' bands.
    let cfg = SceneConfig {
        tank_length: 1.0,
        tank_height: 1.0,
        depth: 0.8,
        dx: 0.02,
        ..SceneConfig::default()
    };
    let scene = Scene::<f64>::new(&cfg).unwrap();
    let period = scene.shepard_period.expect("the default scene filters") as u64;
    let capacity = scene.sizes.boundary;
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    // Up to a filtered step, past a Verlet step, so that the previous step's density differs
    // from the density.
    while sim.steps() < 2 * period {
        sim.step(&Sequential).unwrap();
    }
    let n = sim.n_fluid();
    let moved = capacity / 3 + 1;
    assert!(moved < n, "{moved} particles to move, {n} in the scene");
    // The particles numbered 0.. (the bottom rows) into the lower-left corner, each at its own
    // density; the others keep their state.
    let (ids, rho): (Vec<usize>, Vec<f64>) = {
        let f = sim.fluid();
        (0..n)
            .filter(|&s| (f.id[s] as usize) < moved)
            .map(|s| (f.id[s] as usize, f.rho[s]))
            .unzip()
    };
    for (k, (&i, &r)) in ids.iter().zip(&rho).enumerate() {
        let (x, y) = (
            0.002 + 0.0005 * (k % 20) as f64,
            0.002 + 0.0005 * (k / 20) as f64,
        );
        assert!(sim.set_particle(i, x, y, 0.0, 0.0, r));
    }
    // The step sorts the moved particles before it fails (the order is part of the state
    // bytes), so compare the densities by particle number.
    let by_id = |sim: &Simulation<'_, f64>| {
        let f = sim.fluid();
        let mut v = vec![0u64; n];
        for s in 0..n {
            v[f.id[s] as usize] = f.rho[s].to_bits();
        }
        v
    };
    let before = by_id(&sim);
    let err = sim.step(&Sequential).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Capacity {
                buffer: Buffer::Boundary,
                ..
            }
        ),
        "expected the boundary buffer to overflow, got {err:?}"
    );
    assert_eq!(sim.steps(), 2 * period, "the failed step was not committed");
    let after = by_id(&sim);
    let changed = before.iter().zip(&after).filter(|(a, b)| a != b).count();
    assert_eq!(
        changed, 0,
        "a filtered step that failed before its filter changed {changed} of {n} densities"
    );
    // And the byte stream is that of a second attempt's starting point: the same failure.
    let again = state(&sim);
    assert_eq!(sim.step(&Sequential).unwrap_err(), err);
    assert!(state(&sim) == again, "a retry changed the state");
}
