//! The host's errors: bad input ([`InputError`], exit status 2) and how a run ended badly
//! ([`RunError`]); [`IoContext`] names the file of an `std::io::Error`.

use std::fmt;
use std::path::{Path, PathBuf};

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

/// A file or folder that could not be read or written: `PATH: [DOING: ]ERROR`, then the
/// note's lines (what still works, how to go on), if any.
#[derive(Debug)]
pub struct IoError {
    /// The file or folder.
    pub path: PathBuf,
    /// What was being done to it (`cannot lock the folder`), or empty.
    pub doing: &'static str,
    /// The operating system's error.
    pub source: std::io::Error,
    /// Lines shown after the error, or empty.
    pub note: String,
}

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.path.display())?;
        if !self.doing.is_empty() {
            write!(f, "{}: ", self.doing)?;
        }
        write!(f, "{}", self.source)?;
        if !self.note.is_empty() {
            write!(f, "\n{}", self.note)?;
        }
        Ok(())
    }
}

impl std::error::Error for IoError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// How a run ended badly; [`RunError::exit_code`] is the status `sph` exits with.
#[derive(Debug)]
pub enum RunError {
    /// Bad input (exit status 2): nothing was written.
    Input(InputError),
    /// Numerical failure (exit status 3): the last good state was written.
    Numerical(String),
    /// A file or folder that could not be read or written (exit status 1).
    File(IoError),
    /// Could not write output, without an `std::io::Error` to name (exit status 1): a table
    /// that did not serialise, the thread pool, several files' errors at once.
    Io(String),
}

impl From<InputError> for RunError {
    fn from(e: InputError) -> Self {
        RunError::Input(e)
    }
}

impl From<IoError> for RunError {
    fn from(e: IoError) -> Self {
        RunError::File(e)
    }
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Input(e) => write!(f, "{e}"),
            RunError::File(e) => write!(f, "{e}"),
            RunError::Numerical(m) | RunError::Io(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for RunError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunError::Input(e) => Some(e),
            RunError::File(e) => Some(&e.source),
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
            RunError::File(_) | RunError::Io(_) => 1,
        }
    }

    /// The `std::io::Error` of `path` as [`RunError::File`]: `PATH: [DOING: ]ERROR`.
    pub fn io(path: &Path, doing: &'static str, source: std::io::Error) -> RunError {
        RunError::File(IoError {
            path: path.to_path_buf(),
            doing,
            source,
            note: String::new(),
        })
    }

    /// An output error with `note` shown on the lines after it (a numerical failure or bad
    /// input unchanged).
    pub fn with_note(self, note: String) -> RunError {
        match self {
            RunError::File(e) => RunError::File(IoError { note, ..e }),
            RunError::Io(m) => RunError::Io(format!("{m}\n{note}")),
            e => e,
        }
    }
}

/// Names the file of an `std::io::Error`: `write_atomic(&p, b).at(&p)?`.
pub trait IoContext<T> {
    /// The error as [`RunError::File`]: `PATH: ERROR`.
    fn at(self, path: &Path) -> Result<T, RunError>;
    /// The error as [`RunError::File`]: `PATH: DOING: ERROR`.
    fn doing(self, path: &Path, doing: &'static str) -> Result<T, RunError>;
}

impl<T> IoContext<T> for std::io::Result<T> {
    fn at(self, path: &Path) -> Result<T, RunError> {
        self.doing(path, "")
    }
    fn doing(self, path: &Path, doing: &'static str) -> Result<T, RunError> {
        self.map_err(|e| RunError::io(path, doing, e))
    }
}
