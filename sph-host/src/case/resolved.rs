//! `case.resolved.toml`: the case exactly as it ran, so that a run can be repeated from its
//! output folder alone (`sph run out/NAME/case.resolved.toml` gives the same state hash).
//!
//! Every key is written with its value after the defaults and the `--set`, `--dx` and
//! `--t-end` overrides were applied; the speed of sound is written even when the case left it
//! to its default (10 sqrt(g D)). The plate's displacement record is copied beside it as
//! `plate_motion.csv` (shortest decimals that read back to the same `f64`). A table
//! `[provenance]` records what produced the run: the `sph` version, the commit of its sources,
//! the compiler, the numeric backend and the pair loop's vector path. The case parser accepts
//! and ignores that table, so the file is a case file like any other.
//!
//! Effects that are off are left out, as in a hand-written case (no `[xsph]`, `[shepard]`,
//! `[plate]` or `[ramp]` table), so that `summary.csv`'s `effects` reads the same.

use crate::case::{Case, CaseKind, Precision};
use crate::error::{IoContext, RunError};
use crate::output::io::write_atomic;
use sph_kernel::{
    DensityDiffusion, DensityFilter, EdgeImage, Integrator, RampWalls, SceneConfig, Viscosity,
    WallMethod,
};
use std::path::Path;
use toml::{Table, Value};

/// The version of the `sph` package.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The commit the binary was built from (short hash; `unknown` outside a git checkout).
pub const COMMIT: &str = env!("SPH_COMMIT");
/// The compiler that built it (`rustc --version`).
pub const COMPILER: &str = env!("SPH_RUSTC");
/// `sph --version`: version, commit and compiler (the golden files are defined per
/// toolchain).
pub const VERSION_LINE: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("SPH_COMMIT"),
    ", ",
    env!("SPH_RUSTC"),
    ")"
);

/// `sph --version` with the kernel's numerics version: version, commit, numerics and compiler.
pub fn version_line() -> &'static str {
    static LINE: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    LINE.get_or_init(|| {
        format!(
            "{VERSION} (commit {COMMIT}, numerics {}, {COMPILER})",
            sph_kernel::NUMERICS
        )
    })
}

/// What made a result, for tables: `sph VERSION (commit COMMIT, numerics N)`.
pub fn made_by() -> String {
    format!(
        "sph {VERSION} (commit {COMMIT}, numerics {})",
        sph_kernel::NUMERICS
    )
}

/// The file name of the resolved case in an output folder.
pub const FILE: &str = "case.resolved.toml";
/// The file name of the copied plate record.
pub const MOTION_FILE: &str = "plate_motion.csv";

/// The speed of sound of a scene \[m/s\]: its `c_s`, or the kernel's default 10 sqrt(g D)
/// computed the same way (a correctly rounded square root, so the same bits).
pub fn speed_of_sound(cfg: &SceneConfig<'_>) -> f64 {
    cfg.c_s.unwrap_or_else(|| 10.0 * (cfg.g * cfg.depth).sqrt())
}

/// `cfg` with its speed of sound written out: a case and its resolved copy give the same
/// configuration (and so the same checkpoint fingerprint).
pub fn with_speed_of_sound<'a>(cfg: &SceneConfig<'a>) -> SceneConfig<'a> {
    SceneConfig {
        c_s: Some(speed_of_sound(cfg)),
        ..*cfg
    }
}

fn table(pairs: Vec<(&str, Value)>) -> Value {
    Value::Table(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

fn floats(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| Value::Float(x)).collect())
}

