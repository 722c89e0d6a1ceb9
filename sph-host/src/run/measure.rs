//! `sph measure DIR`: a run's instruments again, after the run, at the times of its snapshots
//! (DualSPHysics's MeasureTool): free-surface gauges at any x, field values at any points
//! (probes) and along a line (a profile).
//!
//! Each snapshot's state is put back into the kernel exactly (the snapshot CSV holds every
//! value as the shortest decimal that reads back to it, `snapshot_times.csv` the state's time
//! and step) and [`Simulation::prepare`] rebuilds what a step builds before it measures: the
//! cell order and table, the plate at that time, the boundary points. The readings are then
//! the kernel's own ([`Simulation::surface_height_at`], [`sph_kernel::probe::FluidField`]), so
//! at a gauge or probe of the run they equal what the run recorded at that time, bit for bit
//! (`tests/tests/suite/measure.rs`). The scene is the folder's `case.resolved.toml`.
//!
//! Outputs (in `DIR/measure/` unless `--out`), each CSV with its header on the first line:
//! `gauges.csv` (`t,WG1,...`, eta \[m\] as the run's `gauges.csv`: by the case's
//! `gauges.detector` and `gauges.level`), `probes.csv` (`t,P1_p,P1_vx,...`), `profile.csv`
//! (`t,s,x,y,<fields>`, one row per snapshot and point, s, x, y \[m\] to the micrometre),
//! and a picture of each (`.svg`).
//! Bad input (a missing or malformed file of the folder, a bad argument) is an
//! [`InputError`] naming it, and nothing is written.

use crate::case::{Case, GaugeDetector, GaugeLevel};
use crate::error::{InputError, IoContext as _, RunError};
use crate::output::io::write_atomic;
use crate::output::snapshot::{IndexRow, CSV_HEADER, INDEX};
use sph_kernel::checkpoint::{header_len, record_len, MAGIC, VERSION};
use sph_kernel::{Real, Sequential, Simulation};
use sph_plot::{panels_svg, Panel, Series};
use std::path::{Path, PathBuf};

/// The arguments of `sph measure` (its `--help`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct MeasureArgs {
    /// The run's output folder: its case.resolved.toml, snapshot_times.csv and snapshot CSVs.
    pub dir: PathBuf,
    /// A gauge at x (m) (repeatable): the free-surface elevation by the run's gauges.detector
    /// and gauges.level. Without --gauge, --probe and --profile: the case's gauges and probes.
    #[arg(long = "gauge", value_name = "X", allow_negative_numbers = true)]
    pub gauges: Vec<String>,
    /// A probe at the point X,Y (m) (repeatable), e.g. --probe 0.9,0.1.
    #[arg(long = "probe", value_name = "X,Y", allow_negative_numbers = true)]
    pub probes: Vec<String>,
    /// Values at N points along the line from (X0, Y0) to (X1, Y1) (m), both ends included.
    #[arg(long, value_name = "X0,Y0,X1,Y1,N", allow_negative_numbers = true)]
    pub profile: Option<String>,
    /// The fields of the probes and the profile, comma-separated: p (the probes' pressure
    /// (Pa), as probes.csv), rho (kg/m^3), vx, vy (m/s) (Shepard interpolations), fill (the
    /// kernel's fill, 1 in the bulk, about 1/2 on a wall).
    #[arg(long, value_name = "LIST", default_value = "p")]
    pub fields: String,
    /// Only the snapshot of time T (s) (repeatable; its file snapshot_tT.csv, T to the
    /// millisecond). Default: every snapshot in snapshot_times.csv.
    #[arg(long = "at", value_name = "T", allow_negative_numbers = true)]
    pub at: Vec<String>,
    /// Output folder (default DIR/measure).
    #[arg(long, value_name = "OUT")]
    pub out: Option<PathBuf>,
}

/// A field of the probes and the profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// The probes' pressure \[Pa\] ([`sph_kernel::probe::FluidField::pressure_at`]).
    P,
    /// The Shepard interpolation of the density \[kg/m^3\].
    Rho,
    /// The Shepard interpolation of the velocity's x component \[m/s\].
    Vx,
    /// The Shepard interpolation of the velocity's y component \[m/s\].
    Vy,
    /// The kernel's fill `sum_b W V_b` (dimensionless).
    Fill,
}

