//! include/sph.h is what cbindgen makes of src/lib.rs: a change of the ABI without the header
//! fails here. `SPH_BLESS=1 cargo test -p sph-capi --test header` rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen reads src/lib.rs")
        .write(&mut generated);
    let path = dir.join("include/sph.h");
    match std::env::var("SPH_BLESS").as_deref() {
        Ok("1") => std::fs::write(&path, &generated).unwrap(),
        Ok(other) => panic!("SPH_BLESS={other}: expected SPH_BLESS=1 to rewrite include/sph.h"),
        Err(_) => {}
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/sph.h differs from what cbindgen generates from src/lib.rs: regenerate it with \
         SPH_BLESS=1 cargo test -p sph-capi --test header and commit it"
    );
}
