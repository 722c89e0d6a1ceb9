//! The kernel's errors as `core::error::Error`: a rejected checkpoint names its reason in words
//! and keeps it as the source (a test beside the crate, so the kernel itself stays without std).

use sph_kernel::{CheckpointError, Error, Quantity};

#[test]
fn a_rejected_checkpoint_names_its_reason_and_keeps_it_as_the_source() {
    let e = Error::Checkpoint(CheckpointError::Particles);
    assert_eq!(
        e.to_string(),
        "checkpoint rejected: written for another particle count (another scene)"
    );
    let source = core::error::Error::source(&e).expect("a checkpoint error has a source");
    assert_eq!(source.to_string(), CheckpointError::Particles.to_string());
    let numerical = Error::Numerical {
        step: 1,
        time: 0.0,
        particle: 0,
        quantity: Quantity::Density,
        value: f64::NAN,
    };
    assert!(core::error::Error::source(&numerical).is_none());
}
