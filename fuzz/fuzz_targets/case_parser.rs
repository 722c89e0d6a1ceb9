//! Case files, `--set` overrides and motion CSVs: see README.md.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(msg) = sph_fuzz::case::check(data) {
        panic!("case parser invariant violated: {msg}");
    }
});