impl Field {
    /// Every field, in the order `--fields` lists them in its help.
    pub const ALL: [Field; 5] = [Field::P, Field::Rho, Field::Vx, Field::Vy, Field::Fill];

    /// The field's name (in `--fields` and the column names).
    pub fn name(self) -> &'static str {
        match self {
            Field::P => "p",
            Field::Rho => "rho",
            Field::Vx => "vx",
            Field::Vy => "vy",
            Field::Fill => "fill",
        }
    }

    /// The axis label of the field, with its unit.
    fn label(self) -> &'static str {
        match self {
            Field::P => "p [Pa]",
            Field::Rho => "rho [kg/m^3]",
            Field::Vx => "vx [m/s]",
            Field::Vy => "vy [m/s]",
            Field::Fill => "fill [-]",
        }
    }
}

/// A line of points: from `a` to `b`, `n` points, both ends included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Start (x, y) \[m\].
    pub a: (f64, f64),
    /// End (x, y) \[m\].
    pub b: (f64, f64),
    /// Points (at least 2).
    pub n: usize,
}

impl Line {
    /// Point `k` (0 to n - 1) and its distance from the start \[m\].
    pub fn point(&self, k: usize) -> (f64, f64, f64) {
        let s = k as f64 / (self.n - 1) as f64;
        let (dx, dy) = (self.b.0 - self.a.0, self.b.1 - self.a.1);
        (
            self.a.0 + dx * s,
            self.a.1 + dy * s,
            (dx * dx + dy * dy).sqrt() * s,
        )
    }
}

/// What to measure, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasureSpec {
    /// Gauge positions x \[m\].
    pub gauges: Vec<f64>,
    /// Probe points (x, y) \[m\].
    pub probes: Vec<(f64, f64)>,
    /// The profile's line.
    pub profile: Option<Line>,
    /// The fields of the probes and the profile.
    pub fields: Vec<Field>,
    /// The snapshots' stems to measure (empty: all).
    pub at: Vec<String>,
}

/// The readings at each measured snapshot.
#[derive(Clone, Debug, Default)]
pub struct Measurement {
    /// The snapshots' stems.
    pub stems: Vec<String>,
    /// The state's time of each snapshot \[s\].
    pub t: Vec<f64>,
    /// Free-surface elevation eta \[m\] of each gauge at each snapshot (`[gauge][snapshot]`),
    /// measured against the case's `gauges.level`.
    pub eta: Vec<Vec<f64>>,
    /// Each probe's fields at each snapshot (`[probe][field][snapshot]`); NaN outside the grid.
    pub probes: Vec<Vec<Vec<f64>>>,
    /// The profile's fields at each snapshot (`[snapshot][point][field]`).
    pub profile: Vec<Vec<Vec<f64>>>,
}

/// The most profile points.
pub const MAX_PROFILE_POINTS: usize = 100_000;

fn arg_err(key: &str, message: String) -> InputError {
    InputError {
        file: "command line".into(),
        key: key.into(),
        message,
    }
}

/// Parses `n` comma-separated finite numbers (`what` says what they are).
fn numbers(key: &str, text: &str, n: usize, what: &str) -> Result<Vec<f64>, InputError> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()
        .filter(|v: &Vec<f64>| v.len() == n && v.iter().all(|x| x.is_finite()))
        .ok_or_else(|| arg_err(key, format!("`{text}`: expected {what}")))?;
    Ok(v)
}

