//! Case files: TOML to a validated scene, with `--set` overrides.
//!
//! Every error names the file and the key (or the line) and what was expected. Keys are dotted
//! paths (`tank.length`, `viscosity.nu`); `docs/reference/cases.md` lists them all. Unknown keys are
//! errors, so a typo never silently falls back to a default.

pub mod catalog;
pub mod initial;
pub mod method;
pub mod origin;
pub mod resolved;
pub mod schema;

use crate::error::InputError;
use serde::Deserialize;
use sph_kernel::{
    DensityDiffusion, DensityFilter, EdgeImage, Integrator, PlateConfig, RampConfig, RampWalls,
    SceneConfig, Viscosity, WallMethod,
};
use std::path::{Path, PathBuf};

fn input_err(file: &str, key: &str, message: impl Into<String>) -> InputError {
    InputError {
        file: file.to_string(),
        key: key.to_string(),
        message: message.into(),
    }
}

/// The numeric backend a case asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// IEEE double (default).
    F64,
    /// IEEE single.
    F32,
    /// I32F32 fixed point, saturating (`sph_kernel::Fx`), for targets without an FPU.
    Fixed,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TankToml {
    length: f64,
    height: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FluidToml {
    #[serde(default)]
    x0: Option<f64>,
    #[serde(default)]
    x1: Option<f64>,
    depth: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ViscosityToml {
    model: String,
    #[serde(default)]
    nu: Option<f64>,
    #[serde(default)]
    alpha: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegratorToml {
    scheme: String,
    #[serde(default)]
    euler_every: Option<u32>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct XsphToml {
    eps: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShepardToml {
    period: u32,
    /// `shepard` (SPEC 1.5, the default) or `mls` (first order: keeps a still tank's surface).
    #[serde(default)]
    method: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct DiffusionToml {
    /// `none`, `molteni` or `fourtakas`.
    model: String,
    #[serde(default = "default_diffusion_delta")]
    delta: f64,
}

fn default_diffusion_delta() -> f64 {
    0.1
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallsToml {
    #[serde(default = "default_wall_method")]
    method: String,
    #[serde(default = "default_true")]
    hydrostatic_correction: bool,
    /// SPEC 2.2 to the letter at the plate's edges (`SceneConfig::edge_bed_regions`).
    #[serde(default)]
    edge_bed_regions: bool,
    /// The ghost beyond the plate's convex edge: `point` or `chamfer`
    /// (`SceneConfig::edge_image`).
    #[serde(default = "default_edge_image")]
    edge_image: String,
}

fn default_edge_image() -> String {
    "point".into()
}

fn default_wall_method() -> String {
    "ghost".into()
}
fn default_true() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlateToml {
    #[serde(default = "default_true")]
    enabled: bool,
    x0: f64,
    x1: f64,
    /// CSV file with columns t,displacement (relative to the case file), or absent for rest.
    #[serde(default)]
    motion: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RampToml {
    #[serde(default = "default_true")]
    enabled: bool,
    /// Default: the plate's edge (plate.x1).
    #[serde(default)]
    x0: Option<f64>,
    #[serde(default = "default_ramp_height")]
    height: f64,
    #[serde(default = "default_ramp_length")]
    length: f64,
    /// `dummy` (fixed lattice particles, needs walls.method = "dummy") or `mirror` (ghosts,
    /// needs walls.method = "ghost").
    #[serde(default = "default_ramp_walls")]
    walls: String,
}

fn default_ramp_walls() -> String {
    "dummy".into()
}

fn default_ramp_height() -> f64 {
    0.06
}
fn default_ramp_length() -> f64 {
    0.224
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GaugesToml {
    x: Vec<f64>,
    #[serde(default = "default_gauge_interval")]
    interval: f64,
    /// What the elevation is measured against: `initial` or `depth` ([`GaugeLevel`]).
    #[serde(default)]
    level: Option<String>,
    /// How the surface is found: `density` or `particles` ([`GaugeDetector`]).
    #[serde(default)]
    detector: Option<String>,
}

/// How a gauge finds the free surface (`gauges.detector`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GaugeDetector {
    /// `density` (the default, SPEC 3.4): from the tank's top down, the first point where the
    /// SPH-interpolated density reaches 850 kg/m^3 (the kernel's [`sph_kernel::gauge`]); it
    /// reads about h/2 below the particles' surface and sees a gap under the top row.
    #[default]
    Density,
    /// `particles`: the particles' own surface, the highest fluid particle within 3 dx/4 of
    /// the gauge's x plus dx/2 (the still block's top particle stands dx/2 below its surface), at
    /// the end of the step that takes the sample; a column with no particle reads as the
    /// density detector does (the solid under the gauge).
    Particles,
}

impl GaugeDetector {
    /// The key's value in a case file.
    pub fn name(self) -> &'static str {
        match self {
            GaugeDetector::Density => "density",
            GaugeDetector::Particles => "particles",
        }
    }
}

/// What a gauge's elevation eta is measured against (`gauges.level`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GaugeLevel {
    /// `initial` (the default): `eta = y_surface(t) - y_surface(0)`, the surface height
    /// against the level the same detector finds at t = 0. This cancels the detector's offset
    /// below the true surface (about 0.5 h at 850 kg/m^3), not a drift of the level after t = 0.
    #[default]
    Initial,
    /// `depth`: `eta = y_surface(t) - D`, SPEC 3.4's definition, with D the still-water depth
    /// `fluid.depth`: the detector's offset stays in the record.
    Depth,
}

impl GaugeLevel {
    /// The key's value in a case file.
    pub fn name(self) -> &'static str {
        match self {
            GaugeLevel::Initial => "initial",
            GaugeLevel::Depth => "depth",
        }
    }

    /// The definition of eta, for the headers and labels of the gauge outputs, with the
    /// detector named when it is not the default.
    pub fn definition(self, depth: f64, detector: GaugeDetector) -> String {
        let eta = match self {
            GaugeLevel::Initial => "eta = y_surface(t) - y_surface(0)".to_string(),
            GaugeLevel::Depth => format!("eta = y_surface(t) - D, D = {depth} m"),
        };
        match detector {
            GaugeDetector::Density => eta,
            GaugeDetector::Particles => {
                format!(
                    "{eta}; gauges.detector = particles: highest particle within 3 dx/4, + dx/2"
                )
            }
        }
    }
}

fn default_gauge_interval() -> f64 {
    0.01
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialToml {
    /// `none` (water at rest, the default) or `solitary` ([`crate::case::initial::Solitary`]).
    wave: String,
    /// Crest amplitude above the still level [m].
    #[serde(default)]
    amplitude: Option<f64>,
    /// Crest position at t = 0 [m].
    #[serde(default)]
    x0: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProbesToml {
    /// Probe points `[x, y]` [m].
    #[serde(default)]
    points: Vec<[f64; 2]>,
    /// Record the pressure force on each wall.
    #[serde(default = "default_true")]
    forces: bool,
    /// Sampling interval [s]; default `gauges.interval`.
    #[serde(default)]
    interval: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunToml {
    t_end: f64,
    #[serde(default)]
    snapshots: Vec<f64>,
    /// Snapshots every this many seconds from t = 0 (with the listed ones).
    #[serde(default)]
    snapshot_every: Option<f64>,
    #[serde(default)]
    max_steps: Option<u64>,
    #[serde(default = "default_max_estimated_steps")]
    max_estimated_steps: f64,
}

/// The default of `run.max_estimated_steps`: ten million steps (the paper's finest runs take
/// about a hundred thousand).
pub const DEFAULT_MAX_ESTIMATED_STEPS: f64 = 1.0e7;

fn default_max_estimated_steps() -> f64 {
    DEFAULT_MAX_ESTIMATED_STEPS
}

/// The largest case file or motion CSV read \[bytes\] (the shipped ones are a few KiB): a
/// device such as `/dev/zero` or a huge file is refused instead of read until memory runs out.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseToml {
    name: String,
    /// Checked and applied before deserialising ([`method::apply`]).
    #[serde(default)]
    #[allow(dead_code)]
    method: Option<String>,
    #[serde(default)]
    kind: Option<String>,
    dx: f64,
    #[serde(default = "default_h_over_dx")]
    h_over_dx: f64,
    #[serde(default = "default_cfl")]
    cfl: f64,
    #[serde(default = "default_precision")]
    precision: Precision,
    #[serde(default)]
    integrator: Option<IntegratorToml>,
    #[serde(default = "default_rho0")]
    rho0: f64,
    #[serde(default = "default_gravity")]
    gravity: f64,
    #[serde(default)]
    c_s: Option<f64>,
    #[serde(default = "default_density_bounds")]
    density_bounds: [f64; 2],
    tank: TankToml,
    fluid: FluidToml,
    #[serde(default)]
    viscosity: Option<ViscosityToml>,
    #[serde(default)]
    xsph: Option<XsphToml>,
    #[serde(default)]
    shepard: Option<ShepardToml>,
    #[serde(default)]
    density_diffusion: Option<DiffusionToml>,
    #[serde(default)]
    walls: Option<WallsToml>,
    #[serde(default)]
    plate: Option<PlateToml>,
    #[serde(default)]
    ramp: Option<RampToml>,
    #[serde(default)]
    gauges: Option<GaugesToml>,
    #[serde(default)]
    probes: Option<ProbesToml>,
    #[serde(default)]
    initial: Option<InitialToml>,
    run: RunToml,
    /// What produced a resolved case (`case.resolved.toml`, [`crate::case::resolved`]): read, not
    /// used.
    #[serde(default, rename = "provenance")]
    _provenance: Option<toml::Table>,
}

fn default_h_over_dx() -> f64 {
    1.3
}
fn default_cfl() -> f64 {
    0.2
}
fn default_precision() -> Precision {
    Precision::F64
}
fn default_rho0() -> f64 {
    1000.0
}
fn default_gravity() -> f64 {
    9.81
}
fn default_density_bounds() -> [f64; 2] {
    [0.8, 1.25]
}

/// What kind of scene a case is, for its metrics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseKind {
    /// The still-water tank (hydrostatic metrics).
    StillWater,
    /// The fault-rupture scene (gauge metrics).
    FaultRupture,
    /// A dam break: surge front and back-wall height against Martin & Moyce (1952)
    /// ([`crate::instruments::dambreak`]).
    DamBreak,
    /// Anything else.
    Generic,
}

/// A case read from a file, overrides applied, not yet validated by the kernel.
#[derive(Debug, Clone)]
pub struct Case {
    /// Where it came from (for messages).
    pub source: String,
    /// The method preset the case names (`method`), if any ([`method`]).
    pub method: Option<&'static str>,
    /// `name` key.
    pub name: String,
    /// Scene kind.
    pub kind: CaseKind,
    /// Numeric backend.
    pub precision: Precision,
    /// End time \[s\].
    pub t_end: f64,
    /// Snapshot times \[s\]: the listed ones (`run.snapshots`) and those of
    /// `run.snapshot_every` up to the end time, sorted.
    pub snapshots: Vec<f64>,
    /// The listed snapshot times (`run.snapshots`) \[s\].
    pub listed_snapshots: Vec<f64>,
    /// `run.snapshot_every` \[s\], if given.
    pub snapshot_every: Option<f64>,
    /// Step limit, if any.
    pub max_steps: Option<u64>,
    /// A scene whose largest possible time step implies more steps than this is refused.
    pub max_estimated_steps: f64,
    /// The plate's displacement series.
    pub motion: Vec<(f64, f64)>,
    /// Gauge positions.
    pub gauges: Vec<f64>,
    /// Pressure probes and wall forces (`[probes]`), if asked for.
    pub probes: Option<ProbeSpec>,
    /// What the gauges' elevations are measured against.
    pub gauge_level: GaugeLevel,
    /// How the gauges find the surface.
    pub gauge_detector: GaugeDetector,
    /// The initial wave (`[initial]`), if any: `None` is water at rest.
    pub initial: Option<crate::case::initial::Solitary>,
    /// Where each value came from, for messages ([`crate::case::origin`]).
    pub(crate) origins: crate::case::origin::Origins,
    /// The note on the keys of the method preset the case (or `--set`) keeps at another
    /// value ([`method::kept_note`]), for `sph run` and `sph config show` to print.
    pub method_note: Option<String>,
    cfg: CaseToml,
}

/// Built-in default case: the paper's scene at a coarse resolution (see `cases/`).
pub const DEFAULT_CASE: &str = include_str!("../../../cases/fault_rupture.toml");
/// The default scene's displacement record.
pub const DEFAULT_MOTION: &str = include_str!("../../../cases/plate_displacement.csv");

/// Parses a `--set KEY=VALUE` value as TOML (number, boolean, array, string) or, failing
/// that, as a bare string.
fn parse_value(v: &str) -> toml::Value {
    let doc = format!("v = {v}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(v.into())),
        Err(_) => toml::Value::String(v.to_string()),
    }
}

fn apply_override(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
) -> Result<(), InputError> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(input_err(
            "--set",
            key,
            "expected a dotted key such as tank.length",
        ));
    }
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(tt) => tt,
            _ => return Err(input_err("--set", key, format!("`{p}` is not a table"))),
        };
    }
    t.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

/// A TOML syntax error in `text` (from `source`), naming the line where its span starts.
pub fn toml_syntax_error(source: &str, text: &str, e: &toml::de::Error) -> InputError {
    let line = e
        .span()
        .map(|s| {
            format!(
                "line {}",
                text[..s.start.min(text.len())].matches('\n').count() + 1
            )
        })
        .unwrap_or_default();
    input_err(source, &line, format!("TOML syntax error: {}", e.message()))
}

/// Reads a case file's text, applies overrides (`KEY=VALUE`), reads the motion CSV.
/// `base` is the folder relative to which the CSV is found.
pub fn parse_case(
    source: &str,
    text: &str,
    base: Option<&Path>,
    overrides: &[String],
) -> Result<Case, InputError> {
    parse_case_here(source, text, base, overrides)
        .map_err(|e| crate::case::origin::Origins::new(source, text, overrides).locate(e))
}

/// [`parse_case`] before the error is placed in the text: the table with its overrides and
/// method preset, the case's own checks in a fixed order (the first that fails is returned),
/// then the resolved [`Case`].
fn parse_case_here(
    source: &str,
    text: &str,
    base: Option<&Path>,
    overrides: &[String],
) -> Result<Case, InputError> {
    let (mut table, src) = table_with_overrides(source, text, overrides)?;
    let (method, method_note) = apply_method(&src, &mut table)?;
    let cfg = deserialize_case(&src, table)?;
    check_name(&src, &cfg)?;
    let kind = case_kind(&src, &cfg)?;
    let t_end = check_run(&src, &cfg)?;
    let motion = plate_motion(&src, &cfg, base)?;
    let gauges = cfg.gauges.as_ref().map(|g| g.x.clone()).unwrap_or_default();
    let probes = match &cfg.probes {
        None => None,
        Some(p) => Some(probe_spec(&src, &cfg, p)?),
    };
    let (gauge_level, gauge_detector) = gauge_options(&src, &cfg)?;
    let initial = initial_wave(&src, &cfg, gauge_level)?;
    Ok(Case {
        source: src,
        name: cfg.name.clone(),
        kind,
        precision: cfg.precision,
        t_end,
        snapshots: snapshot_times(&cfg.run.snapshots, cfg.run.snapshot_every, t_end),
        listed_snapshots: cfg.run.snapshots.clone(),
        snapshot_every: cfg.run.snapshot_every,
        max_steps: cfg.run.max_steps,
        max_estimated_steps: cfg.run.max_estimated_steps,
        motion,
        gauges,
        probes,
        gauge_level,
        gauge_detector,
        initial,
        origins: crate::case::origin::Origins::new(source, text, overrides),
        method,
        method_note,
        cfg,
    })
}

/// The case's TOML table with the overrides (`KEY=VALUE`) applied, and the name its errors
/// give the case (`SOURCE (with --set)` when overridden).
fn table_with_overrides(
    source: &str,
    text: &str,
    overrides: &[String],
) -> Result<(toml::Table, String), InputError> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| toml_syntax_error(source, text, &e))?;
    for o in overrides {
        let (k, v) = o
            .split_once('=')
            .ok_or_else(|| input_err("--set", o, "expected KEY=VALUE"))?;
        if k.trim().is_empty() {
            return Err(input_err("--set", o, "expected KEY=VALUE with a key"));
        }
        apply_override(&mut table, k.trim(), parse_value(v.trim()))?;
    }
    let src = if overrides.is_empty() {
        source.to_string()
    } else {
        format!("{source} (with --set)")
    };
    Ok((table, src))
}

/// Applies the case's method preset, which fills the keys the case and the overrides leave
/// out; returns the preset's name and the note on the keys the table keeps at another value
/// than the preset's ([`method::kept_note`]). A resolved case has every value written and keeps the
/// preset as a record in \[provenance\], which passes on unapplied (so its own resolved case is
/// the same file).
fn apply_method(
    src: &str,
    table: &mut toml::Table,
) -> Result<(Option<&'static str>, Option<String>), InputError> {
    let recorded = table
        .get("provenance")
        .and_then(|p| p.get("method"))
        .and_then(|m| m.as_str())
        .and_then(method::find)
        .map(|p| p.name);
    Ok(match method::apply(src, table)? {
        Some(a) => (Some(a.preset.name), a.note),
        None => (recorded, None),
    })
}

/// The table read into the case's types; an error names the key's dotted path.
fn deserialize_case(src: &str, table: toml::Table) -> Result<CaseToml, InputError> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        input_err(
            src,
            if path == "." { "" } else { &path },
            e.inner().to_string(),
        )
    })
}

