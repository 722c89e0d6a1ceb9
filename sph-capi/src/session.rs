//! A simulation owned together with its storage, built from a case file the way `sph run`
//! builds it: the Rust face of the C ABI ([`crate`]) and of the Python module.
//!
//! [`Session`] reads a case (a path or TOML text, with `KEY=VALUE` overrides as `sph run
//! --set` takes them), allocates the kernel's buffers on the heap, places an initial wave, and
//! then steps, reads and checkpoints the simulation. Every value crosses as `f64` whatever the
//! case's `precision` (f64, f32 or fixed point). The state hash is the hex SHA-256 that `sph run`
//! prints as `state-hash:`; advancing to the case's end time ([`Session::run_to_end`]) takes
//! the steps `sph run` takes, so the hash is the same.
//!
//! A step that fails leaves the last good state readable and marks the session failed: every
//! later step is refused with the same message until a checkpoint is restored.

use ouroboros::self_referencing;
use sph_host::case::{parse_case, Case, Precision};
use sph_host::run::exec::Threads;
use sph_host::run::HostStore;
use sph_kernel::{Fx, PlateSegment, Real, Scene, Simulation};
use std::fmt;
use std::path::Path;

/// What went wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionError {
    /// A bad case, override or option (the message `sph run` prints; its exit status 2).
    Input(String),
    /// A step failed: step, time, particle and quantity (`sph run`'s exit status 3).
    Numerical(String),
    /// A step was asked of a session whose last step failed.
    Failed(String),
    /// A checkpoint that does not belong to this scene or is damaged.
    Checkpoint(String),
    /// An argument out of its range (a plate driven outside its table's range, a non-finite
    /// time, a scene without a plate).
    Argument(String),
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SessionError::Input(m)
            | SessionError::Numerical(m)
            | SessionError::Failed(m)
            | SessionError::Checkpoint(m)
            | SessionError::Argument(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for SessionError {}

/// A per-particle field, in the kernel's storage order (see [`Session::ids`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// Position x \[m\].
    X,
    /// Position y \[m\].
    Y,
    /// Velocity x \[m/s\].
    Vx,
    /// Velocity y \[m/s\].
    Vy,
    /// Density \[kg/m^3\].
    Rho,
    /// Pressure \[Pa\] (from the density at the start of the last step).
    P,
}

/// The operations of a simulation whatever its numeric backend, values as f64.
trait Ops: Send + Sync {
    fn step(&mut self, threads: &Threads) -> Result<f64, String>;
    fn time(&self) -> f64;
    fn steps(&self) -> u64;
    fn n_fluid(&self) -> usize;
    fn state_hash(&self) -> String;
    fn field(&self, field: Field, out: &mut [f64]);
    fn ids(&self, out: &mut [u32]);
    fn gauge(&self) -> Option<(f64, Vec<f64>)>;
    fn gauges(&self) -> usize;
    fn probe(&self, x: f64, y: f64) -> Option<(f64, f64)>;
    fn plate_force(&self) -> Option<f64>;
    fn plate_state(&self) -> Option<(f64, f64)>;
    fn drive_plate(&mut self, t0: f64, top0: f64, v: f64) -> Result<(), String>;
    fn release_plate(&mut self);
    fn checkpoint_len(&self) -> usize;
    fn checkpoint(&self, out: &mut Vec<u8>);
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String>;
}

#[self_referencing]
struct Engine<R: Real + 'static> {
    store: HostStore<R>,
    #[borrows(mut store)]
    #[covariant]
    sim: Simulation<'this, R>,
}