/// Checks the arguments against the case: every point inside the tank, known fields, listed
/// snapshot times.
pub fn spec(
    args: &MeasureArgs,
    case: &Case,
    index: &[IndexRow],
) -> Result<MeasureSpec, InputError> {
    let cfg = case.scene_config()?;
    let (l, h) = (cfg.tank_length, cfg.tank_height);
    let inside = |key: &str, text: &str, x: f64, y: f64| {
        if (0.0..=l).contains(&x) && (0.0..=h).contains(&y) {
            Ok(())
        } else {
            Err(arg_err(
                key,
                format!("`{text}`: expected a point inside the tank, 0 <= x <= {l} m and 0 <= y <= {h} m"),
            ))
        }
    };
    let mut gauges = Vec::new();
    for g in &args.gauges {
        let text = g.strip_prefix("x=").unwrap_or(g);
        let x = numbers("--gauge", text, 1, "a position x [m], e.g. 1.2 or x=1.2")?[0];
        if !(0.0..=l).contains(&x) {
            return Err(arg_err(
                "--gauge",
                format!("`{g}`: expected 0 <= x <= {l} m (the tank's length)"),
            ));
        }
        gauges.push(x);
    }
    let mut probes = Vec::new();
    for p in &args.probes {
        let v = numbers("--probe", p, 2, "a point X,Y [m], e.g. 0.9,0.1")?;
        inside("--probe", p, v[0], v[1])?;
        probes.push((v[0], v[1]));
    }
    let profile = match &args.profile {
        None => None,
        Some(text) => {
            let what = "X0,Y0,X1,Y1,N: two points [m] and a whole number of points N >= 2, e.g. 0,0.1,2,0.1,41";
            let v = numbers("--profile", text, 5, what)?;
            let n = v[4];
            if !(n.fract() == 0.0 && (2.0..=MAX_PROFILE_POINTS as f64).contains(&n)) {
                return Err(arg_err(
                    "--profile",
                    format!(
                        "`{text}`: N = {n}: expected a whole number from 2 to {MAX_PROFILE_POINTS}"
                    ),
                ));
            }
            inside("--profile", text, v[0], v[1])?;
            inside("--profile", text, v[2], v[3])?;
            Some(Line {
                a: (v[0], v[1]),
                b: (v[2], v[3]),
                n: n as usize,
            })
        }
    };
    let mut fields = Vec::new();
    for name in args.fields.split(',').map(str::trim) {
        let names: Vec<&str> = Field::ALL.iter().map(|f| f.name()).collect();
        let f = Field::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| {
                arg_err(
                    "--fields",
                    format!(
                        "`{name}`: expected a comma-separated list of {}",
                        names.join(", ")
                    ),
                )
            })?;
        if fields.contains(&f) {
            return Err(arg_err("--fields", format!("`{name}` is listed twice")));
        }
        fields.push(f);
    }
    let mut at = Vec::new();
    for a in &args.at {
        let t = numbers("--at", a, 1, "a time T [s], e.g. 1.19")?[0];
        let stem = crate::case::snapshot_stem(t);
        if !index.iter().any(|r| r.stem == stem) {
            let listed: Vec<&str> = index.iter().map(|r| r.stem.as_str()).collect();
            return Err(arg_err(
                "--at",
                format!(
                    "`{a}`: no snapshot {stem} in the run's {INDEX}: expected one of its times \
                     ({})",
                    listed.join(", ")
                ),
            ));
        }
        if !at.contains(&stem) {
            at.push(stem);
        }
    }
    let mut spec = MeasureSpec {
        gauges,
        probes,
        profile,
        fields,
        at,
    };
    if spec.gauges.is_empty() && spec.probes.is_empty() && spec.profile.is_none() {
        spec.gauges = case.gauges.clone();
        spec.probes = case
            .probes
            .as_ref()
            .map_or(Vec::new(), |p| p.points.clone());
        if spec.gauges.is_empty() && spec.probes.is_empty() {
            return Err(arg_err(
                "--gauge",
                "the case has no gauges and no probe points: expected --gauge, --probe or \
                 --profile"
                    .into(),
            ));
        }
    }
    Ok(spec)
}

/// The run folder's case (`case.resolved.toml`) and snapshot index.
pub fn open(dir: &Path) -> Result<(Case, Vec<IndexRow>), InputError> {
    if !dir.is_dir() {
        return Err(InputError {
            file: dir.display().to_string(),
            key: String::new(),
            message: "expected the output folder of a run".into(),
        });
    }
    let resolved = dir.join(crate::case::resolved::FILE);
    if !resolved.is_file() {
        return Err(InputError {
            file: resolved.display().to_string(),
            key: String::new(),
            message: "missing: expected the output folder of a run (sph run writes this file)"
                .into(),
        });
    }
    let case = crate::case::load_case(&resolved, &[])?;
    let path = dir.join(INDEX);
    let file = path.display().to_string();
    let bad = |key: String, message: String| InputError {
        file: file.clone(),
        key,
        message,
    };
    let mut r = csv::Reader::from_path(&path).map_err(|e| {
        bad(
            String::new(),
            format!("cannot be read ({e}): expected the run's snapshot index (a case with run.snapshots or run.snapshot_every writes it)"),
        )
    })?;
    let mut rows: Vec<IndexRow> = Vec::new();
    for row in r.deserialize::<IndexRow>() {
        let row = row.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            bad(format!("line {line}"), format!("expected stem,t,step: {e}"))
        })?;
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(bad(
            String::new(),
            "lists no snapshots: expected a run with run.snapshots or run.snapshot_every".into(),
        ));
    }
    Ok((case, rows))
}