/// Checks the case's name: it is the default output folder (out/NAME/) and a cell of
/// summary.csv.
fn check_name(src: &str, cfg: &CaseToml) -> Result<(), InputError> {
    let n = cfg.name.as_str();
    if n.is_empty()
        || n == "."
        || n == ".."
        || n.contains(['/', '\\', ','])
        || n.chars().any(char::is_control)
    {
        return Err(input_err(
            src,
            "name",
            "expected a non-empty folder name without /, \\, commas or control characters (not . or ..)",
        ));
    }
    Ok(())
}

/// The case's kind, with the dam break's column against the left wall.
fn case_kind(src: &str, cfg: &CaseToml) -> Result<CaseKind, InputError> {
    let kind = match cfg.kind.as_deref() {
        Some("still_water") => CaseKind::StillWater,
        Some("fault_rupture") => CaseKind::FaultRupture,
        Some("dam_break") => CaseKind::DamBreak,
        None | Some("generic") => CaseKind::Generic,
        Some(_) => {
            return Err(input_err(
                src,
                "kind",
                "expected still_water, fault_rupture, dam_break or generic",
            ))
        }
    };
    if kind == CaseKind::DamBreak && cfg.fluid.x0.unwrap_or(0.0) != 0.0 {
        return Err(input_err(
            src,
            "fluid.x0",
            "expected 0 for kind = \"dam_break\" (the column stands against the left wall)",
        ));
    }
    Ok(kind)
}

