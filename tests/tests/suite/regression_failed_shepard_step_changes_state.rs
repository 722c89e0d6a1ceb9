//! Found by the `step` target (the "an `Err` leaves the state unchanged" check, on the
//! `visit_state` bytes).
//!
//! On a Shepard step (`step > 0 && step % shepard_period == 0`), `Simulation::step` writes the
//! filtered densities into the fluid state (`shepard()` sets `fluid.rho`) before the time step
//! and the update are checked. When the update then fails (`Numerical`: density out of bounds,
//! or `LeftDomain`), the step returns `Err` but the fluid densities are the filtered ones: the
//! "last good state" that the host reports (state hash, final output) is no state the run ever
//! had, and a retry from it is not the step that failed. The kernel's contract (simulation/mod.rs
//! module doc): "A step that fails ... returns an error and leaves the state as it was before
//! the step".
//!
//! Expected: `visit_state` bytes identical before and after a failed step (filter into scratch,
//! e.g. the derivative buffer, and commit the filtered densities only in the update's write
//! pass).

use sph_kernel::{Buffers, Deriv, Error, Scene, SceneConfig, Sequential, Simulation, WallMethod};

fn state(sim: &Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.visit_state(|b| v.extend_from_slice(b));
    v
}

fn checkpoint(sim: &Simulation<'_, f64>) -> Vec<u8> {
    let mut v = Vec::new();
    sim.write_checkpoint(|b| v.extend_from_slice(b));
    v
}

/// Runs `config` until its first error; returns (step that failed, state before, state after).
fn first_failure(
    config: &SceneConfig<'_>,
    max_steps: u32,
    state: fn(&Simulation<'_, f64>) -> Vec<u8>,
) -> Option<(u64, Vec<u8>, Vec<u8>)> {
    let scene = Scene::<f64>::new(config).unwrap();
    let s = scene.sizes;
    let mut reals = vec![0.0; s.reals()];
    let mut u32s = vec![0; s.u32s()];
    let mut u8s = vec![0; s.u8s()];
    let mut deriv = vec![Deriv::ZERO; s.derivs()];
    let b = Buffers::split(&mut reals, &mut u32s, &mut u8s, &mut deriv, s).unwrap();
    let mut sim = Simulation::new(scene, b).unwrap();
    for _ in 0..max_steps {
        let before = state(&sim);
        let n = sim.steps();
        match sim.step(&Sequential) {
            Ok(_) => {}
            Err(e) => {
                assert!(
                    matches!(e, Error::Numerical { .. } | Error::LeftDomain { .. }),
                    "{e}"
                );
                return Some((n, before, state(&sim)));
            }
        }
    }
    None
}

/// Scans for a failing Shepard step and compares `snap` before and after it.
fn scan(snap: fn(&Simulation<'_, f64>) -> Vec<u8>, what: &str, min_step: u64) {
    // A still tank, Shepard filter on every step after the first, and an upper density bound
    // just above the densest particle of the hydrostatic start: the run fails within a few
    // steps, on a filtered step. The scan looks for the first bound at which that happens.
    let (dx, depth, g) = (0.05_f64, 0.2_f64, 9.81_f64);
    let c_s = 10.0 * (g * depth).sqrt();
    let rho_bed = (1.0 + 7.0 * g * (depth - 0.5 * dx) / (c_s * c_s)).powf(1.0 / 7.0);
    let mut found = None;
    'scan: for walls in [WallMethod::Ghost, WallMethod::Dummy] {
        for k in 1..=400 {
            let hi = rho_bed * (1.0 + k as f64 * 1e-6);
            let config = SceneConfig {
                dx,
                tank_length: 0.6,
                fluid_x1: 0.6,
                depth,
                shepard_period: Some(1),
                walls,
                density_bounds: (0.8, hi),
                ..SceneConfig::default()
            };
            if let Some((step, before, after)) = first_failure(&config, 60, snap) {
                if step >= min_step {
                    found = Some((walls, hi, step, before, after));
                    break 'scan;
                }
            }
        }
    }
    let (walls, hi, step, before, after) = found.expect("no failing Shepard step found");
    assert!(
        before == after,
        "{walls:?} walls, density bounds (0.8, {hi}): step {step} (a Shepard step) failed but \
         changed the {what} ({} of {} bytes differ, the first at byte {:?})",
        before.iter().zip(&after).filter(|(a, b)| a != b).count(),
        before.len(),
        before.iter().zip(&after).position(|(a, b)| a != b)
    );
}

#[test]
fn failed_shepard_step_changes_state() {
    scan(state, "state (visit_state)", 1);
}

/// The stricter form: the whole checkpoint (which also holds the Verlet history `prev.rho`)
/// is unchanged by a failed Shepard step. The kernel parks the unfiltered density in
/// `prev.rho` (dead on a filtered step, an Euler step), so a failed filtered step leaves
/// `prev.rho` changed; the checkpoint writes that dead field as the density before a filtered
/// step, so its bytes are the same (this test fails if it writes `prev.rho` as it is).
#[test]
fn failed_shepard_step_keeps_checkpoint() {
    // At step 1 the densities have not changed yet (all velocities are zero at step 0), so
    // look for a failure from step 2 on.
    scan(checkpoint, "checkpoint", 2);
}
