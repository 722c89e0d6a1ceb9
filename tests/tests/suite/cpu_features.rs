//! The CPU check of the vector paths (`sph_kernel::simd::CpuWords`) tests every feature the
//! paths' `#[target_feature]` functions enable or imply: the list is compared with what the
//! pinned rustc says those `enable` strings turn on, with the strings in `simd.rs` itself, and
//! with the standard library's own detection on the CPU that runs the test.

use std::collections::BTreeSet;
use std::process::Command;

use sph_kernel::simd::{CpuWords, CpuidWord};
use sph_kernel::VectorPath;
use sph_tests::workspace_root;

/// The target features rustc turns on for `-C target-feature=+a,+b,...` on the host target
/// (the toolchain of `rust-toolchain.toml`: run from the workspace).
fn rustc_features(enable: &[&str]) -> BTreeSet<String> {
    let flags: Vec<String> = enable
        .iter()
        .flat_map(|e| e.split(','))
        .map(|f| format!("+{f}"))
        .collect();
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(&rustc)
        .current_dir(workspace_root())
        .args(["--print", "cfg", "-C"])
        .arg(format!("target-feature={}", flags.join(",")))
        .output()
        .unwrap_or_else(|e| panic!("{rustc} --print cfg: {e}"));
    assert!(out.status.success(), "{rustc} --print cfg failed: {out:?}");
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("target_feature=\""))
        .map(|f| f.trim_end_matches('"').to_string())
        .collect()
}

fn required(p: VectorPath) -> BTreeSet<String> {
    p.requires().iter().map(|f| f.name.to_string()).collect()
}

#[test]
fn the_check_covers_every_feature_rustc_enables_for_a_path() {
    for p in VectorPath::ALL {
        if p == VectorPath::Scalar {
            assert!(p.requires().is_empty() && p.enables().is_empty());
            continue;
        }
        let implied = rustc_features(p.enables());
        assert_eq!(
            required(p),
            implied,
            "path {}: the features its functions enable or imply ({:?}) are not the ones the \
             CPU check tests",
            p.name(),
            p.enables()
        );
    }
}

#[test]
fn every_target_feature_attribute_of_the_vector_module_is_a_paths() {
    let path = workspace_root().join("sph-kernel/src/simd.rs");
    let src = std::fs::read_to_string(&path).unwrap();
    let known: BTreeSet<&str> = VectorPath::ALL
        .iter()
        .flat_map(|p| p.enables().iter().copied())
        .collect();
    let mut found = 0;
    for (k, line) in src.lines().enumerate() {
        let Some(rest) = line.trim().strip_prefix("#[target_feature(enable = \"") else {
            continue;
        };
        let enable = rest.split('"').next().unwrap();
        found += 1;
        assert!(
            known.contains(enable),
            "{}:{}: #[target_feature(enable = {enable:?})] is not among the enable strings of \
             any path ({known:?}): the CPU check would not test its features",
            path.display(),
            k + 1
        );
    }
    assert!(
        found >= 2,
        "no #[target_feature] functions found in {}",
        path.display()
    );
}

/// The CPUID bits the kernel reads agree, feature by feature, with the standard library's
/// detection (which tests the OS state its own way).
#[cfg(target_arch = "x86_64")]
#[test]
fn the_cpu_words_agree_with_std_detection() {
    let w = CpuWords::read();
    let std_has = |name: &str| -> bool {
        match name {
            "fxsr" => std::arch::is_x86_feature_detected!("fxsr"),
            "sse" => std::arch::is_x86_feature_detected!("sse"),
            "sse2" => std::arch::is_x86_feature_detected!("sse2"),
            "sse3" => std::arch::is_x86_feature_detected!("sse3"),
            "ssse3" => std::arch::is_x86_feature_detected!("ssse3"),
            "sse4.1" => std::arch::is_x86_feature_detected!("sse4.1"),
            "sse4.2" => std::arch::is_x86_feature_detected!("sse4.2"),
            "popcnt" => std::arch::is_x86_feature_detected!("popcnt"),
            "avx" => std::arch::is_x86_feature_detected!("avx"),
            "avx2" => std::arch::is_x86_feature_detected!("avx2"),
            "fma" => std::arch::is_x86_feature_detected!("fma"),
            "f16c" => std::arch::is_x86_feature_detected!("f16c"),
            "avx512f" => std::arch::is_x86_feature_detected!("avx512f"),
            other => panic!("no std detection for {other}"),
        }
    };
    let os_avx = w.xcr0 & 0b110 == 0b110;
    let os_avx512 = w.xcr0 & 0b1110_0110 == 0b1110_0110;
    for f in VectorPath::Avx512.requires() {
        let word = match f.word {
            CpuidWord::Leaf1Ecx => w.leaf1_ecx,
            CpuidWord::Leaf1Edx => w.leaf1_edx,
            CpuidWord::Leaf7Ebx => w.leaf7_ebx,
        };
        let cpu = word & (1 << f.bit) != 0;
        // std reports the AVX family only when the OS saves its registers too.
        let kernel = match f.name {
            "avx" | "avx2" | "fma" | "f16c" => cpu && os_avx,
            "avx512f" => cpu && os_avx512,
            _ => cpu,
        };
        assert_eq!(kernel, std_has(f.name), "{}: {w:x?}", f.name);
    }
    for p in VectorPath::ALL {
        let expect = p.requires().iter().all(|f| std_has(f.name));
        assert_eq!(w.allow(p), expect, "path {}: {w:x?}", p.name());
        assert_eq!(p.check().is_some(), expect, "path {}", p.name());
    }
}
