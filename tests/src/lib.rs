//! Helpers shared by the integration tests: run a scene on heap buffers and look at the state.

use sph_host::run::HostStore;
use std::io::Write as _;

use sph_kernel::{Checked, Error, Executor, Real, Scene, SceneConfig, Simulation, VectorPath};

/// Heap storage for a scene's buffers (the host's `HostStore`).
pub struct Heap<R>(HostStore<R>);

impl<R: Real> Heap<R> {
    /// Storage sized for `scene`.
    pub fn for_scene(scene: &Scene<R>) -> Self {
        Heap(HostStore::for_scene(scene))
    }

    /// A simulation of `scene` over this storage.
    pub fn simulation(&mut self, scene: Scene<R>) -> Simulation<'_, R> {
        self.0
            .simulation(scene)
            .expect("buffers sized for the scene")
    }
}

/// Runs `config` until `t_end` \[s\] or `max_steps`, calling `each` after every step.
pub fn run<R: Real, E: Executor>(
    config: &SceneConfig<'_>,
    t_end: f64,
    max_steps: u64,
    exec: &E,
    mut each: impl FnMut(&Simulation<'_, R>),
) -> Result<(u64, Vec<u8>), Error> {
    let scene = Scene::<R>::new(config)?;
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    let t_end = R::from_f64(t_end);
    while sim.time() < t_end && sim.steps() < max_steps {
        sim.step(exec)?;
        each(&sim);
    }
    let mut bytes = Vec::new();
    sim.visit_state(|b| bytes.extend_from_slice(b));
    Ok((sim.steps(), bytes))
}

/// The environment variable that lists the vector paths a run must test (comma-separated
/// names, e.g. `avx512,avx2`): one this CPU lacks fails the test instead of being skipped.
pub const REQUIRE_PATHS: &str = "SPH_REQUIRE_PATHS";

/// The paths named in [`REQUIRE_PATHS`] (none when it is unset or empty); a name that is no
/// path fails the test, naming the valid ones.
pub fn required_paths() -> Vec<VectorPath> {
    let Some(list) = std::env::var_os(REQUIRE_PATHS) else {
        return Vec::new();
    };
    let list = list.to_string_lossy().into_owned();
    list.split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .map(|n| {
            VectorPath::from_name(n).unwrap_or_else(|| {
                let names: Vec<_> = VectorPath::ALL.map(VectorPath::name).into();
                panic!(
                    "{REQUIRE_PATHS}={list:?}: {n:?} is not a vector path (expected a \
                     comma-separated list of {})",
                    names.join(", ")
                )
            })
        })
        .collect()
}

/// The vector paths this CPU can run, the scalar reference first (`VectorPath::ALL` order).
/// Says on stdout, past the test harness's capture, which paths `what` runs and which it
/// skips; a skipped path that [`REQUIRE_PATHS`] names fails the test.
pub fn vector_paths(what: &str) -> Vec<Checked> {
    let required = required_paths();
    let (mut ran, mut skipped) = (Vec::new(), Vec::new());
    for p in VectorPath::ALL {
        match p.check() {
            Some(c) => ran.push(c),
            None => skipped.push(p),
        }
    }
    let names = |v: &mut dyn Iterator<Item = VectorPath>| {
        v.map(VectorPath::name).collect::<Vec<_>>().join(", ")
    };
    let line = format!(
        "vector paths of {what}: ran {}; skipped (not on this CPU) {}",
        names(&mut ran.iter().map(|c| c.path())),
        if skipped.is_empty() {
            "none".to_string()
        } else {
            names(&mut skipped.iter().copied())
        }
    );
    let _ = writeln!(std::io::stdout().lock(), "{line}");
    let missing: Vec<_> = skipped
        .into_iter()
        .filter(|p| required.contains(p))
        .collect();
    assert!(
        missing.is_empty(),
        "{what}: {REQUIRE_PATHS} requires {}, which this CPU cannot run",
        names(&mut missing.into_iter())
    );
    ran
}

/// The still-water tank of `cases/still_water.toml` at spacing `dx`.
pub fn still_water(dx: f64) -> SceneConfig<'static> {
    SceneConfig {
        dx,
        h_over_dx: 1.5,
        ..SceneConfig::default()
    }
}

/// The workspace root (the folder that holds `cases/`).
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The shipped case files (`<workspace>/cases`).
pub fn cases_dir() -> std::path::PathBuf {
    workspace_root().join("cases")
}

/// The `sph` binary of the profile these tests run under, built once per test binary (by
/// `cargo build`, so a test that runs the command line always runs the current code).
///
/// It is built as `cargo test --workspace` builds it (`cargo test --workspace --no-run`:
/// sph-host's own integration test asks for the binary), with the features of the whole
/// workspace. Under `cargo test --workspace` that build is already done and costs a second;
/// `cargo build -p sph-host --bin sph` would unify fewer features and compile the host again.
pub fn sph_binary() -> &'static std::path::Path {
    use std::path::{Path, PathBuf};
    use std::process::Command;
    static BIN: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BIN.get_or_init(|| {
        let mut cmd = Command::new(env!("CARGO"));
        cmd.current_dir(workspace_root())
            .args(["test", "--quiet", "--workspace", "--no-run"]);
        if !cfg!(debug_assertions) {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("cargo runs");
        assert!(
            status.success(),
            "cargo test --workspace --no-run failed: {status}"
        );
        // A test binary is target/<profile>/deps/NAME-<hash>; sph is in target/<profile>.
        let exe = std::env::current_exe().expect("test binary path");
        let dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("target/<profile>/deps");
        let bin = dir.join(format!("sph{}", std::env::consts::EXE_SUFFIX));
        assert!(bin.is_file(), "no sph binary at {}", bin.display());
        bin
    })
}

/// A sweep table read with the `csv` crate (quoted cells whole), without its timing columns
/// (`wall_s`, `particle_steps_per_s`), which differ from run to run.
pub fn untimed(path: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<Vec<String>> = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes())
        .records()
        .map(|r| {
            let r = r.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            r.iter().map(str::to_string).collect()
        })
        .collect();
    let keep: Vec<usize> = (0..rows[0].len())
        .filter(|&i| rows[0][i] != "wall_s" && rows[0][i] != "particle_steps_per_s")
        .collect();
    rows.iter()
        .map(|r| keep.iter().map(|&i| r[i].clone()).collect())
        .collect()
}

/// Waits for `child`, polling every `poll`; after `timeout` kills it and returns `None`, so
/// that a run that should end fails its test instead of hanging it.
pub fn wait_or_kill(
    child: &mut std::process::Child,
    start: std::time::Instant,
    timeout: std::time::Duration,
    poll: std::time::Duration,
) -> Option<std::process::ExitStatus> {
    loop {
        if let Some(s) = child.try_wait().expect("the child can be waited for") {
            return Some(s);
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(poll);
    }
}