/// Checks \[run\]: the end time \[s\], the snapshots' times and interval, the step estimate's
/// limit; returns the end time.
fn check_run(src: &str, cfg: &CaseToml) -> Result<f64, InputError> {
    let t_end = cfg.run.t_end;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(input_err(
            src,
            "run.t_end",
            "expected a finite end time > 0 s",
        ));
    }
    check_snapshots(src, cfg)?;
    if let Some(every) = cfg.run.snapshot_every {
        if !(every.is_finite() && every >= 1e-3) {
            return Err(input_err(
                src,
                "run.snapshot_every",
                format!(
                    "{every}: expected a finite interval >= 0.001 s (snapshot files are named \
                     by their time to the millisecond)"
                ),
            ));
        }
        let count = (t_end / every).floor() + 1.0;
        if count > MAX_SNAPSHOTS as f64 {
            return Err(input_err(
                src,
                "run.snapshot_every",
                format!(
                    "{every} s gives {count:.0} snapshots up to t_end = {t_end} s: expected at \
                     most {MAX_SNAPSHOTS} (an interval >= {:.3e} s)",
                    t_end / (MAX_SNAPSHOTS - 1) as f64
                ),
            ));
        }
    }
    let m = cfg.run.max_estimated_steps;
    if !(m.is_finite() && m >= 1.0) {
        return Err(input_err(
            src,
            "run.max_estimated_steps",
            "expected a finite number of steps >= 1",
        ));
    }
    Ok(t_end)
}

