//! `sph compare`: gauge series of several runs (and optionally the linear-theory reference of
//! `docs/refdata/uplift/wana2019_linear_cos.csv`) in one picture, one panel per gauge.

use crate::case::InputError;
use crate::plot::{panels_svg, Panel, Series};
use std::path::Path;

/// A table of columns read from a CSV with a header line (`#` lines skipped).
pub struct Table {
    /// Column names.
    pub names: Vec<String>,
    /// Columns.
    pub cols: Vec<Vec<f64>>,
}

/// Reads a numeric CSV; errors name the file and line.
pub fn read_table(path: &Path) -> Result<Table, InputError> {
    let name = path.display().to_string();
    let err = |key: String, m: String| InputError {
        file: name.clone(),
        key,
        message: m,
    };
    let text = crate::case::read_text(path).map_err(|m| err(String::new(), m))?;
    let mut names: Vec<String> = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if names.is_empty() {
            names = cells.iter().map(|s| s.to_string()).collect();
            cols = vec![Vec::new(); names.len()];
            continue;
        }
        if cells == names.iter().map(String::as_str).collect::<Vec<_>>() {
            continue; // a repeated header
        }
        if cells.len() != names.len() {
            return Err(err(
                format!("line {}", k + 1),
                format!("expected {} columns", names.len()),
            ));
        }
        for (c, v) in cells.iter().enumerate() {
            let x: f64 = v
                .parse()
                .map_err(|_| err(format!("line {}", k + 1), format!("`{v}` is not a number")))?;
            cols[c].push(x);
        }
    }
    if names.is_empty() {
        return Err(err(String::new(), "empty file".into()));
    }
    Ok(Table { names, cols })
}

/// Writes `out` (SVG) with panels for the given gauges (1-based) of each run folder, and the
/// linear-theory columns `eta_x<x>_m` of `linear` for the gauge positions `gauge_x`. Bad
/// inputs are [`crate::run::RunError::Input`], an SVG that cannot be written
/// [`crate::run::RunError::Io`].
pub fn compare(
    out: &Path,
    runs: &[std::path::PathBuf],
    gauges: &[usize],
    linear: Option<&Path>,
    gauge_x: &[f64],
    title: &str,
) -> Result<(), crate::run::RunError> {
    let mut tables = Vec::new();
    for r in runs {
        tables.push((
            r.file_name()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default(),
            read_table(&r.join("gauges.csv"))?,
        ));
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
        panels.push(Panel {
            title: format!("WG{g}{xs}"),
            x_label: "t [s]".into(),
            y_label: "eta [m]".into(),
            series,
            ..Default::default()
        });
    }
    let svg = panels_svg(title, &panels, 1);
    crate::io::write_atomic(out, svg.as_bytes())
        .map_err(|e| crate::run::RunError::Io(format!("{}: {e}", out.display())))
}
