//! A few steps of a tiny arbitrary scene: see README.md.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sph_fuzz::step::{run_case, Input};

fuzz_target!(|input: Input| {
    let case = input.decode();
    if let Err(msg) = run_case(&case) {
        panic!("step invariant violated: {msg}\ncase: {case:?}");
    }
});
