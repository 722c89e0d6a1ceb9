//! The host's errors: bad input ([`InputError`], exit status 2) and how a run ended badly
//! ([`RunError`]).

use std::fmt;

/// A bad input: file, key or line, and what was expected. Exit status 2.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file (or `--set`, or the option name).
    pub file: String,
    /// The key or line.
    pub key: String,
    /// What was wrong and what was expected.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.key, self.message)
        }
    }
}

impl std::error::Error for InputError {}

impl InputError {
    /// The process's exit status for bad input: 2.
    pub fn exit_code(&self) -> u8 {
        2
    }
}

/// How a run ended badly; [`RunError::exit_code`] is the status `sph` exits with.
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

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Input(e) => write!(f, "{e}"),
            RunError::Numerical(m) | RunError::Io(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for RunError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunError::Input(e) => Some(e),
            RunError::Numerical(_) | RunError::Io(_) => None,
        }
    }
}

impl RunError {
    /// The process's exit status: 2 bad input, 3 numerical failure, 1 output error.
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Input(e) => e.exit_code(),
            RunError::Numerical(_) => 3,
            RunError::Io(_) => 1,
        }
    }
}