/// One snapshot's fluid, by particle number.
struct Snapshot {
    id: Vec<u32>,
    /// `x, y, vx, vy, rho` per particle.
    v: Vec<[f64; 5]>,
}

/// Reads `STEM.csv` of the folder (header `id,x,y,vx,vy,rho,p`).
fn read_snapshot(path: &Path) -> Result<Snapshot, InputError> {
    let file = path.display().to_string();
    let bad = |key: String, message: String| InputError {
        file: file.clone(),
        key,
        message,
    };
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .map_err(|e| bad(String::new(), format!("cannot be read: {e}")))?;
    let header = r
        .headers()
        .map_err(|e| bad("line 1".into(), format!("not valid CSV: {e}")))?;
    if header.iter().ne(CSV_HEADER) {
        return Err(bad(
            "line 1".into(),
            format!("expected the header {}", CSV_HEADER.join(",")),
        ));
    }
    let mut s = Snapshot {
        id: Vec::new(),
        v: Vec::new(),
    };
    for rec in r.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            bad(format!("line {line}"), format!("not valid CSV: {e}"))
        })?;
        let line = format!("line {}", rec.position().map_or(0, |p| p.line()));
        let id = rec.get(0).and_then(|c| c.parse::<u32>().ok());
        let mut v = [0.0; 5];
        let mut ok = id.is_some() && rec.len() == CSV_HEADER.len();
        for (k, slot) in v.iter_mut().enumerate() {
            match rec.get(k + 1).and_then(|c| c.parse::<f64>().ok()) {
                Some(x) if x.is_finite() => *slot = x,
                _ => ok = false,
            }
        }
        let (Some(id), true) = (id, ok) else {
            return Err(bad(
                line,
                "expected a particle number and five finite numbers x,y,vx,vy,rho (and p)".into(),
            ));
        };
        s.id.push(id);
        s.v.push(v);
    }
    Ok(s)
}

/// Puts a snapshot's state into `sim` (the kernel's checkpoint format, with the time and step
/// of the index; the previous step's values, which no measurement reads, are the current
/// ones) and rebuilds what the instruments read.
fn restore<R: Real>(
    sim: &mut Simulation<'_, R>,
    snap: &Snapshot,
    row: &IndexRow,
    file: &str,
) -> Result<(), InputError> {
    let bad = |message: String| InputError {
        file: file.to_string(),
        key: String::new(),
        message,
    };
    let n = sim.n_fluid();
    if snap.id.len() != n {
        return Err(bad(format!(
            "{} particles: expected the {n} of the case in {}",
            snap.id.len(),
            crate::case::resolved::FILE
        )));
    }
    let mut head = Vec::with_capacity(header_len::<R>());
    head.extend_from_slice(MAGIC);
    head.extend_from_slice(&VERSION.to_le_bytes());
    head.extend_from_slice(&(R::BYTES as u32).to_le_bytes());
    for v in [n as u64, row.step, 0, 0] {
        head.extend_from_slice(&v.to_le_bytes());
    }
    let mut b = [0u8; sph_kernel::checkpoint::MAX_REAL_BYTES];
    R::from_f64(row.t).write_le_bytes(&mut b);
    head.extend_from_slice(&b[..R::BYTES]);
    let mut rec = vec![0u8; record_len::<R>()];
    sim.restore_checkpoint_from(|sink| {
        sink(&head);
        for (id, v) in snap.id.iter().zip(&snap.v) {
            rec[..4].copy_from_slice(&id.to_le_bytes());
            let vals = [v[0], v[1], v[2], v[3], v[4], v[2], v[3], v[4]];
            for (k, x) in vals.into_iter().enumerate() {
                R::from_f64(x).write_le_bytes(&mut b);
                let o = 4 + k * R::BYTES;
                rec[o..o + R::BYTES].copy_from_slice(&b[..R::BYTES]);
            }
            sink(&rec);
        }
    })
    .map_err(|e| {
        bad(format!(
            "does not fit the case in {}: {e}",
            crate::case::resolved::FILE
        ))
    })?;
    sim.prepare(&Sequential)
        .map_err(|e| bad(format!("its state cannot be measured: {e}")))
}

