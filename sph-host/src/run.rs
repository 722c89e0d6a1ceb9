//! Drives the kernel: allocation, the time loop, progress, gauges, snapshots, the summary.

use crate::case::{Case, CaseKind, InputError, Precision};
use crate::exec::Threads;
use crate::io::{key_value_csv, summary_case, write_atomic, write_atomic_with};
use crate::metrics;
use sha2::{Digest, Sha256};
use sph_kernel::{Buffers, Deriv, Error, Real, Scene, Simulation};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How a run ended badly.
#[derive(Debug)]
pub enum RunError {
    /// Bad input (exit status 2): nothing was written.
    Input(InputError),
    /// Numerical failure (exit status 3): the last good state was written.
    Numerical(String),
    /// Could not write output (exit status 1).
    Io(String),
}

impl From<InputError> for RunError {
    fn from(e: InputError) -> Self {
        RunError::Input(e)
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Input(e) => write!(f, "{e}"),
            RunError::Numerical(m) | RunError::Io(m) => f.write_str(m),
        }
    }
}

/// Options of one run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads (1 = sequential).
    pub threads: usize,
    /// No progress bar, no chatter.
    pub quiet: bool,
    /// Allow writing into a folder that holds another case's output.
    pub force: bool,
    /// Write output files (a sweep may only want the summary rows).
    pub write_files: bool,
    /// Write `checkpoint.bin` into the output folder every N steps.
    pub checkpoint_every: Option<u64>,
    /// Continue from this checkpoint.
    pub resume: Option<PathBuf>,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// `summary.csv` rows in order.
    pub summary: Vec<(String, String)>,
    /// SHA-256 of the state byte stream, hex.
    pub state_hash: String,
}

impl Outcome {
    /// A summary value by key.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.summary
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// Heap storage for the kernel's buffers (never a large array on the stack), sized for one
/// scene. Used by `sph run`, the tests and the benchmarks.
pub struct HostStore<R> {
    reals: Vec<R>,
    u32s: Vec<u32>,
    u8s: Vec<u8>,
    deriv: Vec<Deriv<R>>,
}

impl<R: Real> HostStore<R> {
    /// Zeroed vectors of the sizes `scene` needs.
    pub fn for_scene(scene: &Scene<R>) -> Self {
        let s = scene.sizes;
        HostStore {
            reals: vec![R::ZERO; s.reals()],
            u32s: vec![0; s.u32s()],
            u8s: vec![0; s.u8s()],
            deriv: vec![Deriv::ZERO; s.derivs()],
        }
    }

    /// A simulation of `scene` (the one this storage was sized for) over the storage.
    pub fn simulation(&mut self, scene: Scene<R>) -> Result<Simulation<'_, R>, Error> {
        let sizes = scene.sizes;
        let b = Buffers::split(
            &mut self.reals,
            &mut self.u32s,
            &mut self.u8s,
            &mut self.deriv,
            sizes,
        )?;
        Simulation::new(scene, b)
    }
}

/// Bytes the buffers of a scene need.
fn bytes_needed<R: Real>(s: &sph_kernel::Sizes) -> u128 {
    let real = std::mem::size_of::<R>() as u128;
    s.reals() as u128 * real
        + s.u32s() as u128 * 4
        + s.u8s() as u128
        + s.derivs() as u128 * std::mem::size_of::<Deriv<R>>() as u128
}

