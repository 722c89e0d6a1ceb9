//! Bit-exact golden files: `tests/golden/*.golden` hold the state hash, the exact final state
//! (hex bits of every field of every particle) and the gauge series of small scenes over a fixed
//! number of steps. A mismatch names the first particle and field that differ and the distance
//! in ULPs.
//!
//! Golden files change only by an explicit command, and the commit must say why:
//! `SPH_BLESS=1 cargo test --release -p sph-tests --test golden` (exactly `1`: any other value
//! fails the test). Each file blessed is named on stdout as created, rewritten or unchanged;
//! `.ci/run` refuses to run with `SPH_BLESS` set and fails if `tests/golden` changed.
//!
//! `.ci/run` runs this test in the release build, in the debug build and in a release build with
//! `-C target-cpu=native`: all three must give the same bits.

use sph_kernel::{Checked, PlateConfig, Real, Scene, SceneConfig, Sequential};
use sph_tests::{still_water, vector_paths, Heap};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

fn golden_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/golden"))
}

/// The plate record of `cases/plate_displacement.csv`.
fn motion() -> Vec<(f64, f64)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/plate_displacement.csv"
    );
    sph_host::case::read_motion_csv(path, &std::fs::read_to_string(path).unwrap()).unwrap()
}

const GAUGES: [f64; 3] = [0.6, 0.9, 1.3];

/// Runs `cfg` for `steps` steps on vector path `path` and renders the golden text.
fn render<R: Real>(name: &str, cfg: &SceneConfig<'_>, steps: u64, path: Checked) -> String {
    let scene = Scene::<R>::new(cfg).unwrap();
    let mut heap = Heap::for_scene(&scene);
    let mut sim = heap.simulation(scene);
    sim.set_vector_path(path);
    let mut gauges = String::new();
    for _ in 0..steps {
        sim.step(&Sequential).unwrap();
        if let Some(s) = sim.gauge_sample() {
            let _ = write!(gauges, "{}", hex(s.t));
            for y in &s.y {
                let _ = write!(gauges, " {}", hex(*y));
            }
            gauges.push('\n');
        }
    }
    let mut out = String::new();
    let _ = writeln!(out, "# sph golden file. Regenerate only with SPH_BLESS=1 cargo test --release -p sph-tests --test golden,");
    let _ = writeln!(
        out,
        "# and say why in the commit. Values are the hex bits of the {} fields.",
        R::NAME
    );
    let _ = writeln!(out, "scene {name}");
    let _ = writeln!(out, "precision {}", R::NAME);
    let _ = writeln!(out, "steps {}", sim.steps());
    let _ = writeln!(out, "state_hash {}", sph_host::run::state_hash(&sim));
    let _ = writeln!(out, "t {}", hex(sim.time()));
    let f = sim.fluid();
    let _ = writeln!(out, "particles {} fields x y vx vy rho", sim.n_fluid());
    // By particle number (the kernel stores the fluid in cell order).
    for (i, s) in sph_host::run::id_order(f.id).into_iter().enumerate() {
        let s = s as usize;
        let _ = writeln!(
            out,
            "{i} {} {} {} {} {}",
            hex(f.x[s]),
            hex(f.y[s]),
            hex(f.vx[s]),
            hex(f.vy[s]),
            hex(f.rho[s])
        );
    }
    let _ = writeln!(out, "gauges t y...");
    out.push_str(&gauges);
    out
}

fn hex<R: Real>(v: R) -> String {
    let mut b = [0u8; 16];
    v.write_le_bytes(&mut b);
    let mut bits = 0u64;
    for (k, byte) in b[..R::BYTES].iter().enumerate() {
        bits |= (*byte as u64) << (8 * k);
    }
    format!("{bits:0w$x}", w = 2 * R::BYTES)
}

/// Distance in ULPs between two same-width IEEE values given as hex bits.
fn ulps(a: &str, b: &str) -> u64 {
    let (x, y) = (
        u64::from_str_radix(a, 16).unwrap(),
        u64::from_str_radix(b, 16).unwrap(),
    );
    let width = a.len() * 4;
    let key = |v: u64| -> i128 {
        let sign = 1u64 << (width - 1);
        if v & sign != 0 {
            -((v & !sign) as i128)
        } else {
            v as i128
        }
    };
    (key(x) - key(y)).unsigned_abs() as u64
}

/// Whether to rewrite the golden files: `SPH_BLESS=1` exactly. Any other value (`0`, empty,
/// `yes`) is an error rather than a silent bless or a silent compare.
fn bless() -> bool {
    match std::env::var_os("SPH_BLESS") {
        None => false,
        Some(v) if v == "1" => true,
        Some(v) => {
            panic!("SPH_BLESS={v:?}: set SPH_BLESS=1 to rewrite the golden files, or unset it")
        }
    }
}