/// The resolved case as a TOML table (see the module documentation). `motion_file` is the
/// name under which the plate record is stored beside the file.
/// `vector_path` is the pair loop's instruction set, recorded in `[provenance]` (every path
/// gives the same bits).
pub fn resolved_table(
    case: &Case,
    cfg: &SceneConfig<'_>,
    motion_file: &str,
    vector_path: &str,
) -> Table {
    let mut t = Table::new();
    let mut put = |k: &str, v: Value| {
        t.insert(k.to_string(), v);
    };
    put("name", Value::String(case.name.clone()));
    let kind = match case.kind {
        CaseKind::StillWater => "still_water",
        CaseKind::FaultRupture => "fault_rupture",
        CaseKind::DamBreak => "dam_break",
        CaseKind::Generic => "generic",
    };
    put("kind", Value::String(kind.into()));
    put("dx", Value::Float(cfg.dx));
    put("h_over_dx", Value::Float(cfg.h_over_dx));
    put("cfl", Value::Float(cfg.cfl));
    let precision = match case.precision {
        Precision::F64 => "f64",
        Precision::F32 => "f32",
        Precision::Fixed => "fixed",
    };
    put("precision", Value::String(precision.into()));
    put("rho0", Value::Float(cfg.rho0));
    put("gravity", Value::Float(cfg.g));
    put("c_s", Value::Float(speed_of_sound(cfg)));
    put(
        "density_bounds",
        floats(&[cfg.density_bounds.0, cfg.density_bounds.1]),
    );
    numerics(cfg, &mut put);
    walls_plate_ramp(cfg, motion_file, &mut put);
    instruments_and_run(case, cfg, &mut put);
    put(
        "provenance",
        table(
            vec![
                ("version", Value::String(VERSION.into())),
                ("commit", Value::String(COMMIT.into())),
                ("numerics", Value::Integer(sph_kernel::NUMERICS.into())),
                ("compiler", Value::String(COMPILER.into())),
                ("precision", Value::String(precision.into())),
                ("vector_path", Value::String(vector_path.into())),
                ("source", Value::String(case.source.clone())),
            ]
            .into_iter()
            // The preset that filled some of the values above: a record, not a key to apply again
            // (the values are all written out).
            .chain(case.method.map(|m| ("method", Value::String(m.into()))))
            .collect(),
        ),
    );
    t
}

/// The numerics' tables: integrator, viscosity, XSPH, the density filter, density diffusion.
fn numerics(cfg: &SceneConfig<'_>, put: &mut impl FnMut(&str, Value)) {
    let integrator = match cfg.integrator {
        Integrator::Euler => table(vec![("scheme", Value::String("euler".into()))]),
        Integrator::Verlet { euler_every } => table(vec![
            ("scheme", Value::String("verlet".into())),
            ("euler_every", Value::Integer(euler_every.into())),
        ]),
        Integrator::Symplectic => table(vec![("scheme", Value::String("symplectic".into()))]),
    };
    put("integrator", integrator);
    put(
        "tank",
        table(vec![
            ("length", Value::Float(cfg.tank_length)),
            ("height", Value::Float(cfg.tank_height)),
        ]),
    );
    put(
        "fluid",
        table(vec![
            ("x0", Value::Float(cfg.fluid_x0)),
            ("x1", Value::Float(cfg.fluid_x1)),
            ("depth", Value::Float(cfg.depth)),
        ]),
    );
    let viscosity = match cfg.viscosity {
        Viscosity::None => table(vec![("model", Value::String("none".into()))]),
        Viscosity::Laminar { nu } => table(vec![
            ("model", Value::String("laminar".into())),
            ("nu", Value::Float(nu)),
        ]),
        Viscosity::Artificial { alpha } => table(vec![
            ("model", Value::String("artificial".into())),
            ("alpha", Value::Float(alpha)),
        ]),
    };
    put("viscosity", viscosity);
    if let Some(eps) = cfg.xsph_eps {
        put("xsph", table(vec![("eps", Value::Float(eps))]));
    }
    if let Some(p) = cfg.shepard_period {
        let mut t = vec![("period", Value::Integer(p.into()))];
        if cfg.density_filter == DensityFilter::Mls {
            t.push(("method", Value::String("mls".into())));
        }
        put("shepard", table(t));
    }
    let diffusion = match cfg.density_diffusion {
        DensityDiffusion::None => None,
        DensityDiffusion::Molteni { delta } => Some(("molteni", delta)),
        DensityDiffusion::Fourtakas { delta } => Some(("fourtakas", delta)),
    };
    if let Some((model, delta)) = diffusion {
        put(
            "density_diffusion",
            table(vec![
                ("model", Value::String(model.into())),
                ("delta", Value::Float(delta)),
            ]),
        );
    }
}