/// Available memory from /proc/meminfo (bytes), if readable.
fn mem_available() -> Option<u128> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// SHA-256 of the kernel's state byte stream (see `sph_kernel::checksum`).
pub fn state_hash<R: Real>(sim: &Simulation<'_, R>) -> String {
    let mut h = Sha256::new();
    sim.visit_state(|b| h.update(b));
    let mut s = String::new();
    for b in h.finalize() {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// Runs a case to its end time.
pub fn run_case(case: &Case, opts: &RunOptions) -> Result<Outcome, RunError> {
    match case.precision {
        Precision::F64 => simulate::<f64>(case, opts),
        Precision::F32 => simulate::<f32>(case, opts),
        Precision::Fixed => simulate::<sph_kernel::Fx>(case, opts),
    }
}

/// Validates a case's scene for its numeric backend without running it.
pub fn validate(case: &Case, cfg: &sph_kernel::SceneConfig<'_>) -> Result<(), InputError> {
    let to_input = |e: sph_kernel::SceneError| InputError {
        file: case.source.clone(),
        key: e.key.to_string(),
        message: format!("expected {}", e.expected),
    };
    match case.precision {
        Precision::F64 => Scene::<f64>::new(cfg).map(|_| ()).map_err(to_input),
        Precision::F32 => Scene::<f32>::new(cfg).map(|_| ()).map_err(to_input),
        Precision::Fixed => Scene::<sph_kernel::Fx>::new(cfg)
            .map(|_| ())
            .map_err(to_input),
    }
}

/// Checks the output folder before anything is written.
fn check_out_dir(case: &Case, opts: &RunOptions) -> Result<(), RunError> {
    if !opts.write_files {
        return Ok(());
    }
    let out = &opts.out;
    if out.exists() && !out.is_dir() {
        return Err(InputError {
            file: out.display().to_string(),
            key: "--out".into(),
            message: "exists and is not a directory".into(),
        }
        .into());
    }
    if let Some(other) = summary_case(out) {
        if other != case.name && !opts.force {
            return Err(InputError {
                file: out.display().to_string(),
                key: "--out".into(),
                message: format!(
                    "holds the output of case `{other}`, not `{}`: choose another --out or pass --force",
                    case.name
                ),
            }
            .into());
        }
    }
    Ok(())
}

/// What the host has recorded so far (saved in checkpoints with the kernel state).
pub(crate) struct Recorder {
    pub(crate) gauge_t: Vec<f64>,
    pub(crate) gauge_y: Vec<Vec<f64>>,
    pub(crate) snapshots_done: usize,
    /// The dam-break probe (kind = "dam_break"), sampled every `gauges.interval`.
    pub(crate) dam: Option<crate::dambreak::DamBreakProbe>,
}

/// Identifies the physics of a run: a checkpoint resumes only a run with the same
/// fingerprint (end time, snapshots and step limits may differ).
pub fn fingerprint(case: &Case, cfg: &sph_kernel::SceneConfig<'_>) -> String {
    format!("name={};precision={:?};{cfg:?}", case.name, case.precision)
}

fn simulate<R: Real>(case: &Case, opts: &RunOptions) -> Result<Outcome, RunError> {
    let cfg = case.scene_config()?;
    let scene = Scene::<R>::new(&cfg).map_err(|e| InputError {
        file: case.source.clone(),
        key: e.key.to_string(),
        message: format!("expected {}", e.expected),
    })?;
    let sizes = scene.sizes;
    let need = bytes_needed::<R>(&sizes);
    if let Some(avail) = mem_available() {
        if need > avail {
            return Err(InputError {
                file: case.source.clone(),
                key: "dx".into(),
                message: format!(
                    "{} particles need {:.1} GiB of buffers, more than the {:.1} GiB available: choose a larger dx",
                    sizes.fluid,
                    need as f64 / (1u64 << 30) as f64,
                    avail as f64 / (1u64 << 30) as f64
                ),
            }
            .into());
        }
    }
    check_out_dir(case, opts)?;
    let mut snapshots = case.snapshots.clone();
    snapshots.sort_by(f64::total_cmp);

    let mut store = HostStore::for_scene(&scene);
    let mut sim = store
        .simulation(scene)
        .map_err(|e| RunError::Io(format!("internal: {e}")))?;
    let fingerprint = fingerprint(case, &cfg);
    let mut rec = Recorder {
        gauge_t: Vec::new(),
        gauge_y: vec![Vec::new(); case.gauges.len()],
        snapshots_done: 0,
        dam: (case.kind == CaseKind::DamBreak)
            .then(|| crate::dambreak::DamBreakProbe::for_scene(&cfg)),
    };
    if let Some(path) = &opts.resume {
        crate::checkpoint::restore(path, &fingerprint, &mut sim, &mut rec)?;
    }
    if opts.write_files {
        std::fs::create_dir_all(&opts.out)
            .map_err(|e| RunError::Io(format!("{}: cannot create: {e}", opts.out.display())))?;
    }

    if cfg.ramp.is_some() && cfg.ramp_walls == sph_kernel::RampWalls::Mirror {
        eprintln!(
            "warning: ramp.walls = \"mirror\" reproduces the paper's unstable case (SPEC 3.3): \
             the pressure along the slope is noisier than with the dummy ramp and still water \
             is not at rest at the slope's foot (README, Boundary treatment); \
             ramp.walls = \"dummy\" with walls.method = \"dummy\" is the stable choice"
        );
    }
    let threads = Threads::new(opts.threads).map_err(RunError::Io)?;
    let n = sim.n_fluid();
    let t_end = R::from_f64(case.t_end);
    let max_steps = case.max_steps.unwrap_or(u64::MAX);
    let progress = crate::progress::Progress::new(sim.time().to_f64(), case.t_end, opts.quiet);
    let start = Instant::now();
    let mut failure: Option<Error> = None;
    // Dam-break samples at k * gauges.interval (the first step at or after each), from t = 0.
    let dam_interval = cfg.gauge_interval;
    let mut dam_next = rec
        .dam
        .as_ref()
        .and_then(|p| p.times().last())
        .map_or(0, |&t| (t / dam_interval).floor() as u64 + 1);
    let mut dam_sample = |sim: &Simulation<'_, R>, rec: &mut Recorder| {
        let Some(probe) = rec.dam.as_mut() else {
            return;
        };
        let t = sim.time().to_f64();
        if t < dam_next as f64 * dam_interval {
            return;
        }
        while dam_next as f64 * dam_interval <= t {
            dam_next += 1;
        }
        // Only the points near the floor or the back wall matter (`DamProbe::reach`).
        let f = sim.fluid();
        let reach = probe.reach();
        let (x, y): (Vec<f64>, Vec<f64>) =
            f.x.iter()
                .zip(f.y)
                .map(|(a, b)| (a.to_f64(), b.to_f64()))
                .filter(|&(a, b)| !(a >= reach && b >= reach))
                .unzip();
        probe.sample(t, &x, &y);
    };
    dam_sample(&sim, &mut rec);
    while sim.time() < t_end && sim.steps() < max_steps {
        // Snapshots of the state at the first step at or after each listed time.
        while rec.snapshots_done < snapshots.len()
            && sim.time().to_f64() >= snapshots[rec.snapshots_done]
        {
            if opts.write_files {
                write_snapshot(
                    &sim,
                    &opts.out,
                    &format!("snapshot_t{:.3}", snapshots[rec.snapshots_done]),
                )?;
            }
            rec.snapshots_done += 1;
        }
        match threads.step(&mut sim) {
            Ok(_) => {}
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
        dam_sample(&sim, &mut rec);
        if let Some(s) = sim.gauge_sample() {
            rec.gauge_t.push(s.t.to_f64());
            for (k, y) in s.y.iter().enumerate() {
                rec.gauge_y[k].push(y.to_f64());
            }
        }
        if let (Some(every), true) = (opts.checkpoint_every, opts.write_files) {
            if sim.steps().is_multiple_of(every) {
                crate::checkpoint::write(
                    &opts.out.join("checkpoint.bin"),
                    &fingerprint,
                    &sim,
                    &rec,
                )?;
            }
        }
        if sim.steps() % 64 == 0 {
            progress.update(sim.time().to_f64(), sim.steps());
        }
    }
    progress.finish();
    let wall_s = start.elapsed().as_secs_f64();
    let steps = sim.steps();
    let hash = state_hash(&sim);

    let mut summary: Vec<(String, String)> = vec![
        ("case".into(), case.name.clone()),
        (
            "status".into(),
            if failure.is_some() {
                "failed".into()
            } else {
                "ok".into()
            },
        ),
        ("effects".into(), case.effects()),
        ("precision".into(), R::NAME.into()),
        ("dx".into(), case.dx().to_string()),
        ("particles".into(), n.to_string()),
        ("steps".into(), steps.to_string()),
        ("t_end".into(), sim.time().to_f64().to_string()),
        ("threads".into(), opts.threads.to_string()),
        ("wall_s".into(), format!("{wall_s:.3}")),
        (
            "particle_steps_per_s".into(),
            format!("{:.0}", n as f64 * steps as f64 / wall_s.max(1e-9)),
        ),
        ("state_hash".into(), hash.clone()),
        (
            "wall_reflections".into(),
            sim.wall_reflections().to_string(),
        ),
    ];
    match case.kind {
        CaseKind::StillWater => still_water_metrics(case, &sim, &mut summary),
        CaseKind::FaultRupture => gauge_metrics(case, &rec, &mut summary),
        CaseKind::DamBreak => summary.extend(rec.dam.iter().flat_map(|p| p.metrics())),
        CaseKind::Generic => {}
    }
    if opts.write_files {
        if !rec.gauge_t.is_empty() {
            write_gauges(&opts.out, case, &rec)?;
        }
        if let Some(p) = &rec.dam {
            p.write_outputs(&opts.out)
                .map_err(|e| RunError::Io(format!("{}: {e}", opts.out.display())))?;
        }
        write_atomic(
            &opts.out.join("summary.csv"),
            key_value_csv(&summary).as_bytes(),
        )
        .map_err(|e| RunError::Io(format!("{}: {e}", opts.out.display())))?;
    }
    if let Some(e) = failure {
        let mut msg = format!("{}: {e}", case.source);
        if opts.write_files {
            write_snapshot(&sim, &opts.out, "last_good")?;
            let _ = write!(
                msg,
                "; last good state (t = {:.6} s) written to {}",
                sim.time().to_f64(),
                opts.out.join("last_good.csv").display()
            );
        }
        return Err(RunError::Numerical(msg));
    }
    Ok(Outcome {
        summary,
        state_hash: hash,
    })
}

/// The storage slots of a fluid view in order of particle number: `order[i]` is the slot of
/// particle `i` (the kernel keeps the fluid in cell order; output lists particles by number).
/// Slots are `u32` like the kernel's particle numbers (4 bytes a particle in a snapshot step).
pub fn id_order(id: &[u32]) -> Vec<u32> {
    let mut order = vec![0u32; id.len()];
    for (s, &i) in id.iter().enumerate() {
        if let Some(o) = order.get_mut(i as usize) {
            *o = s as u32;
        }
    }
    order
}

fn still_water_metrics<R: Real>(
    case: &Case,
    sim: &Simulation<'_, R>,
    summary: &mut Vec<(String, String)>,
) {
    let f = sim.fluid();
    let (rho0, g, d) = (case.rho0(), case.gravity(), case.depth());
    let y: Vec<f64> = f.y.iter().map(|v| v.to_f64()).collect();
    // Pressure from the final density (the stored P is from the start of the last step).
    let eos = sim.scene().eos;
    let p: Vec<f64> = f.rho.iter().map(|&r| eos.pressure(r).to_f64()).collect();
    let scale = rho0 * g * d;
    let err = metrics::rms_rel(&y, &p, |y| rho0 * g * (d - y), scale);
    let b = eos.b.to_f64();
    let err_wc = metrics::rms_rel(
        &y,
        &p,
        |y| metrics::wc_equilibrium_pressure(y, rho0 * d, b, rho0, g),
        scale,
    );
    let max_speed =
        f.vx.iter()
            .zip(f.vy)
            .map(|(a, b)| (a.to_f64() * a.to_f64() + b.to_f64() * b.to_f64()).sqrt())
            .fold(0.0, f64::max);
    let y_max = y.iter().cloned().fold(f64::MIN, f64::max);
    let x_min = f.x.iter().map(|v| v.to_f64()).fold(f64::MAX, f64::min);
    let x_max = f.x.iter().map(|v| v.to_f64()).fold(f64::MIN, f64::max);
    let y_min = y.iter().cloned().fold(f64::MAX, f64::min);
    let mass: f64 = f.m.to_f64() * f.x.len() as f64;
    summary.push(("pressure_rms_error_rel".into(), format!("{err:.6e}")));
    summary.push(("pressure_rms_error_rel_wc".into(), format!("{err_wc:.6e}")));
    summary.push(("max_speed".into(), format!("{max_speed:.6e}")));
    summary.push(("surface_rise_max".into(), format!("{:.6e}", y_max - d)));
    summary.push(("x_min".into(), format!("{x_min:.6e}")));
    summary.push(("x_max".into(), format!("{x_max:.6e}")));
    summary.push(("y_min".into(), format!("{y_min:.6e}")));
    summary.push(("mass".into(), format!("{mass:.17e}")));
}

fn gauge_metrics(case: &Case, rec: &Recorder, summary: &mut Vec<(String, String)>) {
    let eta = etas(rec);
    let mut crests = Vec::new();
    for (k, e) in eta.iter().enumerate() {
        let c = metrics::crest(&rec.gauge_t, e);
        crests.push(c);
        summary.push((
            format!("amplitude_wg{}", k + 1),
            c.map(|c| format!("{:.6e}", c.1)).unwrap_or("nan".into()),
        ));
        summary.push((
            format!("crest_time_wg{}", k + 1),
            c.map(|c| format!("{:.6}", c.0)).unwrap_or("nan".into()),
        ));
    }
    if eta.len() >= 8 {
        let dist = case.gauges[7] - case.gauges[3];
        let speed = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) if b > a => format!("{:.6}", dist / (b - a)),
            _ => "nan".into(),
        };
        let (c4, c8) = (crests[3], crests[7]);
        summary.push((
            "wave_speed_peaks".into(),
            speed(c4.map(|c| c.0), c8.map(|c| c.0)),
        ));
        let z4 = c4.and_then(|c| metrics::zero_down_crossing(&rec.gauge_t, &eta[3], c.0));
        let z8 = c8.and_then(|c| metrics::zero_down_crossing(&rec.gauge_t, &eta[7], c.0));
        summary.push(("wave_speed_zero_crossings".into(), speed(z4, z8)));
        if let Some((_, a4)) = c4 {
            let v = (case.gravity() * (case.depth() + a4)).sqrt();
            summary.push(("phase_speed_wg4".into(), format!("{v:.6}")));
        }
        // Relative error of the crest speed against the paper's SPH figure (SPEC 3.5).
        let err = match (c4, c8) {
            (Some(a), Some(b)) if b.0 > a.0 => format!(
                "{:.6}",
                (dist / (b.0 - a.0) - PAPER_SPEED).abs() / PAPER_SPEED
            ),
            _ => "nan".into(),
        };
        summary.push(("wave_speed_error_rel".into(), err));
    }
}

