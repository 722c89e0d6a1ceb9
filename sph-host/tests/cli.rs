//! The `sph` binary as cargo built it for this test run (`CARGO_BIN_EXE_sph`). Having an
//! integration test here also makes `cargo test --workspace` build the binary with the
//! workspace's features, so that the integration tests in `tests/`, which drive the same
//! binary, find it current instead of building it a second time.

use std::process::Command;

#[test]
fn version_names_the_numerics_version_and_the_compiler() {
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("--version")
        .output()
        .expect("sph runs");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    let numerics = format!("numerics {}", sph_kernel::NUMERICS);
    assert!(text.starts_with("sph "), "{text}");
    assert!(text.contains(&numerics), "{text} lacks {numerics}");
    assert!(text.contains("rustc "), "{text}");
}

#[test]
fn cases_lists_every_shipped_case() {
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("cases")
        .output()
        .expect("sph runs");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../cases");
    for e in std::fs::read_dir(dir).expect("cases/") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            assert!(text.contains(&stem), "sph cases omits {stem}:\n{text}");
        }
    }
}