/// Checks the listed snapshot times \[s\]: each is a file named by its time to the
/// millisecond, so two times with one name would overwrite each other.
fn check_snapshots(src: &str, cfg: &CaseToml) -> Result<(), InputError> {
    for &t in &cfg.run.snapshots {
        if !(t.is_finite() && t >= 0.0) {
            return Err(input_err(
                src,
                "run.snapshots",
                "expected finite times >= 0 s",
            ));
        }
    }
    let mut names: Vec<(String, f64)> = cfg
        .run
        .snapshots
        .iter()
        .map(|&t| (snapshot_stem(t), t))
        .collect();
    names.sort_by(|a, b| a.1.total_cmp(&b.1));
    if let Some(w) = names.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(input_err(
            src,
            "run.snapshots",
            format!(
                "times {} s and {} s would both be written as {}.csv: expected times at least \
                 a millisecond apart",
                w[0].1, w[1].1, w[0].0
            ),
        ));
    }
    Ok(())
}

/// The enabled plate's motion record `(t [s], d [m])`, read from its CSV (found relative to
/// `base`), or the shipped record for a shipped case read without a folder; empty without one.
fn plate_motion(
    src: &str,
    cfg: &CaseToml,
    base: Option<&Path>,
) -> Result<Vec<(f64, f64)>, InputError> {
    Ok(match &cfg.plate {
        Some(PlateToml {
            enabled: true,
            motion: Some(file),
            ..
        }) => {
            let path = match base {
                Some(b) => b.join(file),
                None => PathBuf::from(file),
            };
            // A shipped case read without a folder (built in) uses the shipped record.
            if let Some(text) = crate::case::catalog::motion(file).filter(|_| base.is_none()) {
                read_motion_csv(&format!("cases/{file} (built in)"), text)?
            } else {
                let name = path.display().to_string();
                let text = read_text(&path).map_err(|m| input_err(src, "plate.motion", m))?;
                read_motion_csv(&name, &text)?
            }
        }
        _ => Vec::new(),
    })
}