impl<R: Real + Send + Sync + 'static> Ops for Engine<R> {
    fn step(&mut self, threads: &Threads) -> Result<f64, String> {
        self.with_sim_mut(|s| {
            threads
                .step(s)
                .map(|i| i.dt.to_f64())
                .map_err(|e| e.to_string())
        })
    }
    fn time(&self) -> f64 {
        self.borrow_sim().time().to_f64()
    }
    fn steps(&self) -> u64 {
        self.borrow_sim().steps()
    }
    fn n_fluid(&self) -> usize {
        self.borrow_sim().n_fluid()
    }
    fn state_hash(&self) -> String {
        sph_host::run::state_hash(self.borrow_sim())
    }
    fn field(&self, field: Field, out: &mut [f64]) {
        let f = self.borrow_sim().fluid();
        let src = match field {
            Field::X => f.x,
            Field::Y => f.y,
            Field::Vx => f.vx,
            Field::Vy => f.vy,
            Field::Rho => f.rho,
            Field::P => f.p,
        };
        for (o, v) in out.iter_mut().zip(src) {
            *o = v.to_f64();
        }
    }
    fn ids(&self, out: &mut [u32]) {
        let f = self.borrow_sim().fluid();
        for (o, &v) in out.iter_mut().zip(f.id) {
            *o = v;
        }
    }
    fn gauge(&self) -> Option<(f64, Vec<f64>)> {
        let g = self.borrow_sim().gauge_sample()?;
        Some((g.t.to_f64(), g.y.iter().map(|v| v.to_f64()).collect()))
    }
    fn gauges(&self) -> usize {
        self.borrow_sim().scene().gauges.len()
    }
    fn probe(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let r = self
            .borrow_sim()
            .fluid_field()
            .pressure_at(R::from_f64(x), R::from_f64(y))?;
        Some((r.p.to_f64(), r.fill.to_f64()))
    }
    fn plate_force(&self) -> Option<f64> {
        self.borrow_sim().plate_force().map(|f| f.to_f64())
    }
    fn plate_state(&self) -> Option<(f64, f64)> {
        let s = self.borrow_sim().plate_state()?;
        Some((s.top.to_f64(), s.v.to_f64()))
    }
    fn drive_plate(&mut self, t0: f64, top0: f64, v: f64) -> Result<(), String> {
        let seg = PlateSegment {
            t0: R::from_f64(t0),
            top0: R::from_f64(top0),
            v: R::from_f64(v),
        };
        self.with_sim_mut(|s| s.drive_plate(seg).map_err(|e| e.to_string()))
    }
    fn release_plate(&mut self) {
        self.with_sim_mut(|s| s.release_plate());
    }
    fn checkpoint_len(&self) -> usize {
        self.borrow_sim().checkpoint_len()
    }
    fn checkpoint(&self, out: &mut Vec<u8>) {
        self.borrow_sim()
            .write_checkpoint(|b| out.extend_from_slice(b));
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.with_sim_mut(|s| s.restore_checkpoint(bytes).map_err(|e| e.to_string()))
    }
}

/// A simulation of one case, with its storage, its threads and its case.
pub struct Session {
    engine: Box<dyn Ops>,
    threads: Threads,
    case: Case,
    /// The message of the step that failed, until a checkpoint is restored.
    failed: Option<String>,
}

impl fmt::Debug for Session {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Session")
            .field("case", &self.case.name)
            .field("steps", &self.steps())
            .field("time", &self.time())
            .finish()
    }
}

fn build<R: Real + Send + Sync + 'static>(case: &Case) -> Result<Box<dyn Ops>, SessionError> {
    // Located as `sph run` locates them, so both print the same message.
    let input = |e: sph_host::error::InputError| SessionError::Input(case.locate(e).to_string());
    let cfg = case.scene_config().map_err(input)?;
    let scene: Scene<R> = sph_host::run::scene_of(case, &cfg).map_err(input)?;
    let store = HostStore::for_scene(&scene);
    let mut engine = EngineTryBuilder {
        store,
        sim_builder: |store: &mut HostStore<R>| store.simulation(scene),
    }
    .try_build()
    .map_err(|e| SessionError::Input(format!("{}: {e}", case.source)))?;
    if let Some(w) = &case.initial {
        engine.with_sim_mut(|s| w.place(&cfg, s));
    }
    Ok(Box::new(engine))
}

impl Session {
    /// A session of the case file at `path` with `KEY=VALUE` overrides, on `threads` worker
    /// threads (1: sequential; the bits are the same for any count).
    pub fn from_file(
        path: &Path,
        overrides: &[String],
        threads: usize,
    ) -> Result<Self, SessionError> {
        let case = sph_host::case::load_case(path, overrides)
            .map_err(|e| SessionError::Input(e.to_string()))?;
        Self::from_case(case, threads)
    }

