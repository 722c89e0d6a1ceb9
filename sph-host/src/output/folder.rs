//! An output folder holds the files of one run only: the run lists every file it writes in the
//! folder's manifest ([`MANIFEST`], written before the file appears under its final name, so a
//! `kill -9` never leaves an unlisted output), and a run that takes a folder over removes the
//! files of the run before it, or is refused, naming them.
//!
//! Every file written through [`crate::output::io::write_atomic_with`] into a folder that a run holds
//! ([`Recording`]) is listed automatically: a new output needs no change here. Files of other
//! names (a user's notes) are never touched.
//!
//! Rules, applied under the folder's lock before the first step (see docs/reports/reliability.md):
//! - a run that continues the folder's own checkpoint keeps the files and extends the list;
//! - a fresh run with the same settings and output schedule as the previous one (the same
//!   `run` row of `run.csv`, the sweep point fingerprint) removes the previous files, which it
//!   would write again; with other settings it is refused, naming them, unless `--force`;
//! - a fresh run with the settings of an interrupted run whose checkpoint is still there (a
//!   forgotten `--resume`) is refused with the resume command, unless `--force`, which keeps
//!   that checkpoint aside as [`PREVIOUS_CHECKPOINT`] until the new run writes its own.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The file that lists, one name a line, the files the folder's run wrote.
pub const MANIFEST: &str = "manifest.txt";
/// The checkpoint of the run a `--force` start replaced, kept until the new run writes one.
pub const PREVIOUS_CHECKPOINT: &str = "checkpoint.previous.bin";
/// The checkpoint a run writes into its folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

const MANIFEST_HEADER: &str =
    "# The files written into this folder by the run recorded in run.csv, one a line.";

/// A folder whose run is recording: its path, its identity when recording started, and the
/// names listed so far.
type Open = (PathBuf, Option<(u64, u64)>, Vec<String>);

/// The folders whose runs are recording.
static OPEN: Mutex<Vec<Open>> = Mutex::new(Vec::new());

fn open_folders() -> std::sync::MutexGuard<'static, Vec<Open>> {
    OPEN.lock().unwrap_or_else(|e| e.into_inner())
}

/// The device and inode of `dir` (`None` where unknown).
fn identity(dir: &Path) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        fs::metadata(dir).ok().map(|m| (m.dev(), m.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        None
    }
}

fn write_manifest(dir: &Path, names: &[String]) -> io::Result<()> {
    let mut text = String::from(MANIFEST_HEADER);
    text.push('\n');
    for n in names {
        text.push_str(n);
        text.push('\n');
    }
    crate::output::io::write_atomic_inner(
        &dir.join(MANIFEST),
        |w| w.write_all(text.as_bytes()),
        false,
    )
}

/// Lists `path` in its folder's manifest if a run is recording that folder (called by the
/// atomic writer before the rename).
pub(crate) fn record(path: &Path) -> io::Result<()> {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name().and_then(|n| n.to_str())) else {
        return Ok(());
    };
    let mut open = open_folders();
    let Some((d, id, names)) = open.iter_mut().find(|(d, ..)| d == dir) else {
        return Ok(());
    };
    // A folder removed and made again under the run is not the run's (another run may own
    // it): nothing is written there.
    let replaced = || {
        io::Error::other(
            "the output folder was removed or replaced while this run was writing into it; \
             nothing more is written there (rerun into a folder left alone)",
        )
    };
    if id.is_some() && identity(d) != *id {
        return Err(replaced());
    }
    if names.iter().any(|n| n == name) {
        return Ok(());
    }
    names.push(name.to_string());
    write_manifest(d, names)?;
    // Checked again after the manifest's sync, just before the caller's rename.
    if id.is_some() && identity(d) != *id {
        return Err(replaced());
    }
    Ok(())
}

/// A folder whose writes are being listed in its manifest, for as long as the value lives.
#[derive(Debug)]
pub struct Recording {
    dir: PathBuf,
}

impl Recording {
    /// Starts listing the files written into `dir` (whose lock this process holds); `names` are
    /// those already listed (a continued run's). Writes the manifest now.
    pub fn start(dir: &Path, names: Vec<String>) -> io::Result<Recording> {
        write_manifest(dir, &names)?;
        let mut open = open_folders();
        open.retain(|(d, ..)| d != dir);
        open.push((dir.to_path_buf(), identity(dir), names));
        Ok(Recording {
            dir: dir.to_path_buf(),
        })
    }