/// The gauges' still level and how they detect the surface.
fn gauge_options(src: &str, cfg: &CaseToml) -> Result<(GaugeLevel, GaugeDetector), InputError> {
    let gauge_level = match cfg.gauges.as_ref().and_then(|g| g.level.as_deref()) {
        None | Some("initial") => GaugeLevel::Initial,
        Some("depth") => GaugeLevel::Depth,
        Some(_) => return Err(input_err(src, "gauges.level", "expected initial or depth")),
    };
    let gauge_detector = match cfg.gauges.as_ref().and_then(|g| g.detector.as_deref()) {
        None | Some("density") => GaugeDetector::Density,
        Some("particles") => GaugeDetector::Particles,
        Some(_) => {
            return Err(input_err(
                src,
                "gauges.detector",
                "expected density or particles",
            ))
        }
    };
    Ok((gauge_level, gauge_detector))
}

/// The initial wave, if any: a solitary wave needs its amplitude and crest \[m\], and gauges
/// measured from the still-water depth.
fn initial_wave(
    src: &str,
    cfg: &CaseToml,
    gauge_level: GaugeLevel,
) -> Result<Option<crate::case::initial::Solitary>, InputError> {
    Ok(match &cfg.initial {
        None => None,
        Some(i) => match i.wave.as_str() {
            "none" => None,
            "solitary" => {
                let need = |v: Option<f64>, key: &str| {
                    v.ok_or_else(|| {
                        input_err(src, key, "required with initial.wave = \"solitary\"")
                    })
                };
                if cfg.gauges.is_some() && gauge_level != GaugeLevel::Depth {
                    return Err(input_err(
                        src,
                        "gauges.level",
                        "expected \"depth\" with initial.wave = \"solitary\" (the surface at \
                         t = 0 is the wave's, not the still level)",
                    ));
                }
                Some(crate::case::initial::Solitary {
                    amplitude: need(i.amplitude, "initial.amplitude")?,
                    x0: need(i.x0, "initial.x0")?,
                })
            }
            _ => return Err(input_err(src, "initial.wave", "expected none or solitary")),
        },
    })
}

/// The most probe points a case may have (each is a column of `probes.csv`).
pub const MAX_PROBES: usize = 64;

/// What a case asks to be probed.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSpec {
    /// Probe points (x, y) \[m\].
    pub points: Vec<(f64, f64)>,
    /// Whether the wall forces are recorded.
    pub forces: bool,
    /// Sampling interval \[s\].
    pub interval: f64,
}

/// Checks `[probes]`: points inside the tank, a sampling interval of at least 1 us.
fn probe_spec(src: &str, cfg: &CaseToml, p: &ProbesToml) -> Result<ProbeSpec, InputError> {
    if p.points.len() > MAX_PROBES {
        return Err(input_err(
            src,
            "probes.points",
            format!("{} points: expected at most {MAX_PROBES}", p.points.len()),
        ));
    }
    let (l, h) = (cfg.tank.length, cfg.tank.height);
    for (k, &[x, y]) in p.points.iter().enumerate() {
        if !(x.is_finite() && y.is_finite() && (0.0..=l).contains(&x) && (0.0..=h).contains(&y)) {
            return Err(input_err(
                src,
                &format!("probes.points[{k}]"),
                format!(
                    "[{x}, {y}]: expected a point inside the tank, 0 <= x <= {l} m and \
                     0 <= y <= {h} m"
                ),
            ));
        }
    }
    let interval = p
        .interval
        .unwrap_or(cfg.gauges.as_ref().map_or(0.01, |g| g.interval));
    if !(interval.is_finite() && interval >= 1e-6) {
        return Err(input_err(
            src,
            "probes.interval",
            format!("{interval}: expected a finite interval >= 1e-6 s"),
        ));
    }
    if p.points.is_empty() && !p.forces {
        return Err(input_err(
            src,
            "probes",
            "no points and forces = false: expected probe points or forces (or no [probes] table)",
        ));
    }
    Ok(ProbeSpec {
        points: p.points.iter().map(|&[x, y]| (x, y)).collect(),
        forces: p.forces,
        interval,
    })
}