/// The solid boundaries' tables: walls, the plate and the ramp.
fn walls_plate_ramp(cfg: &SceneConfig<'_>, motion_file: &str, put: &mut impl FnMut(&str, Value)) {
    let method = match cfg.walls {
        WallMethod::Ghost => "ghost",
        WallMethod::Dummy => "dummy",
    };
    let mut walls = vec![
        ("method", Value::String(method.into())),
        (
            "hydrostatic_correction",
            Value::Boolean(cfg.hydrostatic_ghosts),
        ),
    ];
    // Only when on (the resolved file of a case without it reads as before).
    if cfg.edge_bed_regions {
        walls.push(("edge_bed_regions", Value::Boolean(true)));
    }
    if cfg.edge_image == EdgeImage::Chamfer {
        walls.push(("edge_image", Value::String("chamfer".into())));
    }
    put("walls", table(walls));
    if let Some(p) = cfg.plate {
        let mut v = vec![
            ("enabled", Value::Boolean(true)),
            ("x0", Value::Float(p.x0)),
            ("x1", Value::Float(p.x1)),
        ];
        if !p.motion.is_empty() {
            v.push(("motion", Value::String(motion_file.into())));
        }
        put("plate", table(v));
    }
    if let Some(r) = cfg.ramp {
        let walls = match cfg.ramp_walls {
            RampWalls::Dummy => "dummy",
            RampWalls::Mirror => "mirror",
        };
        put(
            "ramp",
            table(vec![
                ("enabled", Value::Boolean(true)),
                ("x0", Value::Float(r.x0)),
                ("height", Value::Float(r.height)),
                ("length", Value::Float(r.length)),
                ("walls", Value::String(walls.into())),
            ]),
        );
    }
}

/// What the run records and how long it runs: gauges, the initial wave, probes, run.
fn instruments_and_run(case: &Case, cfg: &SceneConfig<'_>, put: &mut impl FnMut(&str, Value)) {
    let mut gauges = vec![
        ("x", floats(cfg.gauges)),
        ("interval", Value::Float(cfg.gauge_interval)),
    ];
    // The level and the detector always: gauges.csv's columns are eta against this level.
    gauges.push(("level", Value::String(case.gauge_level.name().into())));
    gauges.push(("detector", Value::String(case.gauge_detector.name().into())));
    put("gauges", table(gauges));
    if let Some(w) = &case.initial {
        put(
            "initial",
            table(vec![
                ("wave", Value::String("solitary".into())),
                ("amplitude", Value::Float(w.amplitude)),
                ("x0", Value::Float(w.x0)),
            ]),
        );
    }
    if let Some(p) = &case.probes {
        let points = p
            .points
            .iter()
            .map(|&(x, y)| floats(&[x, y]))
            .collect::<Vec<_>>();
        put(
            "probes",
            table(vec![
                ("points", Value::Array(points)),
                ("forces", Value::Boolean(p.forces)),
                ("interval", Value::Float(p.interval)),
            ]),
        );
    }
    let mut run = vec![
        ("t_end", Value::Float(case.t_end)),
        ("snapshots", floats(&case.listed_snapshots)),
    ];
    if let Some(every) = case.snapshot_every {
        run.push(("snapshot_every", Value::Float(every)));
    }
    if let Some(m) = case.max_steps {
        // TOML integers are i64; a larger limit is no limit in practice.
        run.push(("max_steps", Value::Integer(m.min(i64::MAX as u64) as i64)));
    }
    put("run", table(run));
}

/// The text of `case.resolved.toml`: a comment header, then [`resolved_table`].
pub fn resolved_text(case: &Case, cfg: &SceneConfig<'_>, vector_path: &str) -> String {
    let body = toml::to_string(&resolved_table(case, cfg, MOTION_FILE, vector_path))
        .expect("a table of numbers, strings and booleans serialises");
    format!(
        "# The case as it ran: every default and override applied (written by sph {VERSION_LINE}).\n\
         # Repeat the run with: sph run {FILE} (in this folder) or sph run DIR/{FILE}.\n\
         # [provenance] records what produced it; case files may carry it, sph ignores it.\n\n\
         {body}"
    )
}

/// Writes `case.resolved.toml` (and `plate_motion.csv` for a moving plate) into `out`.
pub fn write(
    case: &Case,
    cfg: &SceneConfig<'_>,
    out: &Path,
    vector_path: &str,
) -> Result<(), RunError> {
    if let Some(p) = cfg.plate {
        if !p.motion.is_empty() {
            let mut w = csv::Writer::from_writer(Vec::new());
            let rows = std::iter::once(["t".to_string(), "displacement".to_string()]).chain(
                p.motion
                    .iter()
                    .map(|(t, d)| [format!("{t:?}"), format!("{d:?}")]),
            );
            for r in rows {
                w.write_record(&r)
                    .map_err(|e| RunError::Io(e.to_string()))?;
            }
            let bytes = w.into_inner().map_err(|e| RunError::Io(e.to_string()))?;
            let path = out.join(MOTION_FILE);
            write_atomic(&path, &bytes).at(&path)?;
        }
    }
    let path = out.join(FILE);
    write_atomic(&path, resolved_text(case, cfg, vector_path).as_bytes()).at(&path)
}