    /// The run wrote its own checkpoint or finished: the replaced run's checkpoint kept aside
    /// is no longer needed.
    pub fn drop_previous_checkpoint(&self) {
        let _ = fs::remove_file(self.dir.join(PREVIOUS_CHECKPOINT));
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        open_folders().retain(|(d, ..)| d != &self.dir);
    }
}

/// The names a folder's manifest lists (`None` without a manifest).
pub fn read_manifest(dir: &Path) -> Option<Vec<String>> {
    let text = fs::read_to_string(dir.join(MANIFEST)).ok()?;
    Some(
        text.lines()
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(str::to_string)
            .collect(),
    )
}

/// Whether `name` is one of the outputs of a run of an sph version that wrote no manifest.
fn is_output_name(name: &str) -> bool {
    const NAMES: [&str; 18] = [
        "summary.csv",
        "run.csv",
        "case.resolved.toml",
        "plate_motion.csv",
        CHECKPOINT,
        PREVIOUS_CHECKPOINT,
        "gauges.csv",
        "gauges.svg",
        "gauges_stacked.svg",
        "dam_break.csv",
        "dam_break.svg",
        "probes.csv",
        "probes.svg",
        "forces.csv",
        "forces.svg",
        crate::output::snapshot::INDEX,
        crate::output::snapshot::COLLECTION,
        MANIFEST,
    ];
    NAMES.contains(&name) || name.starts_with("snapshot_t") || name.starts_with("last_good")
}

/// The files of the previous run in `dir` that are there now (plain files and links only): the
/// manifest's names, or in a folder of an sph that wrote none, the names of its outputs.
pub fn previous_files(dir: &Path) -> Vec<String> {
    let there = |n: &str| {
        !n.contains('/')
            && fs::symlink_metadata(dir.join(n)).is_ok_and(|m| m.is_file() || m.is_symlink())
    };
    let mut names: Vec<String> = match read_manifest(dir) {
        Some(list) => list.into_iter().filter(|n| there(n)).collect(),
        None => fs::read_dir(dir)
            .map(|rd| {
                rd.filter_map(|e| e.ok()?.file_name().into_string().ok())
                    .filter(|n| is_output_name(n) && there(n))
                    .collect()
            })
            .unwrap_or_default(),
    };
    names.sort();
    names.dedup();
    names.retain(|n| n != MANIFEST);
    names
}

/// `names` for a message: up to 8, then how many in all.
pub fn name_list(names: &[String]) -> String {
    let mut s: Vec<&str> = names.iter().take(8).map(String::as_str).collect();
    let more = format!("... ({} files in all)", names.len());
    if names.len() > 8 {
        s.push(&more);
    }
    s.join(", ")
}

/// A `key,value` row of a folder's CSV file.
pub fn csv_value(path: &Path, key: &str) -> Option<String> {
    let text = fs::read_to_string(path).ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{key},")).map(str::to_string))
}

/// Whether the folder's run was stopped before its end with its checkpoint there: a
/// `checkpoint.bin` and no summary (killed) or one that says `interrupted`.
pub fn interrupted_checkpoint(dir: &Path) -> Option<PathBuf> {
    let ck = dir.join(CHECKPOINT);
    if !ck.is_file() {
        return None;
    }
    match csv_value(&dir.join("summary.csv"), "status") {
        None => Some(ck),
        Some(s) if s == "interrupted" => Some(ck),
        Some(_) => None,
    }
}

/// What a run that starts in a folder does with the previous run's files.
pub struct TakeOver<'a> {
    /// The folder (locked by this process).
    pub dir: &'a Path,
    /// The run continues the folder's own checkpoint: its files stay.
    pub continuing: bool,
    /// `--force`: remove whatever the previous run left.
    pub force: bool,
    /// This run's physics matches the folder's run (the checkpoint fingerprint).
    pub same_physics: bool,
    /// This run's settings and output schedule match the folder's run (the `run` row).
    pub same_run: bool,
    /// This run starts from the beginning (no `--resume`).
    pub fresh: bool,
}

/// Why a run may not take a folder over (bad input, exit status 2).
pub struct Refused(pub String);