/// The most snapshots `run.snapshot_every` may ask for.
pub const MAX_SNAPSHOTS: usize = 100_000;

/// The snapshot times of a run to `t_end`: the `listed` ones and, with an interval `every`,
/// 0, every, 2 every, ... up to `t_end`; sorted, one per file name (a listed time and an
/// interval's time with one name are one snapshot).
pub fn snapshot_times(listed: &[f64], every: Option<f64>, t_end: f64) -> Vec<f64> {
    let mut times = listed.to_vec();
    if let Some(every) = every {
        // k * every, not a running sum: no drift over thousands of snapshots.
        let n = (t_end / every * (1.0 + 1e-12)).floor() as usize;
        times.extend((0..=n.min(MAX_SNAPSHOTS)).map(|k| k as f64 * every));
    }
    times.sort_by(f64::total_cmp);
    times.dedup_by(|b, a| snapshot_stem(*a) == snapshot_stem(*b));
    times
}

/// The file name (without extension) of the snapshot at `t` seconds.
pub fn snapshot_stem(t: f64) -> String {
    format!("snapshot_t{t:.3}")
}

/// Reads a file as UTF-8 text with a message fit for an [`InputError`]. Only a regular file
/// of at most [`MAX_INPUT_BYTES`] is read: a directory, a FIFO (which would block), a device
/// (`/dev/zero` never ends) or a huge file is refused before it is opened.
pub fn read_text(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let d = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {d}: {e}"))?;
    if meta.is_dir() {
        return Err(format!("{d} is a directory, expected a file"));
    }
    if !meta.is_file() {
        return Err(format!(
            "{d} is not a regular file (a FIFO, socket or device), expected a file"
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(format!(
            "{d} has {} bytes, more than the {MAX_INPUT_BYTES} an input file may have",
            meta.len()
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read {d}: {e}"))?;
    let mut bytes = Vec::new();
    // The cap holds even for a file that grows while it is read.
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {d}: {e}"))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(format!(
            "{d} has more than the {MAX_INPUT_BYTES} bytes an input file may have"
        ));
    }
    String::from_utf8(bytes).map_err(|_| format!("{d} is not UTF-8 text"))
}

/// Reads a case file from disk.
pub fn load_case(path: &Path, overrides: &[String]) -> Result<Case, InputError> {
    let name = path.display().to_string();
    let text = read_text(path).map_err(|m| input_err(&name, "", m))?;
    parse_case(&name, &text, path.parent(), overrides)
}

/// Reads a plate-displacement CSV: header `t,displacement`, then rows of two numbers in
/// seconds and metres, times strictly increasing, at least two rows. `#` lines are comments.
pub fn read_motion_csv(name: &str, text: &str) -> Result<Vec<(f64, f64)>, InputError> {
    let mut rows = Vec::new();
    let mut header_seen = false;
    // The csv crate reads the file (quoting, blank lines, `#` comment lines); cells are
    // trimmed.
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            input_err(name, &format!("line {line}"), format!("not valid CSV: {e}"))
        })?;
        let lineno = format!("line {}", record.position().map_or(0, |p| p.line()));
        let cells: Vec<&str> = record.iter().collect();
        if !header_seen {
            if cells != ["t", "displacement"] {
                return Err(input_err(
                    name,
                    &lineno,
                    "expected the header `t,displacement`",
                ));
            }
            header_seen = true;
            continue;
        }
        if cells.len() != 2 {
            return Err(input_err(
                name,
                &lineno,
                format!("expected 2 columns, found {}", cells.len()),
            ));
        }
        let num = |c: &str, col: &str| -> Result<f64, InputError> {
            let v: f64 = c
                .parse()
                .map_err(|_| input_err(name, &lineno, format!("{col}: `{c}` is not a number")))?;
            if !v.is_finite() {
                return Err(input_err(
                    name,
                    &lineno,
                    format!("{col}: expected a finite number"),
                ));
            }
            Ok(v)
        };
        let (t, d) = (num(cells[0], "t")?, num(cells[1], "displacement")?);
        if let Some(&(t0, _)) = rows.last() {
            if t <= t0 {
                return Err(input_err(
                    name,
                    &lineno,
                    format!("time {t} s does not increase (previous {t0} s)"),
                ));
            }
        }
        rows.push((t, d));
    }
    if !header_seen {
        return Err(input_err(
            name,
            "line 1",
            "empty file: expected the header `t,displacement`",
        ));
    }
    if rows.len() < 2 {
        return Err(input_err(
            name,
            "",
            format!("expected at least two rows, found {}", rows.len()),
        ));
    }
    Ok(rows)
}

impl Case {
    /// Overrides the spacing (`--dx`).
    pub fn set_dx(&mut self, dx: f64) {
        self.cfg.dx = dx;
        self.origins.set("dx", format!("--dx {dx}"));
    }
    /// Overrides the end time (`--t-end`), and with it the snapshots of `run.snapshot_every`.
    pub fn set_t_end(&mut self, t: f64) {
        self.t_end = t;
        self.origins.set("run.t_end", format!("--t-end {t}"));
        self.snapshots = snapshot_times(&self.listed_snapshots, self.snapshot_every, t);
    }
    /// Particle spacing \[m\].
    pub fn dx(&self) -> f64 {
        self.cfg.dx
    }
    /// Still-water depth \[m\].
    pub fn depth(&self) -> f64 {
        self.cfg.fluid.depth
    }
    /// Gravity \[m/s^2\].
    pub fn gravity(&self) -> f64 {
        self.cfg.gravity
    }
    /// Reference density \[kg/m^3\].
    pub fn rho0(&self) -> f64 {
        self.cfg.rho0
    }

