//! `sph compare`: gauge series of several runs (and optionally the linear-theory reference of
//! `docs/refdata/uplift/wana2019_linear_cos.csv`) in one picture, one panel per gauge.

use crate::error::{InputError, IoContext as _};
use sph_plot::{panels_svg, Panel, Series};
use std::path::Path;

/// A table of columns read from a CSV with a header line (`#` lines skipped).
#[derive(Debug)]
pub struct Table {
    /// Column names.
    pub names: Vec<String>,
    /// Columns.
    pub cols: Vec<Vec<f64>>,
}

/// Reads a numeric CSV (`csv` crate: `#` comment lines skipped, cells trimmed, quoted cells
/// accepted); errors name the file and line.
pub fn read_table(path: &Path) -> Result<Table, InputError> {
    read_table_with(path, |name, v, line| {
        v.parse().map_err(|_| InputError {
            file: name.to_string(),
            key: format!("line {line}"),
            message: format!("`{v}` is not a number"),
        })
    })
}

/// Reads a CSV with a header line into columns, converting each cell with `cell(file, text,
/// line)`. A repeated header line (as left by concatenated files) is skipped.
pub fn read_table_with(
    path: &Path,
    cell: impl Fn(&str, &str, u64) -> Result<f64, InputError>,
) -> Result<Table, InputError> {
    let name = path.display().to_string();
    let err = |key: String, m: String| InputError {
        file: name.clone(),
        key,
        message: m,
    };
    let text = crate::case::read_text(path).map_err(|m| err(String::new(), m))?;
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let names: Vec<String> = r
        .headers()
        .map_err(|e| err(String::new(), e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    if names.is_empty() || names.iter().all(String::is_empty) {
        return Err(err(String::new(), "empty file".into()));
    }
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for rec in r.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line()).unwrap_or(0);
            err(format!("line {line}"), e.to_string())
        })?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        if rec.iter().eq(names.iter().map(String::as_str)) {
            continue; // a repeated header
        }
        if rec.len() != names.len() {
            return Err(err(
                format!("line {line}"),
                format!("expected {} columns, found {}", names.len(), rec.len()),
            ));
        }
        for (c, v) in rec.iter().enumerate() {
            cols[c].push(cell(&name, v, line)?);
        }
    }
    Ok(Table { names, cols })
}

/// The `gauges.level` of a run folder: the `gauge_level` row of its `summary.csv`, or, for a
/// folder written before gauges.csv started with its header, the comment line
/// `# gauges.level = <level>: ...` that began that file.
fn gauge_level(run: &Path) -> Option<String> {
    if let Ok(mut r) = csv::Reader::from_path(run.join("summary.csv")) {
        let level = r
            .records()
            .map_while(Result::ok)
            .find(|rec| rec.get(0) == Some("gauge_level"))
            .and_then(|rec| rec.get(1).map(str::to_string));
        if level.is_some() {
            return level;
        }
    }
    let text = crate::case::read_text(&run.join("gauges.csv")).ok()?;
    let rest = text.lines().next()?.strip_prefix("# gauges.level = ")?;
    Some(rest.split(':').next()?.trim().to_string())
}

/// The settings of a run folder's `case.resolved.toml` as `key=value` pairs (dotted keys, the
/// provenance left out), or `None` without one.
fn settings(run: &Path) -> Option<Vec<(String, String)>> {
    let text = std::fs::read_to_string(run.join(crate::case::resolved::FILE)).ok()?;
    let table: toml::Table = text.parse().ok()?;
    fn flat(prefix: &str, t: &toml::Table, out: &mut Vec<(String, String)>) {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(sub) => flat(&key, sub, out),
                toml::Value::String(s) => out.push((key, s.clone())),
                v => out.push((key, v.to_string())),
            }
        }
    }
    let mut out = Vec::new();
    flat("", &table, &mut out);
    out.retain(|(k, _)| !k.starts_with("provenance."));
    Some(out)
}

