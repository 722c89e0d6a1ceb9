//! Records what built the `sph` binary, for `sph --version` and `case.resolved.toml`: the
//! commit of the sources (`SPH_COMMIT`, `unknown` outside a git checkout) and the compiler
//! (`SPH_RUSTC`, the first line of `rustc --version`). The commit is HEAD's: edits not yet
//! committed are not marked. The golden files are defined per
//! toolchain, so a result names both.

use std::path::Path;
use std::process::Command;

fn output(cmd: &str, args: &[&str]) -> Option<String> {
    let o = Command::new(cmd).args(args).output().ok()?;
    if !o.status.success() {
        return None;
    }
    let s = String::from_utf8(o.stdout).ok()?;
    let s = s.lines().next()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn main() {
    let commit = output("git", &["rev-parse", "--short=7", "HEAD"]);
    let commit = commit.unwrap_or_else(|| "unknown".into());
    // Rebuild when HEAD moves: HEAD itself, the folder of the ref it names (in a worktree,
    // under its own git folder; the folder, because a commit may create the loose ref), and
    // packed refs. Only paths that exist: cargo counts a missing one as changed on every
    // build, which would rebuild the host each time cargo runs (a fresh clone may have no
    // loose ref, a repository no packed-refs).
    let watch = |p: &Path| {
        if p.exists() {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    };
    if let Some(head) = output(
        "git",
        &["rev-parse", "--path-format=absolute", "--git-path", "HEAD"],
    ) {
        watch(Path::new(&head));
        if let Ok(text) = std::fs::read_to_string(&head) {
            if let Some(r) = text.trim().strip_prefix("ref: ") {
                if let Some(p) = output(
                    "git",
                    &["rev-parse", "--path-format=absolute", "--git-path", r],
                ) {
                    if let Some(dir) = Path::new(&p).parent() {
                        watch(dir);
                    }
                }
            }
        }
    }
    if let Some(p) = output(
        "git",
        &["rev-parse", "--path-format=absolute", "--git-common-dir"],
    ) {
        watch(&Path::new(&p).join("packed-refs"));
    }
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let compiler = output(&rustc, &["--version"]).unwrap_or_else(|| "rustc (unknown)".into());
    println!("cargo:rustc-env=SPH_COMMIT={commit}");
    println!("cargo:rustc-env=SPH_RUSTC={compiler}");
    println!("cargo:rerun-if-env-changed=RUSTC");
}