    /// The effects this case runs, for output headers (`name=value` pairs joined by `;`).
    pub fn effects(&self) -> String {
        let c = &self.cfg;
        let visc = match &c.viscosity {
            None => "none".to_string(),
            Some(v) => match v.model.as_str() {
                "laminar" => format!("laminar(nu={})", v.nu.unwrap_or(1e-6)),
                "artificial" => format!("artificial(alpha={})", v.alpha.unwrap_or(0.0)),
                m => m.to_string(),
            },
        };
        let walls = c.walls.clone().unwrap_or(WallsToml {
            method: default_wall_method(),
            hydrostatic_correction: true,
            edge_bed_regions: false,
            edge_image: default_edge_image(),
        });
        let plate = match &c.plate {
            Some(p) if p.enabled => {
                if self.motion.is_empty() {
                    "at_rest"
                } else {
                    "moving"
                }
            }
            _ => "off",
        };
        let integ = match &c.integrator {
            None => "verlet(40)".to_string(),
            Some(i) if i.scheme == "verlet" => format!("verlet({})", i.euler_every.unwrap_or(40)),
            Some(i) => i.scheme.clone(),
        };
        let e = format!(
            "precision={:?};integrator={integ};viscosity={visc};xsph={};shepard={};gravity={};walls={};hydrostatic_ghosts={};plate={plate};ramp={};gauges={}",
            self.precision,
            c.xsph.as_ref().map(|x| x.eps.to_string()).unwrap_or("off".into()),
            // Period 0 is off, as no table is.
            c.shepard.as_ref().filter(|s| s.period > 0).map(|s| match s.method.as_deref() {
                Some("mls") => format!("mls({})", s.period),
                _ => s.period.to_string(),
            }).unwrap_or("off".into()),
            if c.gravity > 0.0 { c.gravity.to_string() } else { "off".into() },
            walls.method,
            walls.hydrostatic_correction,
            match &c.ramp {
                Some(r) if r.enabled => r.walls.as_str(),
                _ => "off",
            },
            self.gauges.len(),
        )
        .to_lowercase();
        // Edge bed regions, density diffusion and an initial wave only when on (the effects of
        // a case without them read as before).
        let e = if walls.edge_bed_regions {
            format!("{e};edge_bed_regions=true")
        } else {
            e
        };
        let e = if walls.edge_image != "point" {
            format!("{e};edge_image={}", walls.edge_image)
        } else {
            e
        };
        let e = match &c.density_diffusion {
            Some(d) if d.model != "none" => {
                format!("{e};density_diffusion={}({})", d.model, d.delta)
            }
            _ => e,
        };
        match &self.initial {
            Some(w) => format!("{e};initial=solitary(a={},x0={})", w.amplitude, w.x0),
            None => e,
        }
    }

    /// The kernel's scene configuration. Host-side choices (strings) are checked here.
    pub fn scene_config(&self) -> Result<SceneConfig<'_>, InputError> {
        let c = &self.cfg;
        let src = &self.source;
        let viscosity = viscosity_of(src, c)?;
        let (walls, hydrostatic_ghosts) = match &c.walls {
            None => (WallMethod::Ghost, true),
            Some(w) => match w.method.as_str() {
                "ghost" => (WallMethod::Ghost, w.hydrostatic_correction),
                "dummy" => (WallMethod::Dummy, w.hydrostatic_correction),
                _ => return Err(input_err(src, "walls.method", "expected ghost or dummy")),
            },
        };
        let plate = match &c.plate {
            Some(p) if p.enabled => Some(PlateConfig {
                x0: p.x0,
                x1: p.x1,
                motion: &self.motion,
            }),
            _ => None,
        };
        let integrator = integrator_of(src, c)?;
        let (ramp, ramp_walls) = ramp_of(src, c)?;
        let edge_image = match c.walls.as_ref().map(|w| w.edge_image.as_str()) {
            None | Some("point") => EdgeImage::Point,
            Some("chamfer") => EdgeImage::Chamfer,
            Some(_) => {
                return Err(input_err(
                    src,
                    "walls.edge_image",
                    "expected point or chamfer",
                ))
            }
        };
        let density_filter = match c.shepard.as_ref().and_then(|s| s.method.as_deref()) {
            None | Some("shepard") => DensityFilter::Shepard,
            Some("mls") => DensityFilter::Mls,
            Some(_) => return Err(input_err(src, "shepard.method", "expected shepard or mls")),
        };
        let density_diffusion = density_diffusion_of(src, c)?;
        let cfg = SceneConfig {
            ramp,
            ramp_walls,
            integrator,
            tank_length: c.tank.length,
            tank_height: c.tank.height,
            fluid_x0: c.fluid.x0.unwrap_or(0.0),
            fluid_x1: c.fluid.x1.unwrap_or(c.tank.length),
            depth: c.fluid.depth,
            dx: c.dx,
            h_over_dx: c.h_over_dx,
            rho0: c.rho0,
            g: c.gravity,
            c_s: c.c_s,
            viscosity,
            xsph_eps: c.xsph.as_ref().map(|x| x.eps),
            shepard_period: match &c.shepard {
                Some(s) if s.period > 0 => Some(s.period),
                _ => None,
            },
            density_filter,
            density_diffusion,
            cfl: c.cfl,
            hydrostatic_ghosts,
            edge_bed_regions: c.walls.as_ref().is_some_and(|w| w.edge_bed_regions),
            edge_image,
            walls,
            plate,
            gauges: &self.gauges,
            gauge_interval: c.gauges.as_ref().map(|g| g.interval).unwrap_or(0.01),
            density_bounds: (c.density_bounds[0], c.density_bounds[1]),
        };
        if let Some(w) = &self.initial {
            w.check(src, &cfg)?;
        }
        Ok(cfg)
    }
}

