//! Output files: written atomically (temporary file, then rename), so a run killed at any
//! moment leaves either no file or a complete one.

use std::fmt::Write as _;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through `path.tmp` and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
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