impl TakeOver<'_> {
    /// Applies the rules of the module documentation: refuses, or removes the previous run's
    /// files (keeping an interrupted run's checkpoint aside under `--force`) and starts the
    /// manifest.
    pub fn apply(&self) -> Result<Result<Recording, io::Error>, Refused> {
        let dir = self.dir;
        if self.continuing {
            let names = read_manifest(dir).unwrap_or_else(|| previous_files(dir));
            return Ok(Recording::start(dir, names));
        }
        let interrupted = interrupted_checkpoint(dir);
        if let (Some(ck), true, true, false) =
            (&interrupted, self.same_physics, self.fresh, self.force)
        {
            let at = match (
                csv_value(&dir.join("summary.csv"), "steps"),
                csv_value(&dir.join("summary.csv"), "t_end"),
            ) {
                (Some(s), Some(t)) => format!(" (stopped at step {s}, t = {t} s)"),
                _ => " (killed before its end)".into(),
            };
            return Err(Refused(format!(
                "holds the checkpoint of an interrupted run of these settings{at}, which a fresh \
                 start would overwrite: resume with: {}; or pass --force to start again (the \
                 checkpoint is kept as {PREVIOUS_CHECKPOINT} until the new run writes its own)",
                resume_command(ck, dir)
            )));
        }
        let previous = previous_files(dir);
        if !previous.is_empty() && !self.same_run && !self.force {
            return Err(Refused(format!(
                "holds the files of an earlier run with other settings or outputs ({}), which \
                 this run would leave beside its own: choose another --out, remove them, or \
                 pass --force to remove them",
                name_list(&previous)
            )));
        }
        // An interrupted run's checkpoint goes aside (over an older one kept there); one kept
        // aside before stays while the physics is the same (it is still the work to resume).
        let aside = interrupted.is_some();
        let mut kept = Vec::new();
        let removed = (|| {
            for n in &previous {
                let p = dir.join(n);
                if n == CHECKPOINT && aside {
                    fs::rename(&p, dir.join(PREVIOUS_CHECKPOINT))?;
                    kept.push(PREVIOUS_CHECKPOINT.to_string());
                } else if n == PREVIOUS_CHECKPOINT && (aside || self.same_physics) {
                    if !aside {
                        kept.push(n.clone());
                    }
                } else {
                    fs::remove_file(&p).or_else(|e| match e.kind() {
                        io::ErrorKind::NotFound => Ok(()),
                        _ => Err(io::Error::new(e.kind(), format!("{}: {e}", p.display()))),
                    })?;
                }
            }
            Ok(())
        })();
        Ok(removed.and_then(|()| Recording::start(dir, kept)))
    }
}

/// This command line with `--resume CKPT` (replacing any `--resume`) and `--out OUT` (added
/// when the folder was the default), shell-quoted.
pub fn resume_command(ckpt: &Path, out: &Path) -> String {
    let args: Vec<String> = std::env::args().collect();
    let mut words: Vec<String> = Vec::new();
    let mut has_out = false;
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        if a == "--resume" {
            i += 2;
            continue;
        }
        if a.starts_with("--resume=") || a == "--force" {
            i += 1;
            continue;
        }
        has_out |= a == "--out" || a.starts_with("--out=");
        words.push(a.clone());
        i += 1;
    }
    if !has_out {
        words.push("--out".into());
        words.push(out.display().to_string());
    }
    words.push("--resume".into());
    words.push(ckpt.display().to_string());
    words
        .iter()
        .map(|w| {
            if !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c))
            {
                w.clone()
            } else {
                format!("'{}'", w.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_written_while_recording_are_listed_once_and_others_never() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        crate::output::io::write_atomic(&dir.join("before.csv"), b"x").unwrap();
        let rec = Recording::start(dir, vec!["kept.csv".into()]).unwrap();
        crate::output::io::write_atomic(&dir.join("a.csv"), b"1").unwrap();
        crate::output::io::write_atomic(&dir.join("a.csv"), b"2").unwrap();
        crate::output::io::write_atomic(&dir.join("b.svg"), b"3").unwrap();
        drop(rec);
        crate::output::io::write_atomic(&dir.join("after.csv"), b"4").unwrap();
        assert_eq!(
            read_manifest(dir).unwrap(),
            ["kept.csv", "a.csv", "b.svg"].map(String::from)
        );
    }
}