/// The viscosity model the case names (`viscosity.model`).
fn viscosity_of(src: &str, c: &CaseToml) -> Result<Viscosity, InputError> {
    Ok(match &c.viscosity {
        None => Viscosity::None,
        Some(v) => match v.model.as_str() {
            "none" => Viscosity::None,
            "laminar" => Viscosity::Laminar {
                nu: v.nu.unwrap_or(1.0e-6),
            },
            "artificial" => Viscosity::Artificial {
                alpha: v.alpha.ok_or_else(|| {
                    input_err(
                        src,
                        "viscosity.alpha",
                        "required with model = \"artificial\"",
                    )
                })?,
            },
            _ => {
                return Err(input_err(
                    src,
                    "viscosity.model",
                    "expected none, laminar or artificial",
                ))
            }
        },
    })
}

/// The time integrator the case names (`integrator.scheme`).
fn integrator_of(src: &str, c: &CaseToml) -> Result<Integrator, InputError> {
    Ok(match &c.integrator {
        None => Integrator::Verlet { euler_every: 40 },
        Some(i) => match i.scheme.as_str() {
            "euler" => Integrator::Euler,
            "verlet" => Integrator::Verlet {
                euler_every: i.euler_every.unwrap_or(40),
            },
            "symplectic" => Integrator::Symplectic,
            _ => {
                return Err(input_err(
                    src,
                    "integrator.scheme",
                    "expected euler, verlet or symplectic",
                ))
            }
        },
    })
}

/// The enabled ramp (by default against the plate's edge) and how it is walled
/// (`ramp.walls`).
fn ramp_of(src: &str, c: &CaseToml) -> Result<(Option<RampConfig>, RampWalls), InputError> {
    let ramp = match &c.ramp {
        Some(r) if r.enabled => Some(RampConfig {
            x0: match (r.x0, &c.plate) {
                (Some(x), _) => x,
                (None, Some(p)) => p.x1,
                (None, None) => {
                    return Err(input_err(src, "ramp.x0", "required when there is no plate"))
                }
            },
            height: r.height,
            length: r.length,
        }),
        _ => None,
    };
    let ramp_walls = match &c.ramp {
        Some(r) => match r.walls.as_str() {
            "dummy" => RampWalls::Dummy,
            "mirror" => RampWalls::Mirror,
            _ => return Err(input_err(src, "ramp.walls", "expected dummy or mirror")),
        },
        None => RampWalls::Dummy,
    };
    Ok((ramp, ramp_walls))
}

/// The density diffusion the case names (`density_diffusion.model`).
fn density_diffusion_of(src: &str, c: &CaseToml) -> Result<DensityDiffusion, InputError> {
    Ok(match &c.density_diffusion {
        None => DensityDiffusion::None,
        Some(d) => match d.model.as_str() {
            "none" => DensityDiffusion::None,
            "molteni" => DensityDiffusion::Molteni { delta: d.delta },
            "fourtakas" => DensityDiffusion::Fourtakas { delta: d.delta },
            _ => {
                return Err(input_err(
                    src,
                    "density_diffusion.model",
                    "expected none, molteni or fourtakas",
                ))
            }
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_csv_errors_name_the_line() {
        let e = read_motion_csv("m.csv", "t,displacement\n0,0\n1,x\n").unwrap_err();
        assert_eq!(e.key, "line 3");
        let e = read_motion_csv("m.csv", "t,displacement\n0,0\n0,1\n").unwrap_err();
        assert_eq!(e.key, "line 3");
        let e = read_motion_csv("m.csv", "t,displacement\n0,0\n").unwrap_err();
        assert!(e.message.contains("at least two"));
        assert!(read_motion_csv("m.csv", "").is_err());
        assert_eq!(
            read_motion_csv("m.csv", "# c\nt,displacement\n0,0\n1,0.5\n")
                .unwrap()
                .len(),
            2
        );
    }

    #[test]
    fn overrides_and_unknown_keys() {
        let c = parse_case("x.toml", DEFAULT_CASE, None, &["tank.length=3.0".into()]).unwrap();
        assert_eq!(c.scene_config().unwrap().tank_length, 3.0);
        let e = parse_case("x.toml", DEFAULT_CASE, None, &["tank.lenght=3.0".into()]).unwrap_err();
        assert!(
            e.key.contains("tank") && e.message.contains("lenght"),
            "{e}"
        );
        let e = parse_case("x.toml", DEFAULT_CASE, None, &["dx=\"a\"".into()]).unwrap_err();
        assert_eq!(e.key, "dx");
    }
}
