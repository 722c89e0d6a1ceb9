//! `DIR/run.log`: what `sph run` printed, kept in its output folder so that the folder explains
//! itself after the terminal is gone: the start-up note, warnings, the progress as periodic
//! lines (also when the terminal showed a bar), the figures of merit, the state hash and the
//! exit status. Lines are collected from [`crate::output::io::out_line`] and [`crate::output::io::err_line`]
//! once [`start`] was called (only `sph run` calls it: a library user or a sweep collects
//! nothing), and written atomically by [`write()`] when the run ends.

use std::path::Path;
use std::sync::Mutex;

/// The file name in an output folder.
pub const FILE: &str = "run.log";

/// The lines collected so far (`None`: not collecting).
static LINES: Mutex<Option<Vec<String>>> = Mutex::new(None);

/// Starts collecting, with the command line as the first line.
pub fn start() {
    let args: Vec<String> = std::env::args().collect();
    let mut l = LINES.lock().unwrap_or_else(|p| p.into_inner());
    *l = Some(vec![format!("$ {}", args.join(" "))]);
}

/// Adds a line (if collecting).
pub fn note(line: &str) {
    let mut l = LINES.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(v) = l.as_mut() {
        v.push(line.to_string());
    }
}

/// Whether lines are being collected.
pub fn collecting() -> bool {
    LINES.lock().map(|l| l.is_some()).unwrap_or(false)
}

/// Writes `DIR/run.log`: the lines collected, then `exit status: N`, and stops collecting.
pub fn write(dir: &Path, status: u8) -> std::io::Result<()> {
    let lines = LINES
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take()
        .unwrap_or_default();
    let mut text = lines.join("\n");
    text.push_str(&format!("\nexit status: {status}\n"));
    crate::output::io::write_atomic(&dir.join(FILE), text.as_bytes())
}
