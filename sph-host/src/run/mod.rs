//! Drives the kernel: allocation, the time loop, progress, gauges, snapshots, the summary.

pub mod checkpoint;
pub mod exec;
pub mod measure;
pub mod progress;

use crate::analysis::metrics;
use crate::case::{Case, CaseKind, GaugeDetector, GaugeLevel, Precision};
use crate::error::{InputError, IoContext as _, RunError};
use crate::output::io::{err_line, key_value_csv, summary_case, write_atomic, write_atomic_with};
use crate::run::exec::Threads;
use sha2::{Digest, Sha256};
use sph_kernel::{Buffers, Deriv, Error, Real, Scene, Simulation};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Several output errors in one line.
fn joined(errors: &[RunError]) -> String {
    errors
        .iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("; ")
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
    /// Allow writing into a folder that holds another case's output, a checkpoint of this
    /// case with other settings (recorded in the folder's [`FOLDER_RECORD`] at the start of
    /// the run that wrote it), the files of a run with other outputs (removed), or the
    /// checkpoint of an interrupted run (kept aside, see [`crate::output::folder`]).
    pub force: bool,
    /// Write output files (a sweep may only want the summary rows).
    pub write_files: bool,
    /// Write `checkpoint.bin` into the output folder every N steps.
    pub checkpoint_every: Option<u64>,
    /// Continue from this checkpoint.
    pub resume: Option<PathBuf>,
}

impl RunOptions {
    /// A run as a sweep point or a test makes it: into `out`, on one thread, without progress
    /// output, its files written, no `--force`, no checkpoints, from the start.
    pub fn quiet(out: PathBuf) -> Self {
        RunOptions {
            out,
            threads: 1,
            quiet: true,
            force: false,
            write_files: true,
            checkpoint_every: None,
            resume: None,
        }
    }
}

/// Options of `sph run` beyond [`RunOptions`] (which sweeps and tests build as they are):
/// checkpoints by simulated time and by wall-clock interval.
#[derive(Debug, Clone, Default)]
pub struct RunExtra {
    /// Write `checkpoint.bin` at the first step at or after every multiple of this many
    /// seconds of simulated time.
    pub checkpoint_every_t: Option<f64>,
    /// Write `checkpoint.bin` after the first step once this much wall-clock time has passed
    /// since the run started or since the last checkpoint.
    pub checkpoint_every_wall: Option<Duration>,
    /// The pair loop's instruction set (`None`: the widest this CPU has). Every path gives the
    /// same bits; only the speed differs.
    pub vector_path: Option<sph_kernel::Checked>,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// `summary.csv` rows in order.
    pub summary: Vec<(String, String)>,
    /// SHA-256 of the state byte stream, hex.
    pub state_hash: String,
    /// The gauges' sample times \[s\] (empty without gauges).
    pub gauge_t: Vec<f64>,
    /// The free-surface elevation eta \[m\] of each gauge at each sample time, as
    /// `gauges.csv` has it (measured from `gauges.level`).
    pub gauge_eta: Vec<Vec<f64>>,
    /// The signal (SIGINT 2, SIGHUP 1, SIGTERM 15) that stopped the run between two steps,
    /// after which it wrote `checkpoint.bin` and a summary with `status,interrupted`; `None`
    /// for a run that reached its end.
    pub interrupted_by: Option<i32>,
}

/// The signal caught by [`catch_signals`]' handlers (0: none yet).
static SIGNAL: AtomicUsize = AtomicUsize::new(0);

/// Catches SIGINT, SIGTERM and SIGHUP: the first is only recorded in an atomic flag, which
/// the time loop reads between steps: the run then finishes its step, writes a checkpoint and
/// a summary with `status,interrupted`, and returns with [`Outcome::interrupted_by`] set (a
/// sweep's points all do, and the sweep stops). A second signal ends the process at once with
/// status 128 + the signal, saying that no checkpoint of the step in progress was written and
/// which one (if any) still resumes. A signal that was ignored when the program started (as
/// `nohup` ignores SIGHUP) stays ignored. Without this call (a library user) signals keep
/// their default action. Call it once.
pub fn catch_signals() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let all = [SIGINT, SIGTERM, SIGHUP];
    let ignored = crate::analysis::limits::ignored_signals(&all);
    let caught: Vec<i32> = all.into_iter().filter(|s| !ignored.contains(s)).collect();
    let mut signals = signal_hook::iterator::Signals::new(&caught)?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            for sig in signals.forever() {
                let first = SIGNAL
                    .compare_exchange(0, sig as usize, Ordering::SeqCst, Ordering::SeqCst)
                    .is_ok();
                if first {
                    continue;
                }
                let resumes = match crate::run::checkpoint::newest() {
                    Some((p, step, t)) if p.is_file() => format!(
                        "; the last checkpoint written, {} (step {step}, t = {t} s), still resumes",
                        p.display()
                    ),
                    _ => "; there is no earlier checkpoint to resume".into(),
                };
                err_line(&format!(
                    "error: a second signal ({}): stopped at once, without writing a checkpoint \
                     or a summary of the step in progress{resumes}",
                    signal_name(sig)
                ));
                std::process::exit(128 + sig);
            }
        })?;
    Ok(())
}

/// The signal caught since the handlers were installed, if any.
pub fn signal_caught() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s as i32),
    }
}