/// The paper's SPH wave speed between WG4 and WG8 \[m/s\] (SPEC 3.5).
const PAPER_SPEED: f64 = 1.74;

/// Elevations: surface height minus the still-water level found by the same detector at the
/// first sample (t = 0), which cancels the detector's offset below the true surface.
fn etas(rec: &Recorder) -> Vec<Vec<f64>> {
    rec.gauge_y
        .iter()
        .map(|ys| {
            let y0 = ys.first().copied().unwrap_or(0.0);
            ys.iter().map(|y| y - y0).collect()
        })
        .collect()
}

fn write_gauges(out: &Path, case: &Case, rec: &Recorder) -> Result<(), RunError> {
    let eta = etas(rec);
    let mut s = String::from("t");
    for k in 0..eta.len() {
        let _ = write!(s, ",WG{}", k + 1);
    }
    s.push('\n');
    for (i, t) in rec.gauge_t.iter().enumerate() {
        let _ = write!(s, "{t:.6}");
        for e in &eta {
            let _ = write!(s, ",{:.6e}", e[i]);
        }
        s.push('\n');
    }
    write_atomic(&out.join("gauges.csv"), s.as_bytes())
        .map_err(|e| RunError::Io(format!("{}: {e}", out.display())))?;
    // The eight gauge series in the layout of the paper's Fig. 10 (two columns).
    let panels: Vec<crate::plot::Panel> = eta
        .iter()
        .enumerate()
        .map(|(k, e)| crate::plot::Panel {
            title: format!("WG{} (x = {} m)", k + 1, case.gauges[k]),
            x_label: "t [s]".into(),
            y_label: "eta [m]".into(),
            series: vec![crate::plot::Series {
                label: String::new(),
                x: rec.gauge_t.clone(),
                y: e.clone(),
                dashed: false,
                markers: false,
                color: None,
            }],
            ..Default::default()
        })
        .collect();
    let svg = crate::plot::panels_svg(
        &format!("{}: free-surface elevation at the gauges", case.name),
        &panels,
        2,
    );
    write_atomic(&out.join("gauges.svg"), svg.as_bytes())
        .map_err(|e| RunError::Io(format!("{}: {e}", out.display())))
}

