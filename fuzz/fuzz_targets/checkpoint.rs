//! A fuzzer-edited checkpoint restored whole and in pieces: see README.md.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sph_fuzz::checkpoint::{check_case, Input};

fuzz_target!(|input: Input| {
    let case = input.decode();
    if let Err(msg) = check_case(&case) {
        panic!("checkpoint invariant violated: {msg}\ncase: {case:?}");
    }
});
