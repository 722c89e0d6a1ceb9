//! Output files: written atomically (a temporary file, then a rename, then a sync of the folder),
//! so a run killed at any moment leaves either no file or a complete one; and messages that
//! never stop a run when stdout or stderr is closed or full.
//!
//! Temporary files are named `<file>.<pid>-<n>.sph-tmp` (unique to the process and the write)
//! and created with create-new semantics, which never follows a symlink planted at that name.
//! A failed write removes its temporary file; [`clear_stale_temporaries`] removes those a killed
//! run left behind.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The suffix of every temporary file.
pub const TMP_SUFFIX: &str = ".sph-tmp";

/// A fresh temporary name beside `path`, unique to this process and this write.
fn temporary_name(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}-{n}{TMP_SUFFIX}", std::process::id()));
    PathBuf::from(tmp)
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes what `fill` writes to `path` through a temporary file (buffered, created new, never
/// through a symlink) and a rename, then syncs the folder so the rename itself is durable. A
/// large file (a snapshot, a checkpoint) streams to disk instead of being built in memory
/// first, so writing it adds no more than the buffer to the run's peak memory. On any error the
/// temporary file is removed and `path` is left as it was.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write_atomic_inner(path, fill, true)
}

/// Tries a few fresh names for the temporary file: a name already taken (a directory or a
/// file left there by a process of the same number) is skipped, not an error.
const TEMPORARY_TRIES: usize = 8;

/// [`write_atomic_with`]; `record` asks [`crate::output::folder::record`] to list the file in its
/// folder's manifest before it appears under its final name (the manifest itself is written
/// with `record = false`).
pub(crate) fn write_atomic_inner(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    record: bool,
) -> std::io::Result<()> {
    let mut tries = 0;
    let (tmp, file) = loop {
        let tmp = temporary_name(path);
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => break (tmp, f),
            Err(e)
                if e.kind() == std::io::ErrorKind::AlreadyExists && tries + 1 < TEMPORARY_TRIES =>
            {
                tries += 1;
            }
            Err(e) => {
                return Err(std::io::Error::new(
                    e.kind(),
                    format!("cannot create the temporary file {}: {e}", tmp.display()),
                ))
            }
        }
    };
    let written = (|| {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        drop(f);
        if record {
            crate::output::folder::record(path)?;
        }
        // The temporary was just made, so a rename that cannot find it means its folder was
        // moved away (and maybe made again) meanwhile.
        fs::rename(&tmp, path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => std::io::Error::new(
                e.kind(),
                "the output folder was removed or replaced while this file was written",
            ),
            _ => e,
        })
    })();
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    sync_parent(path);
    Ok(())
}