/// The surface height \[m\] at each gauge by the case's detector (as `sph run` records it).
fn heights<R: Real>(sim: &Simulation<'_, R>, case: &Case, xs: &[f64]) -> Vec<f64> {
    xs.iter()
        .map(|&x| {
            let y = sim.surface_height_at(R::from_f64(x)).to_f64();
            match case.gauge_detector {
                GaugeDetector::Density => y,
                GaugeDetector::Particles => super::particle_surface(sim, x, case.dx()).unwrap_or(y),
            }
        })
        .collect()
}

/// The fields at (x, y); NaN outside the grid.
fn fields_at<R: Real>(sim: &Simulation<'_, R>, fields: &[Field], x: f64, y: f64) -> Vec<f64> {
    let field = sim.fluid_field();
    let f = sim.fluid();
    let (x, y) = (R::from_f64(x), R::from_f64(y));
    fields
        .iter()
        .map(|k| {
            let r = match k {
                Field::P => field.pressure_at(x, y).map(|r| (r.p, r.fill)),
                Field::Rho => field.shepard_at(x, y, |_, _, rho| rho),
                Field::Vx => field.shepard_at(x, y, |b, _, _| f.vx[b]),
                Field::Vy => field.shepard_at(x, y, |b, _, _| f.vy[b]),
                Field::Fill => field.shepard_at(x, y, |_, _, _| R::ZERO),
            };
            r.map_or(f64::NAN, |(v, fill)| {
                if *k == Field::Fill { fill } else { v }.to_f64()
            })
        })
        .collect()
}

/// Measures the snapshots of the run folder `dir` (see the module docs).
pub fn measure(
    dir: &Path,
    case: &Case,
    index: &[IndexRow],
    spec: &MeasureSpec,
) -> Result<Measurement, RunError> {
    match case.precision {
        crate::case::Precision::F64 => measure_on::<f64>(dir, case, index, spec),
        crate::case::Precision::F32 => measure_on::<f32>(dir, case, index, spec),
        crate::case::Precision::Fixed => measure_on::<sph_kernel::Fx>(dir, case, index, spec),
    }
}

fn measure_on<R: Real>(
    dir: &Path,
    case: &Case,
    index: &[IndexRow],
    spec: &MeasureSpec,
) -> Result<Measurement, RunError> {
    let cfg = case.scene_config()?;
    let scene = super::scene_of::<R>(case, &cfg)?;
    let mut store = super::HostStore::try_for_scene(&scene).map_err(|e| {
        RunError::Io(format!(
            "the buffers of {} particles could not be allocated: {e}",
            scene.sizes.fluid
        ))
    })?;
    let mut sim = store
        .simulation(scene)
        .map_err(|e| RunError::Io(format!("internal: {e}")))?;
    // The level of `gauges.level = "initial"`: the same detector on the state at t = 0,
    // which the case gives (the run's first gauge sample).
    let level: Vec<f64> = match case.gauge_level {
        GaugeLevel::Depth => vec![case.depth(); spec.gauges.len()],
        GaugeLevel::Initial => {
            if let Some(w) = &case.initial {
                w.place(&cfg, &mut sim);
            }
            sim.prepare(&Sequential)
                .map_err(|e| RunError::Io(format!("internal: the state at t = 0: {e}")))?;
            heights(&sim, case, &spec.gauges)
        }
    };
    let rows: Vec<&IndexRow> = index
        .iter()
        .filter(|r| spec.at.is_empty() || spec.at.contains(&r.stem))
        .collect();
    let mut m = Measurement {
        eta: vec![Vec::new(); spec.gauges.len()],
        probes: vec![vec![Vec::new(); spec.fields.len()]; spec.probes.len()],
        ..Measurement::default()
    };
    for row in rows {
        let path = dir.join(format!("{}.csv", row.stem));
        let snap = read_snapshot(&path)?;
        restore(&mut sim, &snap, row, &path.display().to_string())?;
        m.stems.push(row.stem.clone());
        m.t.push(row.t);
        for (k, y) in heights(&sim, case, &spec.gauges).into_iter().enumerate() {
            m.eta[k].push(y - level[k]);
        }
        for (k, &(x, y)) in spec.probes.iter().enumerate() {
            for (j, v) in fields_at(&sim, &spec.fields, x, y).into_iter().enumerate() {
                m.probes[k][j].push(v);
            }
        }
        if let Some(line) = &spec.profile {
            m.profile.push(
                (0..line.n)
                    .map(|k| {
                        let (x, y, _) = line.point(k);
                        fields_at(&sim, &spec.fields, x, y)
                    })
                    .collect(),
            );
        }
    }
    Ok(m)
}