/// Runs `render` on every vector path this CPU has (`sph_tests::vector_paths` names those it
/// has not, and fails on one that `SPH_REQUIRE_PATHS` names) and compares each with the
/// stored file; a bless writes the scalar path's text and requires the others to equal it.
fn check(name: &str, render: impl Fn(Checked) -> String) {
    let scalar = render(Checked::SCALAR);
    for path in vector_paths(name).into_iter().skip(1) {
        let p = path.path();
        let out = render(path);
        if bless() {
            assert!(
                out == scalar,
                "{name}: path {} differs from the scalar path",
                p.name()
            );
        } else {
            compare(&format!("{name} on path {}", p.name()), name, out);
        }
    }
    compare(&format!("{name} on path scalar"), name, scalar);
}

/// Compares with the stored file `name.golden` (or blesses it); on a mismatch, names the
/// first differing line, particle and field, and the ULP distance.
fn compare(what: &str, name: &str, actual: String) {
    let path = golden_dir().join(format!("{name}.golden"));
    if bless() {
        let before = std::fs::read_to_string(&path).ok();
        std::fs::write(&path, &actual).unwrap();
        let what = match before {
            Some(b) if b == actual => "unchanged",
            Some(_) => "rewritten",
            None => "created",
        };
        // Straight to stdout, past the test harness's capture: a bless is never silent.
        let _ = writeln!(
            std::io::stdout().lock(),
            "SPH_BLESS: {what} {}",
            path.display()
        );
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; create it with SPH_BLESS=1", path.display()));
    if expected == actual {
        return;
    }
    let fields = ["index", "x", "y", "vx", "vy", "rho"];
    for (k, (e, a)) in expected.lines().zip(actual.lines()).enumerate() {
        if e == a {
            continue;
        }
        let (ew, aw): (Vec<&str>, Vec<&str>) = (e.split(' ').collect(), a.split(' ').collect());
        if ew.len() == 6 && aw.len() == 6 && ew[0] == aw[0] && ew[0].parse::<usize>().is_ok() {
            let j = (1..6).find(|&j| ew[j] != aw[j]).unwrap();
            panic!(
                "{what}: first difference at particle {}, field {}: expected {} got {} ({} ULPs); line {} of {}",
                ew[0], fields[j], ew[j], aw[j], ulps(ew[j], aw[j]), k + 1, path.display()
            );
        }
        panic!(
            "{what}: line {} of {} differs:\n  expected: {e}\n  actual:   {a}",
            k + 1,
            path.display()
        );
    }
    panic!(
        "{what}: {} has {} lines, the run gives {}",
        path.display(),
        expected.lines().count(),
        actual.lines().count()
    );
}

#[test]
fn still_water_f64_golden() {
    check("still_water_f64", |path| {
        render::<f64>(
            "still_water dx 0.025, 300 steps",
            &still_water(0.025),
            300,
            path,
        )
    });
}

#[test]
fn still_water_f32_golden() {
    check("still_water_f32", |path| {
        render::<f32>(
            "still_water dx 0.025, 300 steps",
            &still_water(0.025),
            300,
            path,
        )
    });
}

#[test]
fn still_water_fixed_golden() {
    check("still_water_fixed", |path| {
        render::<sph_kernel::Fx>(
            "still_water dx 0.025, 300 steps",
            &still_water(0.025),
            300,
            path,
        )
    });
}

#[test]
fn fault_rupture_f64_golden() {
    let m = motion();
    let cfg = SceneConfig {
        tank_length: 2.0,
        fluid_x1: 2.0,
        dx: 0.03,
        plate: Some(PlateConfig {
            x0: 0.0,
            x1: 0.6,
            motion: &m,
        }),
        gauges: &GAUGES,
        ..still_water(0.03)
    };
    // 2,700 steps reach t = 1.4 s: the plate has risen and the wave passes the gauges.
    check("fault_rupture_f64", |path| {
        render::<f64>(
            "fault_rupture 2 m tank, dx 0.03, 2700 steps",
            &cfg,
            2700,
            path,
        )
    });
}

#[test]
fn dam_break_f64_golden() {
    // cases/dam_break.toml at dx 0.05: the column collapses and the front runs along the bed.
    let cfg = SceneConfig {
        tank_length: 4.0,
        tank_height: 3.0,
        fluid_x1: 1.0,
        depth: 2.0,
        c_s: Some(62.64),
        viscosity: sph_kernel::Viscosity::Artificial { alpha: 0.02 },
        xsph_eps: None,
        shepard_period: Some(30),
        ..still_water(0.05)
    };
    check("dam_break_f64", |path| {
        render::<f64>("dam_break dx 0.05, 600 steps", &cfg, 600, path)
    });
}

#[test]
fn ulp_distance_is_what_it_says() {
    assert_eq!(
        ulps(&hex(1.0_f64), &hex(f64::from_bits(1.0_f64.to_bits() + 3))),
        3
    );
    assert_eq!(ulps(&hex(0.0_f64), &hex(-0.0_f64)), 0);
    assert_eq!(
        ulps(&hex(1.0_f32), &hex(f32::from_bits(1.0_f32.to_bits() - 1))),
        1
    );
}
