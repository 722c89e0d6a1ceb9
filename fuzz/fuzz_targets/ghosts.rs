//! Ghost particles and plate-edge regions (SPEC 2.1-2.2): see README.md.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sph_fuzz::ghosts::{check_case, Input};

fuzz_target!(|input: Input| {
    let case = input.decode();
    if let Err(msg) = check_case(&case) {
        panic!("ghost invariant violated: {msg}");
    }
});
