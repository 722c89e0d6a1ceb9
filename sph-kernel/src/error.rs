//! Errors: every failure of the kernel is a value, never a panic.

use core::fmt;

/// Which caller-provided buffer was too small.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Buffer {
    /// Fluid particle arrays (the real-number buffer).
    Fluid,
    /// Ghost and dummy particle arrays (the byte buffer, or too many boundary points).
    Boundary,
    /// Index arrays and rates (the u32 and derivative buffers).
    Sorted,
    /// Cell table of the neighbour grid.
    Cells,
}

/// A per-particle quantity named in a diagnostic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Position x or y.
    Position,
    /// Velocity.
    Velocity,
    /// Density.
    Density,
    /// Acceleration or density rate.
    Rate,
    /// The time step.
    TimeStep,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Density => "density",
            Quantity::Rate => "acceleration or density rate",
            Quantity::TimeStep => "time step",
        })
    }
}

/// A scene that failed validation: the key (dotted path as in the case file) and what was expected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneError {
    /// The offending key, e.g. `"plate.x1"`.
    pub key: &'static str,
    /// What was expected, e.g. `"must lie inside the tank (0 < x1 <= tank.length)"`.
    pub expected: &'static str,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.key, self.expected)
    }
}

/// Everything that can stop a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// The scene is invalid.
    Scene(SceneError),
    /// A caller-provided buffer is too small.
    Capacity {
        /// Which buffer.
        buffer: Buffer,
        /// Entries needed (at least).
        needed: usize,
        /// Entries available.
        capacity: usize,
    },
    /// A numerical blow-up: a non-finite value or a density outside the scene's bounds.
    Numerical {
        /// Step number at which it was detected.
        step: u64,
        /// Simulated time \[s\] at the end of that step.
        time: f64,
        /// Fluid particle index.
        particle: usize,
        /// The quantity.
        quantity: Quantity,
        /// Its value (x for positions, |u| for velocity, rho for density).
        value: f64,
    },
    /// A checkpoint that does not belong to this simulation.
    Checkpoint(CheckpointError),
    /// A fluid particle left the tank or entered a wall or the plate.
    LeftDomain {
        /// Step number.
        step: u64,
        /// Simulated time \[s\].
        time: f64,
        /// Fluid particle index.
        particle: usize,
        /// Its position \[m\].
        x: f64,
        /// Its position \[m\].
        y: f64,
    },
}

/// Why a checkpoint could not be restored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CheckpointError {
    /// Too short, or the wrong length for this scene.
    Length,
    /// Not a kernel checkpoint, or another format version.
    Format,
    /// Written for another numeric type.
    Precision,
    /// Written for another particle count (another scene).
    Particles,
    /// A time that is negative or not finite.
    Time,
    /// The source gave other bytes on the second pass of a restore than on the first.
    Changed,
}

impl fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CheckpointError::Length => "too short, or the wrong length for this scene",
            CheckpointError::Format => "not a kernel checkpoint, or another format version",
            CheckpointError::Precision => "written for another numeric type",
            CheckpointError::Particles => "written for another particle count (another scene)",
            CheckpointError::Time => "a time that is negative or not finite",
            CheckpointError::Changed => "the source changed between the two passes of a restore",
        })
    }
}

impl core::error::Error for SceneError {}
impl core::error::Error for CheckpointError {}

impl core::error::Error for Error {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Error::Scene(e) => Some(e),
            Error::Checkpoint(e) => Some(e),
            _ => None,
        }
    }
}

impl From<SceneError> for Error {
    fn from(e: SceneError) -> Self {
        Error::Scene(e)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Scene(e) => write!(f, "invalid scene: {e}"),
            Error::Checkpoint(e) => write!(f, "checkpoint rejected: {e}"),
            Error::Capacity { buffer, needed, capacity } => write!(
                f,
                "{buffer:?} buffer too small: {needed} entries needed, {capacity} available"
            ),
            Error::Numerical { step, time, particle, quantity, value } => write!(
                f,
                "numerical failure at step {step}, t = {time:.6} s: particle {particle}, {quantity} = {value:e}"
            ),
            Error::LeftDomain { step, time, particle, x, y } => write!(
                f,
                "particle {particle} left the fluid domain at step {step}, t = {time:.6} s: (x, y) = ({x}, {y}) m"
            ),
        }
    }
}
