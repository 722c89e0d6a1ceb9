//! The Python module `sph`: [`run`] runs a case as `sph run` does and returns its summary and
//! gauges; [`Simulation`] steps a case and hands out its fields as NumPy arrays (copies: the
//! kernel's buffers stay its own). Errors are exceptions carrying the message `sph run`
//! prints: `sph.InputError` (a bad case or override; the CLI's exit status 2),
//! `sph.NumericalError` (a failed step; exit status 3), `sph.CheckpointError`, all
//! subclasses of `sph.SphError`; an argument out of range is a `ValueError`.

use numpy::{PyArray1, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use sph_capi::session::{Field, Session, SessionError};
use sph_host::error::RunError;
use sph_host::run::{run_case, RunOptions};
use std::path::PathBuf;

create_exception!(sph, SphError, PyException, "An error of the sph solver.");
create_exception!(
    sph,
    InputError,
    SphError,
    "A bad case file or override (sph run's exit status 2)."
);
create_exception!(
    sph,
    NumericalError,
    SphError,
    "A step that failed (sph run's exit status 3)."
);
create_exception!(
    sph,
    CheckpointError,
    SphError,
    "A checkpoint refused (of another case, or damaged)."
);
create_exception!(
    sph,
    OutputError,
    SphError,
    "An output file that could not be written (sph run's exit status 1)."
);

fn py_err(e: SessionError) -> PyErr {
    match e {
        SessionError::Input(m) => InputError::new_err(m),
        SessionError::Numerical(m) | SessionError::Failed(m) => NumericalError::new_err(m),
        SessionError::Checkpoint(m) => CheckpointError::new_err(m),
        SessionError::Argument(m) => PyValueError::new_err(m),
    }
}

/// Runs a case file to its end time as `sph run CASE --set KEY=VALUE ...` does and returns a
/// dict: `summary` (the rows of summary.csv, values as strings), `state_hash` (the hash `sph
/// run` prints), `t` (the gauges' sample times [s], shape (samples,)) and `eta` (the elevation
/// [m] at each gauge, as gauges.csv has it, shape (gauges, samples)). With `out`, the output
/// files are written there as `sph run --out` writes them; without, nothing is written.
#[pyfunction]
#[pyo3(signature = (case, overrides=None, out=None, threads=1))]
fn run<'py>(
    py: Python<'py>,
    case: PathBuf,
    overrides: Option<Vec<String>>,
    out: Option<PathBuf>,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let sets = overrides.unwrap_or_default();
    let c =
        sph_host::case::load_case(&case, &sets).map_err(|e| InputError::new_err(e.to_string()))?;
    let mut opts = RunOptions::quiet(out.clone().unwrap_or_default());
    opts.threads = threads.max(1);
    opts.write_files = out.is_some();
    let o = py.detach(|| run_case(&c, &opts)).map_err(|e| match e {
        // Located as `sph run` locates them (file and line, or the override), same message.
        RunError::Input(e) => InputError::new_err(c.locate(e).to_string()),
        RunError::Numerical(m) => NumericalError::new_err(m),
        RunError::Io(m) => OutputError::new_err(m),
        e @ RunError::File(_) => OutputError::new_err(e.to_string()),
    })?;
    let d = PyDict::new(py);
    let summary = PyDict::new(py);
    for (k, v) in &o.summary {
        summary.set_item(k, v)?;
    }
    d.set_item("summary", summary)?;
    d.set_item("state_hash", &o.state_hash)?;
    d.set_item("t", PyArray1::from_slice(py, &o.gauge_t))?;
    let eta = if o.gauge_eta.is_empty() {
        PyArray2::zeros(py, [0, o.gauge_t.len()], false)
    } else {
        PyArray2::from_vec2(py, &o.gauge_eta).map_err(|e| PyValueError::new_err(e.to_string()))?
    };
    d.set_item("eta", eta)?;
    Ok(d)
}

/// A simulation of a case file (`Simulation(case, overrides=None, threads=1)`), stepped from
/// Python. Fields are NumPy copies in the kernel's storage order (`ids` names each slot's
/// particle); changing them changes nothing in the simulation.
#[pyclass(module = "sph")]
struct Simulation {
    s: Session,
}