/// A label per run: the settings in which the runs' resolved cases differ (`dx=0.006,
/// h_over_dx=2`), so that sweep points (folders `0000`, `0001`, ...) say what they are; the
/// folder name when a run has no resolved case or all agree.
pub fn run_labels(runs: &[std::path::PathBuf]) -> Vec<String> {
    let folder = |r: &Path| {
        r.file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| r.display().to_string())
    };
    let all: Option<Vec<Vec<(String, String)>>> = runs.iter().map(|r| settings(r)).collect();
    let Some(all) = all.filter(|a| a.len() > 1) else {
        return runs.iter().map(|r| folder(r)).collect();
    };
    let value = |s: &[(String, String)], k: &str| {
        s.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone())
    };
    let mut keys: Vec<String> = all.iter().flatten().map(|(k, _)| k.clone()).collect();
    keys.sort();
    keys.dedup();
    let differing: Vec<String> = keys
        .into_iter()
        .filter(|k| all.iter().any(|s| value(s, k) != value(&all[0], k)))
        .collect();
    if differing.is_empty() {
        return runs.iter().map(|r| folder(r)).collect();
    }
    all.iter()
        .map(|s| {
            differing
                .iter()
                .map(|k| format!("{k}={}", value(s, k).unwrap_or_else(|| "-".into())))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect()
}

/// Writes `out` (SVG) with panels for the given gauges (1-based) of each run folder, and the
/// linear-theory columns `eta_x<x>_m` of `linear` for the gauge positions `gauge_x`. Bad
/// inputs are [`crate::error::RunError::Input`], an SVG that cannot be written
/// [`crate::error::RunError::Io`].
pub fn compare(
    out: &Path,
    runs: &[std::path::PathBuf],
    gauges: &[usize],
    linear: Option<&Path>,
    gauge_x: &[f64],
    title: &str,
) -> Result<(), crate::error::RunError> {
    let mut tables = Vec::new();
    let names = run_labels(runs);
    for (r, name) in runs.iter().zip(names) {
        let path = r.join("gauges.csv");
        // The run's gauge level (the first line of its gauges.csv) goes into its label.
        let label = match gauge_level(r) {
            Some(level) => format!("{name} (gauges.level = {level})"),
            None => name,
        };
        tables.push((label, read_table(&path)?));
    }
    let lin = match linear {
        Some(p) => Some(read_table(p)?),
        None => None,
    };
    let mut panels = Vec::new();
    for &g in gauges {
        let mut series = Vec::new();
        for (label, t) in &tables {
            let col = format!("WG{g}");
            if let Some(c) = t.names.iter().position(|n| *n == col) {
                series.push(Series {
                    label: label.clone(),
                    x: t.cols[0].clone(),
                    y: t.cols[c].clone(),
                    dashed: false,
                    markers: false,
                    color: None,
                });
            }
        }
        if let (Some(l), Some(&x)) = (&lin, gauge_x.get(g - 1)) {
            let col = format!("eta_x{x:.3}_m");
            if let Some(c) = l.names.iter().position(|n| *n == col) {
                series.push(Series {
                    label: "linear theory".into(),
                    x: l.cols[0].clone(),
                    y: l.cols[c].clone(),
                    dashed: true,
                    markers: false,
                    color: Some("#444444".into()),
                });
            }
        }
        let xs = gauge_x
            .get(g - 1)
            .map(|x| format!(" (x = {x} m)"))
            .unwrap_or_default();
        // Headroom above the highest crest: the legend's corner holds no curve.
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let y_range = (lo < hi).then(|| {
            let rows = (series.len() as f64).max(1.0);
            (lo - 0.05 * (hi - lo), hi + (0.15 + 0.08 * rows) * (hi - lo))
        });
        panels.push(Panel {
            title: format!("WG{g}{xs}"),
            x_label: "t [s]".into(),
            y_label: "eta [m]".into(),
            series,
            y_range,
            ..Default::default()
        });
    }
    let svg = panels_svg(title, &panels, 1);
    crate::output::io::write_atomic(out, svg.as_bytes()).at(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_read_quoted_cells_and_name_bad_lines() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, "# c\nt,\"WG1\"\n0,1.5\n\"1\",2\n").unwrap();
        let t = read_table(&p).unwrap();
        assert_eq!(t.names, ["t", "WG1"]);
        assert_eq!(t.cols, [vec![0.0, 1.0], vec![1.5, 2.0]]);
        std::fs::write(&p, "t,WG1\n0,1\n1,x\n").unwrap();
        let e = read_table(&p).unwrap_err();
        assert_eq!(e.key, "line 3", "{e}");
        std::fs::write(&p, "t,WG1\n0,1,2\n").unwrap();
        assert_eq!(read_table(&p).unwrap_err().key, "line 2");
    }

    #[test]
    fn compared_runs_are_labelled_with_their_gauge_level() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        // A folder of today (the level in summary.csv) and one of before (a comment line).
        std::fs::write(a.join("gauges.csv"), "t,WG1\n0,0\n1,0.01\n").unwrap();
        std::fs::write(a.join("summary.csv"), "key,value\ngauge_level,depth\n").unwrap();
        let head = "# gauges.level = initial: eta = y_surface(t) - y_surface(0)\n";
        std::fs::write(b.join("gauges.csv"), format!("{head}t,WG1\n0,0\n1,0.01\n")).unwrap();
        assert_eq!(gauge_level(&a).as_deref(), Some("depth"));
        assert_eq!(gauge_level(&b).as_deref(), Some("initial"));
        assert_eq!(gauge_level(dir.path()), None);
        let out = dir.path().join("c.svg");
        compare(&out, &[a, b], &[1], None, &[0.6], "t").unwrap();
        let svg = std::fs::read_to_string(&out).unwrap();
        assert!(svg.contains("a (gauges.level = depth)"), "{svg}");
    }
}