    /// A session of a case given as TOML text; `base` is the folder relative to which the
    /// plate's motion CSV is found (the current folder if `None`); `source` names the text in
    /// messages.
    pub fn from_toml(
        source: &str,
        text: &str,
        base: Option<&Path>,
        overrides: &[String],
        threads: usize,
    ) -> Result<Self, SessionError> {
        let base = base.unwrap_or(Path::new("."));
        let case = parse_case(source, text, Some(base), overrides)
            .map_err(|e| SessionError::Input(e.to_string()))?;
        Self::from_case(case, threads)
    }

    /// A session of a case already read.
    pub fn from_case(case: Case, threads: usize) -> Result<Self, SessionError> {
        let threads = Threads::new(threads).map_err(SessionError::Input)?;
        let engine = match case.precision {
            Precision::F64 => build::<f64>(&case)?,
            Precision::F32 => build::<f32>(&case)?,
            Precision::Fixed => build::<Fx>(&case)?,
        };
        Ok(Session {
            engine,
            threads,
            case,
            failed: None,
        })
    }

    /// The case as read (overrides applied).
    pub fn case(&self) -> &Case {
        &self.case
    }

    /// One step; returns the time step taken \[s\]. A failed step leaves the state as it was
    /// before it and marks the session failed.
    pub fn step(&mut self) -> Result<f64, SessionError> {
        if let Some(m) = &self.failed {
            return Err(SessionError::Failed(format!(
                "the simulation stopped at an earlier failure ({m}); restore a checkpoint to go on"
            )));
        }
        let t_before = self.time();
        match self.engine.step(&self.threads) {
            Ok(dt) if self.time() > t_before => Ok(dt),
            Ok(_) => self.fail(format!(
                "step {}: the time step no longer advances the time t = {t_before} s (too small \
                 for the numeric backend's resolution)",
                self.steps()
            )),
            Err(e) => self.fail(e),
        }
    }

    fn fail<T>(&mut self, e: String) -> Result<T, SessionError> {
        let m = format!("{}: {e}", self.case.source);
        self.failed = Some(m.clone());
        Err(SessionError::Numerical(m))
    }

    /// Steps while the time is below `t` \[s\] (the first step at or after `t` is the last, as
    /// `sph run` ends at its end time). Returns the steps taken.
    pub fn advance_to(&mut self, t: f64) -> Result<u64, SessionError> {
        self.advance(t, u64::MAX)
    }

    /// Steps to the case's `run.t_end`, within `run.max_steps`: the steps `sph run` takes, so
    /// [`Session::state_hash`] is then the hash it prints.
    pub fn run_to_end(&mut self) -> Result<u64, SessionError> {
        self.advance(self.case.t_end, self.case.max_steps.unwrap_or(u64::MAX))
    }