impl Simulation {
    fn field<'py>(&self, py: Python<'py>, f: Field) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.s.field(f))
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (case, overrides=None, threads=1))]
    fn new(case: PathBuf, overrides: Option<Vec<String>>, threads: usize) -> PyResult<Self> {
        let s = Session::from_file(&case, &overrides.unwrap_or_default(), threads.max(1))
            .map_err(py_err)?;
        Ok(Simulation { s })
    }
    /// One step; returns the time step taken [s].
    fn step(&mut self, py: Python<'_>) -> PyResult<f64> {
        py.detach(|| self.s.step()).map_err(py_err)
    }
    /// Steps while the time is below t [s]; returns the steps taken.
    fn advance_to(&mut self, py: Python<'_>, t: f64) -> PyResult<u64> {
        py.detach(|| self.s.advance_to(t)).map_err(py_err)
    }
    /// Steps to the case's run.t_end as sph run does (then state_hash is the hash it prints).
    fn run_to_end(&mut self, py: Python<'_>) -> PyResult<u64> {
        py.detach(|| self.s.run_to_end()).map_err(py_err)
    }
    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.s.time()
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.s.steps()
    }
    /// The case's end time run.t_end [s].
    #[getter]
    fn t_end(&self) -> f64 {
        self.s.case().t_end
    }
    /// The hex SHA-256 of the state's bits, as sph run prints it after `state-hash:`.
    #[getter]
    fn state_hash(&self) -> String {
        self.s.state_hash()
    }
    /// Number of fluid particles.
    fn __len__(&self) -> usize {
        self.s.n_fluid()
    }
    /// Particle numbers of the storage slots (uint32 copy).
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_vec(py, self.s.ids())
    }
    /// Positions x [m] (copy).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.field(py, Field::X)
    }
    /// Positions y [m] (copy).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.field(py, Field::Y)
    }
    /// Velocities x [m/s] (copy).
    #[getter]
    fn vx<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.field(py, Field::Vx)
    }
    /// Velocities y [m/s] (copy).
    #[getter]
    fn vy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.field(py, Field::Vy)
    }
    /// Densities [kg/m^3] (copy).
    #[getter]
    fn rho<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.field(py, Field::Rho)
    }
    /// Pressures [Pa] (copy; from the density at the start of the last step).
    #[getter]
    fn p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.field(py, Field::P)
    }
    /// The last step's gauge sample, (t [s], surface heights y [m] as an array), or None.
    fn gauge_sample<'py>(&self, py: Python<'py>) -> Option<(f64, Bound<'py, PyArray1<f64>>)> {
        self.s
            .gauge_sample()
            .map(|(t, y)| (t, PyArray1::from_vec(py, y)))
    }
    /// The pressure probe at (x, y) [m]: (pressure [Pa], kernel fill), or None outside.
    fn probe(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        self.s.probe(x, y)
    }
    /// The fluid's force per unit width on the plate's top [N/m] (forces.csv's plate_top), or
    /// None without a plate.
    fn plate_force(&self) -> Option<f64> {
        self.s.plate_force()
    }
    /// The plate's (top [m], velocity [m/s]) now, or None without a plate.
    fn plate_state(&self) -> Option<(f64, f64)> {
        self.s.plate_state()
    }
    /// Two-way coupling: the plate's top [m] and velocity [m/s] now; the next steps move it
    /// on at that velocity until the next call.
    fn drive_plate(&mut self, top: f64, v: f64) -> PyResult<()> {
        self.s.drive_plate(top, v).map_err(py_err)
    }
    /// Hands the plate back to the case's displacement table.
    fn release_plate(&mut self) {
        self.s.release_plate()
    }
    /// The kernel's checkpoint of the state (bytes; the part of sph run's checkpoint.bin
    /// after its header and record).
    fn checkpoint<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.s.checkpoint())
    }
    /// Restores a checkpoint of a simulation of the same case.
    fn restore(&mut self, bytes: &[u8]) -> PyResult<()> {
        self.s.restore(bytes).map_err(py_err)
    }
    fn __repr__(&self) -> String {
        format!(
            "sph.Simulation(case={:?}, particles={}, steps={}, time={})",
            self.s.case().name,
            self.s.n_fluid(),
            self.s.steps(),
            self.s.time()
        )
    }
}

/// The sph WCSPH solver from Python.
#[pymodule]
fn sph(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_class::<Simulation>()?;
    let py = m.py();
    m.add("SphError", py.get_type::<SphError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("CheckpointError", py.get_type::<CheckpointError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    Ok(())
}
