//! Output files: written atomically (temporary file, then rename), so a run killed at any
//! moment leaves either no file or a complete one.

use std::fmt::Write as _;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through `path.tmp` and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes what `fill` writes to `path` through `path.tmp` (buffered) and a rename: a large
/// file (a snapshot, a checkpoint) streams to disk instead of being built in memory first,
/// so writing it adds no more than the buffer to the run's peak memory.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, fs::File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
}

/// A `key,value` CSV in the given order.
pub fn key_value_csv(rows: &[(String, String)]) -> String {
    let mut s = String::from("key,value\n");
    for (k, v) in rows {
        let v = if v.contains(',') || v.contains('"') {
            format!("\"{}\"", v.replace('"', "\"\""))
        } else {
            v.clone()
        };
        let _ = writeln!(s, "{k},{v}");
    }
    s
}

/// Reads the `case` value of an existing `summary.csv`, if any.
pub fn summary_case(dir: &Path) -> Option<String> {
    let text = fs::read_to_string(dir.join("summary.csv")).ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix("case,").map(str::to_string))
}