/// The name of a signal caught by [`catch_signals`].
pub fn signal_name(sig: i32) -> &'static str {
    signal_hook::low_level::signal_name(sig).unwrap_or("a signal")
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

    /// [`HostStore::for_scene`], or the error of an allocation that failed (instead of an
    /// abort).
    pub fn try_for_scene(scene: &Scene<R>) -> Result<Self, std::collections::TryReserveError> {
        fn zeroed<T: Clone>(
            n: usize,
            zero: T,
        ) -> Result<Vec<T>, std::collections::TryReserveError> {
            let mut v = Vec::new();
            v.try_reserve_exact(n)?;
            v.resize(n, zero);
            Ok(v)
        }
        let s = scene.sizes;
        Ok(HostStore {
            reals: zeroed(s.reals(), R::ZERO)?,
            u32s: zeroed(s.u32s(), 0)?,
            u8s: zeroed(s.u8s(), 0)?,
            deriv: zeroed(s.derivs(), Deriv::ZERO)?,
        })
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

/// Runs a case to its end time. The output folder is locked for the whole run (a second run
/// into it is refused, exit status 2) and records the case's fingerprint before the first step
/// (see [`RunOptions::force`]).
pub fn run_case(case: &Case, opts: &RunOptions) -> Result<Outcome, RunError> {
    run_case_with(case, opts, &RunExtra::default())
}

/// [`run_case`] with the options of [`RunExtra`].
pub fn run_case_with(
    case: &Case,
    opts: &RunOptions,
    extra: &RunExtra,
) -> Result<Outcome, RunError> {
    let ckpt = opts.out.join(crate::output::folder::CHECKPOINT);
    crate::run::checkpoint::forget(&ckpt);
    let r = match case.precision {
        Precision::F64 => simulate::<f64>(case, opts, extra),
        Precision::F32 => simulate::<f32>(case, opts, extra),
        Precision::Fixed => simulate::<sph_kernel::Fx>(case, opts, extra),
    };
    // An output error after this run wrote (or resumed) a checkpoint: it still resumes.
    r.map_err(|e| match crate::run::checkpoint::last(&ckpt) {
        Some((step, t)) if ckpt.is_file() => e.with_note(format!(
            "the checkpoint of step {step} (t = {t} s) in {} still resumes this run: \
             resume with: {}",
            ckpt.display(),
            crate::output::folder::resume_command(&ckpt, &opts.out)
        )),
        _ => e,
    })
}

/// The kernel's scene of a case (`cfg`: [`Case::scene_config`]) on the backend `R`, with an
/// initial wave's deeper block (the host places the wave over it:
/// [`crate::case::initial::Solitary::place`]); a scene the kernel refuses is the input error that
/// `sph run` reports.
pub fn scene_of<R: Real>(
    case: &Case,
    cfg: &sph_kernel::SceneConfig<'_>,
) -> Result<Scene<R>, InputError> {
    let block = case.initial.map(|w| w.block_config(cfg));
    let kcfg = block.as_ref().unwrap_or(cfg);
    Scene::<R>::new(kcfg).map_err(|e| scene_error::<R>(case, kcfg, e))
}

/// Validates a case's scene for its numeric backend without running it.
pub fn validate(case: &Case, cfg: &sph_kernel::SceneConfig<'_>) -> Result<(), InputError> {
    let block = case.initial.map(|w| w.block_config(cfg));
    let cfg = block.as_ref().unwrap_or(cfg);
    match case.precision {
        Precision::F64 => Scene::<f64>::new(cfg)
            .map(|_| ())
            .map_err(|e| scene_error::<f64>(case, cfg, e)),
        Precision::F32 => Scene::<f32>::new(cfg)
            .map(|_| ())
            .map_err(|e| scene_error::<f32>(case, cfg, e)),
        Precision::Fixed => Scene::<sph_kernel::Fx>::new(cfg)
            .map(|_| ())
            .map_err(|e| scene_error::<sph_kernel::Fx>(case, cfg, e)),
    }
}

/// The input error of a scene the kernel refused. The kernel names `precision` when the
/// numeric backend cannot hold one of the scene's constants; the constant comes from a key
/// (`c_s`, `viscosity.nu`, `dx`), which is named instead, with the value that does not fit.
fn scene_error<R: Real>(
    case: &Case,
    cfg: &sph_kernel::SceneConfig<'_>,
    e: sph_kernel::SceneError,
) -> InputError {
    let mut err = InputError {
        file: case.source.clone(),
        key: e.key.to_string(),
        message: format!("expected {}", e.expected),
    };
    crate::case::origin::bound(cfg, &mut err);
    if e.key != "precision" {
        return err;
    }
    // The constants the kernel checks (sph_kernel::Scene::new), each with the key it comes from.
    let h = cfg.h_over_dx * cfg.dx;
    let a_d = 7.0 / (4.0 * std::f64::consts::PI * h * h);
    let c_s = cfg.c_s.unwrap_or_else(|| 10.0 * (cfg.g * cfg.depth).sqrt());
    let b = c_s * c_s * cfg.rho0 / 7.0;
    let mut constants = vec![
        ("dx", "the kernel's 5 a_d / h^2", 5.0 * a_d / (h * h)),
        ("dx", "the kernel's a_d", a_d),
        ("c_s", "B = c_s^2 rho0 / 7", b),
        ("c_s", "1 / B = 7 / (c_s^2 rho0)", 1.0 / b),
        (
            "dx",
            "the particle mass rho0 dx^2",
            cfg.rho0 * cfg.dx * cfg.dx,
        ),
        ("dx", "0.01 h^2", 0.01 * h * h),
        ("dx", "dx / 10", cfg.dx / 10.0),
    ];
    if let sph_kernel::Viscosity::Laminar { nu } = cfg.viscosity {
        constants.push(("viscosity.nu", "nu", nu));
    }
    let fits = |v: f64| (R::from_f64(v).to_f64() - v).abs() <= 1e-3 * v.abs();
    if let Some((key, what, v)) = constants.into_iter().find(|c| !fits(c.2)) {
        err.key = key.into();
        err.message = format!(
            "{what} = {v:e} does not fit the `{}` backend to 0.1 %: expected a value it holds \
             (or precision = \"f64\"; fixed point: dx >= ~5 mm, see sph_kernel::fixed_point)",
            R::NAME
        );
    }
    err
}

/// The file in an output folder that records, from the start of a run, which case and which
/// settings the folder holds (`key,value` rows `case` and `fingerprint`, a SHA-256 of the
/// run's physics).
pub const FOLDER_RECORD: &str = "run.csv";

/// Checks the output path before anything is written (it exists only as a folder).
fn check_out_path(opts: &RunOptions) -> Result<(), RunError> {
    let out = &opts.out;
    let bad = |m: String| -> RunError {
        InputError {
            file: out.display().to_string(),
            key: "--out".into(),
            message: m,
        }
        .into()
    };
    if let Ok(m) = std::fs::symlink_metadata(out) {
        if m.file_type().is_symlink() && std::fs::metadata(out).is_err() {
            let target = std::fs::read_link(out)
                .map(|t| t.display().to_string())
                .unwrap_or_default();
            return Err(bad(format!(
                "is a symlink to `{target}`, which does not exist: expected a folder"
            )));
        }
    }
    if out.exists() && !out.is_dir() {
        return Err(bad("exists and is not a directory".into()));
    }
    // A file in the path (`--out file/sub`): the folder can never be made.
    if let Some(a) = out
        .ancestors()
        .skip(1)
        .find(|a| !a.as_os_str().is_empty() && std::fs::symlink_metadata(a).is_ok())
    {
        if !a.is_dir() {
            return Err(bad(format!(
                "`{}` is not a directory: expected a folder path",
                a.display()
            )));
        }
    }
    Ok(())
}

/// The folder of a run, locked for as long as the value lives.
struct OutFolder {
    lock: crate::output::io::FolderLock,
    /// The manifest of the files this run writes.
    recording: crate::output::folder::Recording,
}

impl OutFolder {
    /// An error unless `dir` is still the folder this run locked: nothing may be written into
    /// a folder that replaced it (another run may own that one).
    fn check(&self, dir: &Path) -> Result<(), RunError> {
        if self.lock.holds(dir) {
            return Ok(());
        }
        Err(RunError::Io(format!(
            "{}: the output folder was removed or replaced while this run was writing into it; \
             nothing more is written there (rerun into a folder left alone)",
            dir.display()
        )))
    }
}

/// Creates and locks the output folder, refuses one that holds another case's output (or a
/// checkpoint of other settings of this case) unless `--force`, checks that it is writable,
/// removes temporary files a killed run left, and records this run's case and fingerprint.
fn open_out_folder(
    case: &Case,
    opts: &RunOptions,
    fingerprint: &str,
) -> Result<OutFolder, RunError> {
    let out = &opts.out;
    let shown = out.display().to_string();
    let input = |m: String| -> RunError {
        InputError {
            file: shown.clone(),
            key: "--out".into(),
            message: m,
        }
        .into()
    };
    std::fs::create_dir_all(out).doing(out, "cannot create the folder")?;
    let lock = crate::output::io::FolderLock::try_new(out)
        .doing(out, "cannot lock the folder")?
        .ok_or_else(|| {
            input(
                "another sph run is writing into this folder: wait for it or choose another --out"
                    .into(),
            )
        })?;
    let record = out.join(FOLDER_RECORD);
    let recorded = std::fs::read_to_string(&record).ok().map(|t| {
        let get = |k: &str| {
            t.lines()
                .find_map(|l| l.strip_prefix(&format!("{k},")).map(str::to_string))
        };
        (get("case"), get("fingerprint"))
    });
    let digest = sha256_hex(fingerprint.as_bytes());
    let (other_case, other_fp) = match recorded {
        Some((c, f)) => (c, f),
        None => (summary_case(out), None),
    };
    if !opts.force {
        if let Some(other) = other_case.filter(|o| *o != case.name) {
            return Err(input(format!(
                "holds the output of case `{other}`, not `{}`: choose another --out or pass --force",
                case.name
            )));
        }
        let resuming_here = opts
            .resume
            .as_ref()
            .is_some_and(|r| r.parent() == Some(out.as_path()));
        if other_fp.as_ref().is_some_and(|f| *f != digest)
            && out.join("checkpoint.bin").exists()
            && !resuming_here
        {
            return Err(input(format!(
                "holds a checkpoint of case `{}` with other settings (work a run here would \
                 overwrite): resume it with the same settings, choose another --out or pass \
                 --force",
                case.name
            )));
        }
    }
    crate::output::io::check_writable(out).doing(out, "cannot write into the folder")?;
    crate::output::io::clear_stale_temporaries(out)
        .doing(out, "cannot remove stale temporary files")?;
    // The folder's files: the previous run's removed or refused (crate::output::folder).
    let run = point_fingerprint(case)?;
    let continuing = opts.resume.as_ref().is_some_and(|r| {
        r.parent() == Some(out.as_path())
            && [
                crate::output::folder::CHECKPOINT,
                crate::output::folder::PREVIOUS_CHECKPOINT,
            ]
            .iter()
            .any(|n| r.file_name() == Some(std::ffi::OsStr::new(n)))
    });
    let recording = crate::output::folder::TakeOver {
        dir: out,
        continuing,
        force: opts.force,
        same_physics: other_fp.as_deref() == Some(digest.as_str()),
        same_run: crate::output::folder::csv_value(&record, "run").as_deref() == Some(run.as_str()),
        fresh: opts.resume.is_none(),
    }
    .apply()
    .map_err(|crate::output::folder::Refused(m)| input(m))?
    .doing(out, "cannot remove the earlier run's files")?;
    let rows = vec![
        ("case".to_string(), case.name.clone()),
        ("fingerprint".to_string(), digest),
        ("run".to_string(), run),
    ];
    write_atomic(&record, key_value_csv(&rows).as_bytes()).at(&record)?;
    Ok(OutFolder { lock, recording })
}

/// The largest time step a scene can take \[s\]: the kernel's step is
/// `cfl min(h/(c_s + |u|), sqrt(h/|F|), 0.125 h^2/nu)`, never above
/// `cfl min(h/c_s, 0.125 h^2/nu)`.
fn largest_dt<R: Real>(scene: &Scene<R>) -> f64 {
    let h = scene.kernel.h.to_f64();
    let mut dt = h / scene.eos.c_s.to_f64();
    if let sph_kernel::scene::ViscosityModel::Laminar { nu, .. } = scene.viscosity {
        dt = dt.min(0.125 * h * h / nu.to_f64());
    }
    scene.cfl.to_f64() * dt
}

/// What the host has recorded so far (saved in checkpoints with the kernel state).
pub(crate) struct Recorder {
    pub(crate) gauge_t: Vec<f64>,
    pub(crate) gauge_y: Vec<Vec<f64>>,
    /// The time of the state at which snapshots were last looked at (the state before the
    /// last step; minus infinity before the first step).
    pub(crate) snap_checked: f64,
    /// The times of the snapshots written so far.
    pub(crate) snapshots_written: Vec<f64>,
    /// The dam-break probe (kind = "dam_break"), sampled every `gauges.interval`.
    pub(crate) dam: Option<crate::instruments::dambreak::DamBreakProbe>,
    /// The pressure probes and wall forces (`[probes]`), sampled every `probes.interval`.
    pub(crate) probes: Option<crate::instruments::probes::ProbeRecord>,
}

/// Identifies the physics of a run: a checkpoint resumes only a run with the same
/// fingerprint (end time, snapshots and step limits may differ).
pub fn fingerprint(case: &Case, cfg: &sph_kernel::SceneConfig<'_>) -> String {
    // The default speed of sound written out, so that a run's case.resolved.toml resumes it.
    let cfg = crate::case::resolved::with_speed_of_sound(cfg);
    let mut fp = format!("name={};precision={:?};{cfg:?}", case.name, case.precision);
    // What is probed is part of what a checkpoint holds (a case without probes keeps the
    // fingerprint it always had).
    if let Some(p) = &case.probes {
        let _ = write!(fp, ";probes={p:?}");
    }
    // Likewise the gauge detector and the initial wave.
    if case.gauge_detector != crate::case::GaugeDetector::Density {
        let _ = write!(fp, ";gauge_detector={:?}", case.gauge_detector);
    }
    if let Some(w) = &case.initial {
        let _ = write!(fp, ";initial={w:?}");
    }
    fp
}

fn simulate<R: Real>(
    case: &Case,
    opts: &RunOptions,
    extra: &RunExtra,
) -> Result<Outcome, RunError> {
    // The scene, checked against the memory the process may use, and its storage.
    let cfg = case.scene_config()?;
    let scene = scene_of::<R>(case, &cfg)?;
    let sizes = scene.sizes;
    let need = bytes_needed::<R>(&sizes);
    if let Some(room) = crate::analysis::limits::memory_headroom().filter(|r| need > r.bytes) {
        let message = crate::analysis::limits::too_large(sizes.fluid, need, &room);
        return Err(too_large(case, message));
    }
    if opts.write_files {
        check_out_path(opts)?;
    }
    let dt_max = largest_dt(&scene);
    let mut store = HostStore::try_for_scene(&scene).map_err(|e| {
        too_large(
            case,
            format!(
                "{} particles need {need} bytes of buffers, which could not be allocated ({e}): \
                 choose a larger dx",
                sizes.fluid
            ),
        )
    })?;

    // The simulation at its start (or its checkpoint) and what it records.
    let mut sim = store
        .simulation(scene)
        .map_err(|e| RunError::Io(format!("internal: {e}")))?;
    if let Some(path) = extra.vector_path {
        sim.set_vector_path(path);
    }
    if let Some(w) = &case.initial {
        w.place(&cfg, &mut sim);
    }
    let fingerprint = fingerprint(case, &cfg);
    let mut rec = Recorder::new(case, &cfg, &sim);
    let mut snapshots = case.snapshots.clone();
    snapshots.sort_by(f64::total_cmp);
    if let Some(path) = &opts.resume {
        crate::run::checkpoint::restore(path, &fingerprint, &mut sim, &mut rec)?;
        check_resume(case, path, &sim, &rec, &snapshots)?;
    }
    check_step_estimate(case, dt_max, sim.time().to_f64())?;

    // The output folder, taken over and locked.
    let folder = if opts.write_files {
        Some(open_out_folder(case, opts, &fingerprint)?)
    } else {
        None
    };
    if opts.write_files {
        still_ours(&folder, opts)?;
        crate::case::resolved::write(case, &cfg, &opts.out, sim.vector_path().path().name())?;
        crate::output::snapshot::start(&opts.out, opts.resume.is_some());
    }

    // The time loop, then the summary and the files.
    let mut stepper = Stepper::new(
        case,
        opts,
        extra,
        &cfg,
        &sim,
        &rec,
        &snapshots,
        &folder,
        &fingerprint,
    );
    let threads = Threads::new(opts.threads).map_err(RunError::Io)?;
    let start = Instant::now();
    let end = stepper.run(&threads, &mut sim, &mut rec)?;
    let wall_s = start.elapsed().as_secs_f64();
    let hash = state_hash(&sim);
    let summary = summary_rows(
        case,
        opts,
        &sim,
        &rec,
        end.status(&sim, case),
        wall_s,
        &hash,
    );
    let mut write_errors: Vec<RunError> = Vec::new();
    if let Err(e) = still_ours(&folder, opts) {
        write_errors.push(e);
    }
    if opts.write_files && write_errors.is_empty() {
        write_errors = write_outputs(case, opts, &sim, &rec, &summary, &end, &fingerprint);
    }
    if let Some(e) = end.failure {
        return Err(numerical_failure(case, opts, &sim, &e, &write_errors));
    }
    if write_errors.len() == 1 {
        return Err(write_errors.remove(0));
    }
    if !write_errors.is_empty() {
        return Err(RunError::Io(joined(&write_errors)));
    }
    if let (Some(f), None) = (&folder, end.interrupted) {
        f.recording.drop_previous_checkpoint();
    }
    Ok(Outcome {
        summary,
        state_hash: hash,
        gauge_eta: etas(case, &rec),
        gauge_t: rec.gauge_t,
        interrupted_by: end.interrupted,
    })
}

/// The input error of a scene too large for the memory: it names `dx`.
fn too_large(case: &Case, message: String) -> RunError {
    InputError {
        file: case.source.clone(),
        key: "dx".into(),
        message,
    }
    .into()
}

/// Refuses a run whose smallest number of steps to `t_end` (from `t0`, at the largest time
/// step `dt_max` the scene allows, or `run.max_steps`) is above `run.max_estimated_steps`.
fn check_step_estimate(case: &Case, dt_max: f64, t0: f64) -> Result<(), InputError> {
    let estimate = (case.t_end - t0) / dt_max;
    let step_cap = case.max_steps.map_or(f64::INFINITY, |m| m as f64);
    if estimate.min(step_cap) > case.max_estimated_steps {
        return Err(InputError {
            file: case.source.clone(),
            key: "run.max_estimated_steps".into(),
            message: format!(
                "the largest time step this scene allows is {dt_max:.3e} s, so reaching \
                 t_end = {} s takes at least {estimate:.3e} steps, more than the limit of {:.0}: \
                 check dx, c_s, viscosity.nu and run.t_end, or raise run.max_estimated_steps",
                case.t_end, case.max_estimated_steps
            ),
        });
    }
    Ok(())
}

/// An error unless the run writes no files or its folder is still the one it locked.
fn still_ours(folder: &Option<OutFolder>, opts: &RunOptions) -> Result<(), RunError> {
    folder.as_ref().map_or(Ok(()), |f| f.check(&opts.out))
}

impl Recorder {
    /// Nothing recorded yet: the gauges', the dam-break fronts' (kind = "dam_break") and the
    /// probes' series empty.
    fn new<R: Real>(
        case: &Case,
        cfg: &sph_kernel::SceneConfig<'_>,
        sim: &Simulation<'_, R>,
    ) -> Self {
        Recorder {
            gauge_t: Vec::new(),
            gauge_y: vec![Vec::new(); case.gauges.len()],
            snap_checked: f64::NEG_INFINITY,
            snapshots_written: Vec::new(),
            dam: (case.kind == CaseKind::DamBreak)
                .then(|| crate::instruments::dambreak::DamBreakProbe::for_scene(cfg)),
            probes: case
                .probes
                .clone()
                .map(|spec| crate::instruments::probes::ProbeRecord::new(spec, sim)),
        }
    }
}

/// Samples at `k * interval` (the first step at or after each), from t = 0.
struct Every {
    interval: f64,
    /// The next `k`.
    next: u64,
}

impl Every {
    /// The next sample after `last`, the time of the last one taken (a resumed run's).
    fn after(interval: f64, last: Option<f64>) -> Self {
        Every {
            interval,
            next: last.map_or(0, |t| (t / interval).floor() as u64 + 1),
        }
    }

    /// Whether a sample is due at `t`; then the next is the first multiple after `t`.
    fn due(&mut self, t: f64) -> bool {
        if t < self.next as f64 * self.interval {
            return false;
        }
        while self.next as f64 * self.interval <= t {
            self.next += 1;
        }
        true
    }
}

/// When checkpoints are written: every N steps, at the first step at or after each multiple
/// of a simulated time, after a wall-clock time since the last.
struct CheckpointClock {
    every_steps: Option<u64>,
    every_t: Option<f64>,
    next_t: f64,
    every_wall: Option<Duration>,
    last_wall: Instant,
}

impl CheckpointClock {
    fn new(opts: &RunOptions, extra: &RunExtra, t0: f64) -> Self {
        let every_t = extra.checkpoint_every_t;
        CheckpointClock {
            every_steps: opts.checkpoint_every,
            every_t,
            next_t: every_t.map_or(f64::INFINITY, |dt| ((t0 / dt).floor() + 1.0) * dt),
            every_wall: extra.checkpoint_every_wall,
            last_wall: Instant::now(),
        }
    }

    /// Whether a checkpoint is due after step `steps`, at time `t`.
    fn due(&mut self, steps: u64, t: f64) -> bool {
        let by_steps = self
            .every_steps
            .is_some_and(|every| steps.is_multiple_of(every));
        let by_time = t >= self.next_t;
        let by_wall = self
            .every_wall
            .is_some_and(|w| self.last_wall.elapsed() >= w);
        if by_time {
            let dt = self.every_t.unwrap_or(f64::INFINITY);
            self.next_t = ((t / dt).floor() + 1.0) * dt;
        }
        by_steps || by_time || by_wall
    }
}

/// How the time loop ended: a numerical failure, a signal, or neither (the end time or the
/// step limit reached).
struct End {
    failure: Option<String>,
    interrupted: Option<i32>,
}

impl End {
    /// The summary's `status` (and the warning of a run stopped by `run.max_steps`).
    fn status<R: Real>(&self, sim: &Simulation<'_, R>, case: &Case) -> &'static str {
        if self.failure.is_some() {
            "failed"
        } else if self.interrupted.is_some() {
            "interrupted"
        } else if sim.time() < R::from_f64(case.t_end) {
            err_line(&format!(
                "warning: run.max_steps: the run stopped after {} steps at t = {} s, before \
                 t_end = {} s (summary status max_steps)",
                sim.steps(),
                sim.time().to_f64(),
                case.t_end
            ));
            "max_steps"
        } else {
            "ok"
        }
    }
}

/// The time loop and what it does between steps: snapshots, samples, checkpoints, progress.
struct Stepper<'a> {
    case: &'a Case,
    opts: &'a RunOptions,
    folder: &'a Option<OutFolder>,
    fingerprint: &'a str,
    ckpt_path: PathBuf,
    /// Snapshots still to write: the listed times not yet looked at, and the next of them.
    pending: Vec<f64>,
    next_snapshot: usize,
    dam: Every,
    probes: Every,
    checkpoints: CheckpointClock,
}

impl<'a> Stepper<'a> {
    #[allow(clippy::too_many_arguments)]
    fn new<R: Real>(
        case: &'a Case,
        opts: &'a RunOptions,
        extra: &RunExtra,
        cfg: &sph_kernel::SceneConfig<'_>,
        sim: &Simulation<'_, R>,
        rec: &Recorder,
        snapshots: &[f64],
        folder: &'a Option<OutFolder>,
        fingerprint: &'a str,
    ) -> Self {
        // A resume checked that every earlier listed time was written before its checkpoint.
        let pending = snapshots
            .iter()
            .copied()
            .filter(|&t| t > rec.snap_checked)
            .collect();
        let probe_interval = case.probes.as_ref().map_or(f64::INFINITY, |p| p.interval);
        Stepper {
            case,
            opts,
            folder,
            fingerprint,
            ckpt_path: opts.out.join("checkpoint.bin"),
            pending,
            next_snapshot: 0,
            dam: Every::after(
                cfg.gauge_interval,
                rec.dam.as_ref().and_then(|p| p.times().last().copied()),
            ),
            probes: Every::after(
                probe_interval,
                rec.probes.as_ref().and_then(|p| p.t.last().copied()),
            ),
            checkpoints: CheckpointClock::new(opts, extra, sim.time().to_f64()),
        }
    }

    /// Steps to the end time or the step limit, a failure or a signal.
    fn run<R: Real>(
        &mut self,
        threads: &Threads,
        sim: &mut Simulation<'_, R>,
        rec: &mut Recorder,
    ) -> Result<End, RunError> {
        let t_end = R::from_f64(self.case.t_end);
        let max_steps = self.case.max_steps.unwrap_or(u64::MAX);
        let progress = crate::run::progress::Progress::new(
            sim.time().to_f64(),
            self.case.t_end,
            self.opts.quiet,
        );
        let mut end = End {
            failure: None,
            interrupted: None,
        };
        self.sample(sim, rec);
        while sim.time() < t_end && sim.steps() < max_steps {
            // Between two steps: a caught signal stops the run here (with the state of a
            // whole number of steps, which the checkpoint written after the loop holds).
            if let Some(sig) = signal_caught() {
                end.interrupted = Some(sig);
                break;
            }
            // Snapshots of the state at the first step at or after each listed time.
            let t_now = sim.time().to_f64();
            self.snapshots(sim, rec)?;
            if let Err(e) = threads.step(sim) {
                end.failure = Some(e.to_string());
                break;
            }
            if sim.time().to_f64() <= t_now {
                // A time step below the clock's resolution: the run would never end.
                end.failure = Some(format!(
                    "step {}: the time step no longer advances the time t = {t_now} s (too \
                     small for the numeric backend's resolution)",
                    sim.steps()
                ));
                break;
            }
            self.sample(sim, rec);
            record_gauges(self.case, sim, rec);
            if self.opts.write_files && self.checkpoints.due(sim.steps(), sim.time().to_f64()) {
                still_ours(self.folder, self.opts)?;
                crate::run::checkpoint::write(&self.ckpt_path, self.fingerprint, sim, rec)?;
                self.checkpoints.last_wall = Instant::now();
            }
            progress.update(sim.time().to_f64(), sim.steps());
        }
        progress.finish();
        if end.failure.is_none() && end.interrupted.is_none() {
            self.last_snapshots(sim, rec)?;
        }
        Ok(end)
    }

    /// The dam-break fronts and the probes, when their samples are due.
    fn sample<R: Real>(&mut self, sim: &Simulation<'_, R>, rec: &mut Recorder) {
        let t = sim.time().to_f64();
        if let Some(probe) = rec.dam.as_mut() {
            if self.dam.due(t) {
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
            }
        }
        if let Some(probes) = rec.probes.as_mut() {
            if self.probes.due(t) {
                probes.sample(sim);
            }
        }
    }

    /// The snapshots of the listed times the state has reached.
    fn snapshots<R: Real>(
        &mut self,
        sim: &Simulation<'_, R>,
        rec: &mut Recorder,
    ) -> Result<(), RunError> {
        let t_now = sim.time().to_f64();
        while self.next_snapshot < self.pending.len() && t_now >= self.pending[self.next_snapshot] {
            let ts = self.pending[self.next_snapshot];
            if self.opts.write_files {
                still_ours(self.folder, self.opts)?;
                write_snapshot(sim, &self.opts.out, &crate::case::snapshot_stem(ts))?;
            }
            rec.snapshots_written.push(ts);
            self.next_snapshot += 1;
        }
        rec.snap_checked = t_now;
        Ok(())
    }

    /// After the last step: a listed time at or before the end time that the last step
    /// reached or passed (a snapshot at t_end is the state after the last step); a warning
    /// for the later ones.
    fn last_snapshots<R: Real>(
        &mut self,
        sim: &Simulation<'_, R>,
        rec: &mut Recorder,
    ) -> Result<(), RunError> {
        self.snapshots(sim, rec)?;
        let late: Vec<String> = self.pending[self.next_snapshot..]
            .iter()
            .map(|t| t.to_string())
            .collect();
        if !late.is_empty() {
            err_line(&format!(
                "warning: run.snapshots: no snapshot at {} s: the run ended at t = {} s",
                late.join(", "),
                sim.time().to_f64()
            ));
        }
        Ok(())
    }
}

/// The gauges' sample of the last step, if one was due.
fn record_gauges<R: Real>(case: &Case, sim: &Simulation<'_, R>, rec: &mut Recorder) {
    if let Some(s) = sim.gauge_sample() {
        rec.gauge_t.push(s.t.to_f64());
        for (k, y) in s.y.iter().enumerate() {
            let y = match case.gauge_detector {
                GaugeDetector::Density => y.to_f64(),
                GaugeDetector::Particles => {
                    particle_surface(sim, case.gauges[k], case.dx()).unwrap_or(y.to_f64())
                }
            };
            rec.gauge_y[k].push(y);
        }
    }
}

/// The run's summary: what ran, how it ended, its speed and state hash, and the figures of
/// merit of its kind of case.
fn summary_rows<R: Real>(
    case: &Case,
    opts: &RunOptions,
    sim: &Simulation<'_, R>,
    rec: &Recorder,
    status: &str,
    wall_s: f64,
    hash: &str,
) -> Vec<(String, String)> {
    let (n, steps) = (sim.n_fluid(), sim.steps());
    let mut summary: Vec<(String, String)> = vec![
        ("case".into(), case.name.clone()),
        ("status".into(), status.into()),
        ("effects".into(), case.effects()),
        ("precision".into(), R::NAME.into()),
        ("dx".into(), case.dx().to_string()),
        ("particles".into(), n.to_string()),
        ("steps".into(), steps.to_string()),
        ("t_end".into(), sim.time().to_f64().to_string()),
        ("threads".into(), opts.threads.to_string()),
        ("vector_path".into(), sim.vector_path().path().name().into()),
        ("numerics".into(), sph_kernel::NUMERICS.to_string()),
        ("wall_s".into(), format!("{wall_s:.3}")),
        (
            "particle_steps_per_s".into(),
            format!("{:.0}", n as f64 * steps as f64 / wall_s.max(1e-9)),
        ),
        ("state_hash".into(), hash.to_string()),
        (
            "wall_reflections".into(),
            sim.wall_reflections().to_string(),
        ),
    ];
    match case.kind {
        CaseKind::StillWater => still_water_metrics(case, sim, &mut summary),
        CaseKind::FaultRupture => gauge_metrics(case, rec, &mut summary),
        CaseKind::DamBreak => summary.extend(rec.dam.iter().flat_map(|p| p.metrics())),
        CaseKind::Generic => {}
    }
    if !rec.gauge_t.is_empty() {
        gauge_levels(case, rec, &mut summary);
    }
    summary
}

/// The files of a run that ended: the checkpoint of an interrupted run, the gauges, the
/// dam-break fronts, the probes, the summary, the last good state after a failure; the errors
/// of those that could not be written.
fn write_outputs<R: Real>(
    case: &Case,
    opts: &RunOptions,
    sim: &Simulation<'_, R>,
    rec: &Recorder,
    summary: &[(String, String)],
    end: &End,
    fingerprint: &str,
) -> Vec<RunError> {
    let mut errors = Vec::new();
    let mut note = |r: Result<(), RunError>| {
        if let Err(e) = r {
            errors.push(e);
        }
    };
    if let Some(sig) = end.interrupted {
        let ckpt_path = opts.out.join("checkpoint.bin");
        note(
            crate::run::checkpoint::write(&ckpt_path, fingerprint, sim, rec).map_err(|e| {
                RunError::Io(format!(
                    "interrupted by {} at step {} (t = {} s), but no checkpoint of that step \
                     could be written: {e}",
                    signal_name(sig),
                    sim.steps(),
                    sim.time().to_f64()
                ))
            }),
        );
    }
    if !rec.gauge_t.is_empty() {
        note(write_gauges(&opts.out, case, rec));
    }
    if let Some(p) = &rec.dam {
        note(p.write_outputs(&opts.out).at(&opts.out));
    }
    if let Some(p) = &rec.probes {
        note(p.write_outputs(&opts.out, &case.name).at(&opts.out));
    }
    let path = opts.out.join("summary.csv");
    note(write_atomic(&path, key_value_csv(summary).as_bytes()).at(&path));
    let path = opts.out.join(crate::output::summary::JSON);
    note(write_atomic(&path, crate::output::summary::json(summary).as_bytes()).at(&path));
    if end.failure.is_some() {
        note(write_snapshot(sim, &opts.out, "last_good"));
    }
    errors
}

/// The error of a numerical failure: the case, the kernel's message, and where the last good
/// state went (or the outputs that could not be written).
fn numerical_failure<R: Real>(
    case: &Case,
    opts: &RunOptions,
    sim: &Simulation<'_, R>,
    e: &str,
    write_errors: &[RunError],
) -> RunError {
    let mut msg = format!("{}: {e}", case.source);
    if opts.write_files {
        if write_errors.is_empty() {
            let _ = write!(
                msg,
                "; last good state (t = {:.6} s) written to {}",
                sim.time().to_f64(),
                opts.out.join("last_good.csv").display()
            );
        } else {
            let _ = write!(
                msg,
                "; and the outputs could not all be written: {}",
                joined(write_errors)
            );
        }
    }
    RunError::Numerical(msg)
}

/// Refuses a resume that cannot give the uninterrupted run's result: an end time or a step
/// limit the checkpointed run had already passed, or a listed snapshot time passed before the
/// checkpoint but not written (the state at that time is gone).
fn check_resume<R: Real>(
    case: &Case,
    path: &Path,
    sim: &Simulation<'_, R>,
    rec: &Recorder,
    snapshots: &[f64],
) -> Result<(), RunError> {
    let t = sim.time().to_f64();
    let bad = |key: &str, m: String| -> RunError {
        InputError {
            file: path.display().to_string(),
            key: key.into(),
            message: m,
        }
        .into()
    };
    if case.t_end <= rec.snap_checked {
        return Err(bad(
            "--t-end",
            format!(
                "a run to {} s ends before the checkpoint's step {} (t = {t} s), whose step \
                 began at t = {} s: expected an end time after {} s",
                case.t_end,
                sim.steps(),
                rec.snap_checked,
                rec.snap_checked
            ),
        ));
    }
    if let Some(m) = case.max_steps.filter(|&m| m < sim.steps()) {
        return Err(bad(
            "run.max_steps",
            format!(
                "{m} steps is fewer than the checkpoint's {} steps: expected at least {}",
                sim.steps(),
                sim.steps()
            ),
        ));
    }
    let missed: Vec<String> = snapshots
        .iter()
        .filter(|&&s| s <= rec.snap_checked && !rec.snapshots_written.contains(&s))
        .map(|s| s.to_string())
        .collect();
    if !missed.is_empty() {
        return Err(bad(
            "run.snapshots",
            format!(
                "the snapshot time(s) {} s were passed before the checkpoint's time {t} s \
                 without being written: a resume cannot write them; remove them from \
                 run.snapshots or rerun from the start",
                missed.join(", ")
            ),
        ));
    }
    Ok(())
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
    let eta = etas(case, rec);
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
        // The leading front (half of each gauge's own crest) and the whole leading wave
        // overlaid (metrics module documentation): steadier than the crests' times.
        let half = |k: usize, c: Option<(f64, f64)>| {
            c.and_then(|c| metrics::up_crossing(&rec.gauge_t, &eta[k], 0.5 * c.1, 0.0))
        };
        let (h4, h8) = (half(3, c4), half(7, c8));
        summary.push(("wave_speed_half_height".into(), speed(h4, h8)));
        let lag = match (h4, z4) {
            (Some(h4), Some(z4)) => {
                metrics::best_lag(&rec.gauge_t, &eta[3], &eta[7], h4 - 0.1, z4, 1.0)
            }
            _ => None,
        };
        summary.push((
            "wave_speed_xcorr".into(),
            match lag {
                Some(l) if l > 0.0 => format!("{:.6}", dist / l),
                _ => "nan".into(),
            },
        ));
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

/// The particles' own surface at `x` (`gauges.detector = "particles"`): the highest fluid
/// particle within `3 dx/4` of `x`, plus `dx/2`; `None` if no particle is that close. The
/// band holds one lattice column when the gauge stands on one and two when it stands between
/// two, a quarter spacing from its edges either way (a band of `dx/2` has lattice columns on
/// its edges and catches parts of them).
fn particle_surface<R: Real>(sim: &Simulation<'_, R>, x: f64, dx: f64) -> Option<f64> {
    let f = sim.fluid();
    f.x.iter()
        .zip(f.y)
        .filter(|(px, _)| (px.to_f64() - x).abs() <= 0.75 * dx)
        .map(|(_, py)| py.to_f64())
        .max_by(f64::total_cmp)
        .map(|y| y + 0.5 * dx)
}

/// The paper's SPH wave speed between WG4 and WG8 \[m/s\] (SPEC 3.5).
const PAPER_SPEED: f64 = 1.74;

/// Elevations by `gauges.level`: the surface height minus the level found by the same
/// detector at the first sample (t = 0), which cancels the detector's offset below the true
/// surface (`initial`), or minus the still-water depth D (`depth`, SPEC 3.4).
fn etas(case: &Case, rec: &Recorder) -> Vec<Vec<f64>> {
    rec.gauge_y
        .iter()
        .map(|ys| {
            let level = match case.gauge_level {
                GaugeLevel::Initial => ys.first().copied().unwrap_or(0.0),
                GaugeLevel::Depth => case.depth(),
            };
            ys.iter().map(|y| y - level).collect()
        })
        .collect()
}

/// The time the plate starts to move: the last point of its displacement series before the
/// displacement first changes (`None` without a moving plate).
fn motion_start(motion: &[(f64, f64)]) -> Option<f64> {
    let d0 = motion.first()?.1;
    let k = motion.iter().position(|&(_, d)| d != d0)?;
    Some(motion[k - 1].0)
}

/// The gauges' reference and still-water drift, in the summary: `gauge_level` (what eta is
/// measured against), and per gauge the detector's level at t = 0 against D
/// (`gauge_offset_wgK`, m) and the still-water drift `gauge_still_drift_wgK` (m), the
/// surface's change from t = 0 to `gauge_still_drift_t` (s): the last sample before the plate
/// moves, or the last sample of a run without a moving plate.
fn gauge_levels(case: &Case, rec: &Recorder, summary: &mut Vec<(String, String)>) {
    summary.push(("gauge_level".into(), case.gauge_level.name().into()));
    // The definition of eta that gauges.csv's columns hold (the file itself starts with its
    // header, for readers such as pandas).
    summary.push((
        "gauge_eta".into(),
        case.gauge_level
            .definition(case.depth(), case.gauge_detector),
    ));
    // The detector only when not the default (a summary without it reads as before).
    if case.gauge_detector != GaugeDetector::Density {
        summary.push(("gauge_detector".into(), case.gauge_detector.name().into()));
    }
    let t_move = motion_start(&case.motion);
    let k = match t_move {
        Some(tm) => rec.gauge_t.iter().rposition(|&t| t <= tm),
        None => rec.gauge_t.len().checked_sub(1),
    };
    summary.push((
        "gauge_still_drift_t".into(),
        k.map(|k| format!("{:.6}", rec.gauge_t[k]))
            .unwrap_or("nan".into()),
    ));
    for (g, ys) in rec.gauge_y.iter().enumerate() {
        let y0 = ys.first().copied().unwrap_or(f64::NAN);
        summary.push((
            format!("gauge_offset_wg{}", g + 1),
            format!("{:.6e}", y0 - case.depth()),
        ));
        let drift = k.and_then(|k| ys.get(k)).map(|y| y - y0);
        summary.push((
            format!("gauge_still_drift_wg{}", g + 1),
            drift.map(|d| format!("{d:.6e}")).unwrap_or("nan".into()),
        ));
    }
}

fn write_gauges(out: &Path, case: &Case, rec: &Recorder) -> Result<(), RunError> {
    let eta = etas(case, rec);
    let definition = case
        .gauge_level
        .definition(case.depth(), case.gauge_detector);
    let csv = crate::instruments::gauges::gauges_csv(&rec.gauge_t, &eta);
    let path = out.join("gauges.csv");
    write_atomic(&path, &csv).at(&path)?;
    // The eight gauge series in the layout of the paper's Fig. 10 (two columns).
    let panels: Vec<sph_plot::Panel> = eta
        .iter()
        .enumerate()
        .map(|(k, e)| sph_plot::Panel {
            title: format!("WG{} (x = {} m)", k + 1, case.gauges[k]),
            x_label: "t [s]".into(),
            y_label: format!("{definition} [m]"),
            series: vec![sph_plot::Series {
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
    let svg = sph_plot::panels_svg(
        &format!("{}: free-surface elevation at the gauges", case.name),
        &panels,
        2,
    );
    let path = out.join("gauges.svg");
    write_atomic(&path, svg.as_bytes()).at(&path)?;
    let labels: Vec<String> = panels.iter().map(|p| p.title.clone()).collect();
    let title = format!("{}: free-surface elevation", case.name);
    let path = out.join("gauges_stacked.svg");
    crate::instruments::gauges::write_stacked(out, &title, &definition, &labels, &rec.gauge_t, &eta)
        .at(&path)
}

/// One field of a snapshot: the fluid's values by particle number (`order[i]` is the slot of
/// particle `i`), then the boundary points'.
struct Rows<'a, R> {
    order: &'a [u32],
    fluid: &'a [R],
    bnd: &'a [R],
}

impl<R: Real> sph_plot::column::Column for Rows<'_, R> {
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

/// Writes a snapshot ([`crate::output::snapshot`]): the fluid as CSV (`id,x,y,vx,vy,rho,p`), the fluid
/// and the boundary points of the last step as VTK XML PolyData, the snapshot's time and step
/// in the run's index and collection, and, for a scene with a plate, pictures of the pressure
/// and the vertical velocity near the plate (the paper's Figs 15-17).
fn write_snapshot<R: Real>(
    sim: &Simulation<'_, R>,
    out: &Path,
    stem: &str,
) -> Result<(), RunError> {
    let io_err = |name: String| {
        let path = out.join(name);
        move |e: std::io::Error| RunError::io(&path, "", e)
    };
    let f = sim.fluid();
    let eos = sim.scene().eos;
    let t = sim.time().to_f64();
    // Rows by particle number (the kernel stores the fluid in cell order).
    let order = id_order(f.id);
    let n = order.len();
    crate::output::snapshot::write_csv(sim, &order, out, stem)?;
    crate::output::snapshot::write_vtp(sim, &order, out, stem)?;
    let field = |fluid, bnd| Rows {
        order: &order,
        fluid,
        bnd,
    };
    let p = sph_plot::column::Indexed(n, |i: usize| {
        eos.pressure(f.rho[order[i] as usize]).to_f64()
    });
    use sph_plot::column::Column;

    if let Some(plate) = &sim.scene().plate {
        let x1 = plate.x1.to_f64();
        let dx = sim.scene().dx.to_f64();
        let bounds = (0.0, (2.5 * x1).min(sim.scene().length.to_f64()), 0.0, 0.45);
        // The fluid rows only (the pictures read their window from the kernel's arrays).
        let (x, y, vy) = (field(f.x, &[]), field(f.y, &[]), field(f.vy, &[]));
        let p = sph_plot::column::Indexed(n, |i: usize| p.at(i));
        let (x, y, vy, p) = (&x, &y, &vy, &p);
        let top = plate.motion.state(sim.time()).top.to_f64();
        let title = format!(
            "pressure [Pa], t = {t:.3} s (plate top {:.1} mm)",
            top * 1000.0
        );
        let picture = |name: &str, title: &str, v: &dyn Column, label: &str, signed: bool| {
            write_atomic_with(&out.join(format!("{stem}_{name}.svg")), |w| {
                if signed {
                    sph_plot::field_svg_signed(w, title, x, y, v, label, bounds, 0.5 * dx)
                } else {
                    sph_plot::field_svg(w, title, x, y, v, label, bounds, 0.5 * dx, None)
                }
            })
            .map_err(io_err(format!("{stem}_{name}.svg")))
        };
        picture("pressure", &title, p, "P [Pa]", false)?;
        let title = format!("vertical velocity [m/s], t = {t:.3} s");
        picture("vy", &title, vy, "vy [m/s]", true)?;
    }
    Ok(())
}

pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(64);
    for b in Sha256::digest(bytes) {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// The fingerprint of a point's resolved case (see the module docs): the SHA-256, in hex, of
/// the run fingerprint of [`fingerprint`] and of the scene kind, end time, step
/// limit and snapshot times. Equal fingerprints give equal results, bit for bit.
pub fn point_fingerprint(case: &Case) -> Result<String, InputError> {
    let cfg = case.scene_config()?;
    let text = format!(
        "{};kind={:?};t_end={:?};max_steps={:?};snapshots={:?}",
        fingerprint(case, &cfg),
        case.kind,
        case.t_end,
        case.max_steps,
        case.snapshots
    );
    Ok(sha256_hex(text.as_bytes()))
}