/// The output files of a measurement: `(name, bytes)`, all made before any is written.
pub fn files(
    case: &Case,
    run_dir: &Path,
    spec: &MeasureSpec,
    m: &Measurement,
) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    if !spec.gauges.is_empty() {
        gauge_files(&mut out, case, run_dir, spec, m);
    }
    if !spec.probes.is_empty() {
        probe_files(&mut out, case, spec, m);
    }
    if let Some(line) = &spec.profile {
        profile_files(&mut out, case, spec, line, m);
    }
    out
}

/// A plotted series from its points.
fn marked(label: String, x: &[f64], y: &[f64], dashed: bool, markers: bool) -> Series {
    Series {
        label,
        x: x.to_vec(),
        y: y.to_vec(),
        dashed,
        markers,
        color: None,
    }
}

/// `gauges.csv` and `gauges.svg` (one panel per gauge, over the run's own record of a gauge at
/// the same x).
fn gauge_files(
    out: &mut Vec<(String, Vec<u8>)>,
    case: &Case,
    run_dir: &Path,
    spec: &MeasureSpec,
    m: &Measurement,
) {
    out.push((
        "gauges.csv".into(),
        crate::instruments::gauges::gauges_csv(&m.t, &m.eta),
    ));
    let definition = case
        .gauge_level
        .definition(case.depth(), case.gauge_detector);
    let run = run_gauges(run_dir);
    let panels: Vec<Panel> = spec
        .gauges
        .iter()
        .zip(&m.eta)
        .enumerate()
        .map(|(k, (&x, eta))| {
            let mut series = Vec::new();
            // The run's own record of a gauge at this x, as a line under the points.
            let recorded = case.gauges.iter().position(|&g| g == x).and_then(|j| {
                let (t, cols) = run.as_ref()?;
                Some(marked(
                    "run (gauges.csv)".into(),
                    t,
                    cols.get(j)?,
                    false,
                    false,
                ))
            });
            series.extend(recorded);
            series.push(marked("measured".into(), &m.t, eta, false, true));
            Panel {
                title: format!("WG{} (x = {x} m)", k + 1),
                x_label: "t [s]".into(),
                y_label: format!("{definition} [m]"),
                series,
                ..Default::default()
            }
        })
        .collect();
    let title = format!("{}: free-surface elevation at the snapshots", case.name);
    out.push((
        "gauges.svg".into(),
        panels_svg(&title, &panels, 2).into_bytes(),
    ));
}

