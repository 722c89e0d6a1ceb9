//! Neighbour grid against brute force: see README.md.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sph_fuzz::grid::{check_case, Input};

fuzz_target!(|input: Input| {
    let case = input.decode();
    if let Err(msg) = check_case(&case) {
        panic!("grid invariant violated: {msg}");
    }
});