    fn advance(&mut self, t: f64, max_steps: u64) -> Result<u64, SessionError> {
        if t.is_nan() {
            return Err(SessionError::Argument(
                "advance to t = NaN: expected a time".into(),
            ));
        }
        let start = self.steps();
        while self.time() < t && self.steps() < max_steps {
            self.step()?;
        }
        Ok(self.steps() - start)
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.engine.time()
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.engine.steps()
    }
    /// Number of fluid particles.
    pub fn n_fluid(&self) -> usize {
        self.engine.n_fluid()
    }
    /// The hex SHA-256 of the state's exact bits, as `sph run` prints it after `state-hash:`.
    pub fn state_hash(&self) -> String {
        self.engine.state_hash()
    }
    /// Writes `field` of every particle into `out[..n_fluid]`, in storage order; `out` must
    /// hold at least [`Session::n_fluid`] values.
    pub fn field_into(&self, field: Field, out: &mut [f64]) -> Result<(), SessionError> {
        self.room(out.len())?;
        self.engine.field(field, out);
        Ok(())
    }
    /// `field` of every particle, in storage order.
    pub fn field(&self, field: Field) -> Vec<f64> {
        let mut v = vec![0.0; self.n_fluid()];
        self.engine.field(field, &mut v);
        v
    }
    /// The particle number of each storage slot into `out[..n_fluid]`.
    pub fn ids_into(&self, out: &mut [u32]) -> Result<(), SessionError> {
        self.room(out.len())?;
        self.engine.ids(out);
        Ok(())
    }
    /// The particle number of each storage slot (its index in the initial lattice).
    pub fn ids(&self) -> Vec<u32> {
        let mut v = vec![0; self.n_fluid()];
        self.engine.ids(&mut v);
        v
    }
    fn room(&self, len: usize) -> Result<(), SessionError> {
        let n = self.n_fluid();
        if len < n {
            return Err(SessionError::Argument(format!(
                "a buffer of {len} values: expected room for {n} particles"
            )));
        }
        Ok(())
    }
    /// The number of gauges.
    pub fn gauge_count(&self) -> usize {
        self.engine.gauges()
    }
    /// The gauge sample the last step took, if it took one: its time \[s\] and the surface
    /// height y \[m\] at each gauge (the values `sph run` records before `gauges.level`).
    pub fn gauge_sample(&self) -> Option<(f64, Vec<f64>)> {
        self.engine.gauge()
    }
    /// The probe reading at (x, y) \[m\]: pressure \[Pa\] and kernel fill (`sph run`'s
    /// `probes.csv`); `None` outside the grid.
    pub fn probe(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        self.engine.probe(x, y)
    }
    /// The fluid's pressure force per unit width on the plate's top \[N/m\], pushing down: the
    /// `plate_top` column of `forces.csv`. `None` without a plate.
    pub fn plate_force(&self) -> Option<f64> {
        self.engine.plate_force()
    }
    /// The plate's top \[m\] and velocity \[m/s\] now; `None` without a plate.
    pub fn plate_state(&self) -> Option<(f64, f64)> {
        self.engine.plate_state()
    }
    /// Two-way coupling: the plate's top \[m\] and velocity \[m/s\] now; the next steps move it
    /// on at that velocity until the next call (`sph_kernel::Simulation::drive_plate`).
    pub fn drive_plate(&mut self, top: f64, v: f64) -> Result<(), SessionError> {
        self.drive_plate_segment(self.time(), top, v)
    }
    /// Two-way coupling with the segment's own anchor: the top is `top0 + v (t - t0)`.
    pub fn drive_plate_segment(&mut self, t0: f64, top0: f64, v: f64) -> Result<(), SessionError> {
        if self.plate_state().is_none() {
            return Err(SessionError::Argument(format!(
                "{}: the case has no plate to drive ([plate] in the case file)",
                self.case.source
            )));
        }
        self.engine.drive_plate(t0, top0, v).map_err(|e| {
            SessionError::Argument(format!("drive the plate to top {top0} m, v {v} m/s: {e}"))
        })
    }
    /// Hands the plate back to the case's displacement table.
    pub fn release_plate(&mut self) {
        self.engine.release_plate();
    }
    /// Length in bytes of [`Session::checkpoint`].
    pub fn checkpoint_len(&self) -> usize {
        self.engine.checkpoint_len()
    }
    /// The kernel's checkpoint of the state: the bytes `sph run` stores in `checkpoint.bin`
    /// after its own header and record (`sph_kernel::Simulation::write_checkpoint`).
    pub fn checkpoint(&self) -> Vec<u8> {
        let mut v = Vec::with_capacity(self.checkpoint_len());
        self.engine.checkpoint(&mut v);
        v
    }
    /// Restores [`Session::checkpoint`]'s bytes (of a session of the same case); nothing
    /// changes if they are refused. Clears a failure. A driven plate is not in a checkpoint:
    /// drive it again before the next step.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<(), SessionError> {
        self.engine.restore(bytes).map_err(|e| {
            SessionError::Checkpoint(format!("{}: checkpoint: {e}", self.case.source))
        })?;
        self.failed = None;
        Ok(())
    }
}