/// `probes.csv` and `probes.svg` (one panel per field, a series per probe).
fn probe_files(out: &mut Vec<(String, Vec<u8>)>, case: &Case, spec: &MeasureSpec, m: &Measurement) {
    let mut names = Vec::new();
    let mut cols = Vec::new();
    for (k, per_field) in m.probes.iter().enumerate() {
        for (f, col) in spec.fields.iter().zip(per_field) {
            names.push(format!("P{}_{}", k + 1, f.name()));
            cols.push(col.clone());
        }
    }
    out.push((
        "probes.csv".into(),
        crate::instruments::probes::table_csv(&m.t, &names, &cols),
    ));
    let panels: Vec<Panel> = spec
        .fields
        .iter()
        .enumerate()
        .map(|(j, f)| Panel {
            title: format!("{} at the probes", f.name()),
            x_label: "t [s]".into(),
            y_label: f.label().into(),
            series: spec
                .probes
                .iter()
                .zip(&m.probes)
                .enumerate()
                .map(|(k, ((x, y), p))| {
                    marked(format!("P{} ({x}, {y})", k + 1), &m.t, &p[j], true, true)
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    let title = format!("{}: probes at the snapshots", case.name);
    out.push((
        "probes.svg".into(),
        panels_svg(&title, &panels, 2).into_bytes(),
    ));
}

/// `profile.csv` and `profile.svg` (one panel per field, a series per snapshot) along `line`.
fn profile_files(
    out: &mut Vec<(String, Vec<u8>)>,
    case: &Case,
    spec: &MeasureSpec,
    line: &Line,
    m: &Measurement,
) {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = ["t", "s", "x", "y"]
        .into_iter()
        .map(String::from)
        .chain(spec.fields.iter().map(|f| f.name().to_string()));
    w.write_record(header).expect("a CSV in memory");
    for (t, points) in m.t.iter().zip(&m.profile) {
        for (k, vals) in points.iter().enumerate() {
            let (x, y, s) = line.point(k);
            let row = [
                format!("{t:.6}"),
                format!("{s:.6}"),
                format!("{x:.6}"),
                format!("{y:.6}"),
            ]
            .into_iter()
            .chain(vals.iter().map(|v| format!("{v:.6e}")));
            w.write_record(row).expect("a CSV in memory");
        }
    }
    out.push((
        "profile.csv".into(),
        w.into_inner().expect("a CSV in memory"),
    ));
    let s: Vec<f64> = (0..line.n).map(|k| line.point(k).2).collect();
    let panels: Vec<Panel> = spec
        .fields
        .iter()
        .enumerate()
        .map(|(j, f)| Panel {
            title: format!(
                "{} from ({}, {}) to ({}, {})",
                f.name(),
                line.a.0,
                line.a.1,
                line.b.0,
                line.b.1
            ),
            x_label: "distance along the line [m]".into(),
            y_label: f.label().into(),
            series: m
                .t
                .iter()
                .zip(&m.profile)
                .map(|(t, points)| {
                    let y: Vec<f64> = points.iter().map(|v| v[j]).collect();
                    marked(format!("t = {t:.3} s"), &s, &y, false, false)
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    let title = format!("{}: profile at the snapshots", case.name);
    out.push((
        "profile.svg".into(),
        panels_svg(&title, &panels, 1).into_bytes(),
    ));
}

/// The run's `gauges.csv` (`t` and one column per gauge), if it has one that reads.
fn run_gauges(dir: &Path) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
    let mut r = csv::Reader::from_path(dir.join("gauges.csv")).ok()?;
    let (mut t, mut cols) = (Vec::new(), Vec::new());
    for rec in r.records() {
        let rec = rec.ok()?;
        let v: Vec<f64> = rec.iter().map(|c| c.parse().ok()).collect::<Option<_>>()?;
        cols.resize(v.len().saturating_sub(1), Vec::new());
        t.push(*v.first()?);
        for (c, x) in cols.iter_mut().zip(&v[1..]) {
            c.push(*x);
        }
    }
    Some((t, cols))
}

/// The output folder: `--out`, or `DIR/measure`; an error if it exists as something else than
/// a folder.
fn out_dir(args: &MeasureArgs) -> Result<PathBuf, InputError> {
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("measure"));
    if out.exists() && !out.is_dir() {
        return Err(InputError {
            file: out.display().to_string(),
            key: "--out".into(),
            message: "exists and is not a folder: expected a folder for the measurement's files"
                .into(),
        });
    }
    Ok(out)
}

/// `sph measure`: checks everything, measures, then writes the files; returns the paths
/// written.
pub fn run(args: &MeasureArgs) -> Result<Vec<PathBuf>, RunError> {
    let (case, index) = open(&args.dir)?;
    let spec = spec(args, &case, &index)?;
    let out = out_dir(args)?;
    let m = measure(&args.dir, &case, &index, &spec)?;
    let files = files(&case, &args.dir, &spec, &m);
    std::fs::create_dir_all(&out).doing(&out, "cannot create the folder")?;
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = out.join(name);
        write_atomic(&path, &bytes).at(&path)?;
        written.push(path);
    }
    Ok(written)
}