/// One field of a snapshot: the fluid's values by particle number (`order[i]` is the slot of
/// particle `i`), then the boundary points'.
struct Rows<'a, R> {
    order: &'a [u32],
    fluid: &'a [R],
    bnd: &'a [R],
}

impl<R: Real> crate::column::Column for Rows<'_, R> {
    fn len(&self) -> usize {
        self.order.len() + self.bnd.len()
    }
    fn at(&self, i: usize) -> f64 {
        match self.order.get(i) {
            Some(&s) => self.fluid[s as usize].to_f64(),
            None => self.bnd[i - self.order.len()].to_f64(),
        }
    }
}

/// Writes the fluid state as CSV (`x,y,vx,vy,rho,p`, shortest round-trip decimals), as legacy
/// VTK with the ghost points of the last step (kind 0 = fluid, 1 = ghost or dummy), and, for a
/// scene with a plate, pictures of the pressure and the vertical velocity near the plate
/// (the paper's Figs 15-17).
fn write_snapshot<R: Real>(
    sim: &Simulation<'_, R>,
    out: &Path,
    stem: &str,
) -> Result<(), RunError> {
    let io_err = |e: std::io::Error| RunError::Io(format!("{}: {e}", out.display()));
    let f = sim.fluid();
    let eos = sim.scene().eos;
    let t = sim.time().to_f64();
    // Rows by particle number (the kernel stores the fluid in cell order), then the boundary
    // points. The files stream to disk (the text of a 250,000-particle snapshot is about
    // 65 MB), each value read from the kernel's arrays through the order: no copy of a field.
    let order = id_order(f.id);
    let b = sim.boundary();
    let n = order.len();
    let field = |fluid, bnd| Rows {
        order: &order,
        fluid,
        bnd,
    };
    let (x, y, vx, vy, rho) = (
        field(f.x, b.x),
        field(f.y, b.y),
        field(f.vx, b.vx),
        field(f.vy, b.vy),
        field(f.rho, b.rho),
    );
    let p = crate::column::Indexed(n + b.p.len(), |i: usize| match order.get(i) {
        Some(&s) => eos.pressure(f.rho[s as usize]).to_f64(),
        None => b.p[i - n].to_f64(),
    });
    use crate::column::Column;
    write_atomic_with(&out.join(format!("{stem}.csv")), |w| {
        writeln!(w, "# t = {t} s, step {}", sim.steps())?;
        w.write_all(b"x,y,vx,vy,rho,p\n")?;
        for i in 0..n {
            writeln!(
                w,
                "{},{},{},{},{},{}",
                x.at(i),
                y.at(i),
                vx.at(i),
                vy.at(i),
                rho.at(i),
                p.at(i)
            )?;
        }
        Ok(())
    })
    .map_err(io_err)?;

    // VTK: fluid then boundary points.
    let mut kinds = vec![0u8; n];
    kinds.resize(x.len(), 1);
    write_atomic_with(&out.join(format!("{stem}.vtk")), |w| {
        crate::vtk::polydata(
            w,
            &format!("sph snapshot t = {t} s"),
            &x,
            &y,
            &[
                crate::vtk::PointField {
                    name: "pressure",
                    values: &p,
                },
                crate::vtk::PointField {
                    name: "density",
                    values: &rho,
                },
            ],
            &[crate::vtk::VectorField {
                name: "velocity",
                x: &vx,
                y: &vy,
            }],
            &kinds,
        )
    })
    .map_err(io_err)?;
    drop(kinds);

    if let Some(plate) = &sim.scene().plate {
        let x1 = plate.x1.to_f64();
        let dx = sim.scene().dx.to_f64();
        let bounds = (0.0, (2.5 * x1).min(sim.scene().length.to_f64()), 0.0, 0.45);
        // The fluid rows only (the pictures read their window from the kernel's arrays).
        let (x, y, vy) = (field(f.x, &[]), field(f.y, &[]), field(f.vy, &[]));
        let p = crate::column::Indexed(n, |i: usize| p.at(i));
        let (x, y, vy, p) = (&x, &y, &vy, &p);
        let top = plate.motion.state(sim.time()).top.to_f64();
        let title = format!(
            "pressure [Pa], t = {t:.3} s (plate top {:.1} mm)",
            top * 1000.0
        );
        let picture = |name: &str, title: &str, v: &dyn Column, label: &str| {
            write_atomic_with(&out.join(format!("{stem}_{name}.svg")), |w| {
                crate::plot::field_svg(w, title, x, y, v, label, bounds, 0.5 * dx, None)
            })
            .map_err(io_err)
        };
        picture("pressure", &title, p, "P [Pa]")?;
        let title = format!("vertical velocity [m/s], t = {t:.3} s");
        picture("vy", &title, vy, "v [m/s]")?;
    }
    Ok(())
}