/// Syncs the folder holding `path` (the rename's directory entry). Best effort: a file system
/// that cannot sync a folder still has the file.
fn sync_parent(path: &Path) {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Whether `name` is a temporary file of [`write_atomic_with`] (or of the versions before it,
/// which wrote `<output>.tmp` for the outputs of a run).
fn is_temporary(name: &str) -> bool {
    if name.ends_with(TMP_SUFFIX) {
        return true;
    }
    let Some(stem) = name.strip_suffix(".tmp") else {
        return false;
    };
    [
        "summary.csv",
        "checkpoint.bin",
        "gauges.csv",
        "gauges.svg",
        "dam_break.csv",
        "dam_break.svg",
    ]
    .contains(&stem)
        || stem.starts_with("snapshot_t")
        || stem.starts_with("last_good")
}

/// Removes the temporary files a killed or failed run left in `dir` (only names of this
/// program's own scheme). Call it only while holding the folder's lock ([`FolderLock`]), so no
/// running writer's file is removed. Returns how many were removed.
/// Entries of such a name that are not plain files or symlinks (a folder someone made there)
/// are skipped: the writer never uses a taken name. An error names the entry.
pub fn clear_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let mut n = 0;
    for e in fs::read_dir(dir)? {
        let e = e?;
        if !e.file_name().to_str().is_some_and(is_temporary) {
            continue;
        }
        let path = e.path();
        let named = |err: std::io::Error| {
            std::io::Error::new(err.kind(), format!("{}: {err}", path.display()))
        };
        let kind = e.file_type().map_err(named)?;
        if !(kind.is_file() || kind.is_symlink()) {
            continue;
        }
        fs::remove_file(&path).map_err(named)?;
        n += 1;
    }
    Ok(n)
}

/// An exclusive lock on an output folder, held while the value lives: an advisory `flock` on
/// the folder itself (no lock file to leave behind; the kernel drops it when the process dies,
/// even by `kill -9`).
#[derive(Debug)]
pub struct FolderLock {
    dir: fs::File,
}

impl FolderLock {
    /// Locks `dir` (which must exist) without waiting. `Ok(None)` when another process holds
    /// the lock.
    pub fn try_new(dir: &Path) -> std::io::Result<Option<FolderLock>> {
        Self::try_open(fs::File::open(dir)?, false)
    }

    /// A shared lock on `dir`: any number of shared holders (the shards of one sweep), and
    /// no exclusive one ([`FolderLock::try_new`]) meanwhile. `Ok(None)` when it is held
    /// exclusively.
    pub fn try_shared(dir: &Path) -> std::io::Result<Option<FolderLock>> {
        Self::try_open(fs::File::open(dir)?, true)
    }

    /// An exclusive lock on the file `path` (created empty if missing, never truncated).
    pub fn try_file(path: &Path) -> std::io::Result<Option<FolderLock>> {
        let f = fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)?;
        Self::try_open(f, false)
    }

    fn try_open(f: fs::File, shared: bool) -> std::io::Result<Option<FolderLock>> {
        let r = if shared {
            f.try_lock_shared()
        } else {
            f.try_lock()
        };
        match r {
            Ok(()) => Ok(Some(FolderLock { dir: f })),
            Err(fs::TryLockError::WouldBlock) => Ok(None),
            Err(fs::TryLockError::Error(e)) => Err(e),
        }
    }
}

impl FolderLock {
    /// Whether `dir` is still the folder this lock holds. A folder removed (or renamed) and
    /// made again while a run writes into it is another folder, one the lock does not cover
    /// and another run may hold: files written by path would land there.
    pub fn holds(&self, dir: &Path) -> bool {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            match (self.dir.metadata(), fs::metadata(dir)) {
                (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
                _ => false,
            }
        }
        #[cfg(not(unix))]
        {
            dir.is_dir()
        }
    }
}

/// Checks that files can be created in `dir` now (a read-only or full folder is found before
/// a run, not after it): creates, writes, syncs and removes a probe file.
pub fn check_writable(dir: &Path) -> std::io::Result<()> {
    let probe = temporary_name(&dir.join(".write-probe"));
    let r = (|| {
        let mut f = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)?;
        f.write_all(b"sph\n")?;
        f.sync_all()
    })();
    let _ = fs::remove_file(&probe);
    r
}

/// A `key,value` CSV in the given order.
pub fn key_value_csv(rows: &[(String, String)]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["key", "value"]).expect("a CSV in memory");
    for (k, v) in rows {
        w.write_record([k, v]).expect("a CSV in memory");
    }
    String::from_utf8(w.into_inner().expect("a CSV in memory")).expect("UTF-8 cells")
}

/// Reads the `case` value of an existing `summary.csv`, if any.
pub fn summary_case(dir: &Path) -> Option<String> {
    let mut r = csv::Reader::from_path(dir.join("summary.csv")).ok()?;
    r.records()
        .map_while(Result::ok)
        .find(|rec| rec.get(0) == Some("case"))
        .and_then(|rec| rec.get(1).map(str::to_string))
}

/// Prints a line on stdout; a closed or full stdout drops it (never a panic, never an error
/// that stops a run).
pub fn out_line(line: &str) {
    crate::output::runlog::note(line);
    let mut o = std::io::stdout().lock();
    let _ = writeln!(o, "{line}");
    let _ = o.flush();
}

/// Prints a line on stderr; a closed or full stderr drops it.
pub fn err_line(line: &str) {
    crate::output::runlog::note(line);
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}
