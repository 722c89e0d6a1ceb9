//! `sph pareto`: error against wall time of sweep points, log-log, one marker per point, the
//! Pareto front drawn (the points no other point beats in both time and error), and the
//! combined table `accuracy.csv`.

use crate::analysis::compare::read_table_with;
use crate::error::InputError;
use sph_plot::{panels_svg, Panel, Series};
use std::path::Path;

/// One input: a sweep.csv, the metric column to plot, and a label.
pub struct Input {
    /// The sweep table.
    pub csv: std::path::PathBuf,
    /// The error column.
    pub metric: String,
    /// Label (the scene).
    pub label: String,
}

/// Parses `FILE:METRIC[:LABEL]`.
pub fn parse_input(s: &str) -> Result<Input, InputError> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() < 2 {
        return Err(InputError {
            file: "command line".into(),
            key: "--sweep".into(),
            message: format!("expected FILE:METRIC[:LABEL], got `{s}`"),
        });
    }
    Ok(Input {
        csv: parts[0].into(),
        metric: parts[1].into(),
        label: parts.get(2).unwrap_or(&parts[1]).to_string(),
    })
}

/// Indices of the Pareto-optimal points (minimal time and error), sorted by time.
pub fn pareto_front(t: &[f64], e: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..t.len())
        .filter(|&i| t[i].is_finite() && e[i].is_finite() && e[i] > 0.0)
        .collect();
    idx.sort_by(|&a, &b| t[a].total_cmp(&t[b]).then(e[a].total_cmp(&e[b])));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if e[i] < best {
            best = e[i];
            front.push(i);
        }
    }
    front
}

/// Writes `out.svg` and `accuracy.csv` beside it. Bad inputs are
/// [`crate::error::RunError::Input`], files that cannot be written [`crate::error::RunError::Io`].
pub fn pareto(out: &Path, inputs: &[Input]) -> Result<(), crate::error::RunError> {
    let mut panels = Vec::new();
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record([
        "scene", "point", "settings", "wall_s", "metric", "error", "pareto",
    ])
    .map_err(|e| csv_err(out, e))?;
    for inp in inputs {
        // A sweep.csv has text columns (status, settings): numbers where they parse, NaN
        // elsewhere, and the settings as written.
        let t = read_table_with(&inp.csv, |_, v, _| Ok(v.parse().unwrap_or(f64::NAN)))?;
        let raw = read_cells(&inp.csv)?;
        let col = |name: &str| t.names.iter().position(|n| n == name);
        let (Some(cw), Some(ce)) = (col("wall_s"), col(&inp.metric)) else {
            return Err(InputError {
                file: inp.csv.display().to_string(),
                key: inp.metric.clone(),
                message: "no such column (or no wall_s)".into(),
            }
            .into());
        };
        let (w, e) = (&t.cols[cw], &t.cols[ce]);
        let front = pareto_front(w, e);
        let settings_cols: Vec<usize> = (1..t.names.len())
            .take_while(|&i| t.names[i] != "status")
            .collect();
        for i in 0..w.len() {
            let settings = point_settings(&t.names, &settings_cols, &raw, i);
            csv.write_record([
                inp.label.clone(),
                i.to_string(),
                settings.join(";"),
                w[i].to_string(),
                inp.metric.clone(),
                e[i].to_string(),
                front.contains(&i).to_string(),
            ])
            .map_err(|e| csv_err(&inp.csv, e))?;
        }
        // One marker series per point, labelled with its settings (which dx?); a point a log
        // axis cannot show (error 0: the reference itself, or not finite) is named in the
        // title and on stderr instead of being dropped without a word.
        let shown = |i: usize| w[i].is_finite() && e[i].is_finite() && w[i] > 0.0 && e[i] > 0.0;
        let mut series: Vec<Series> = Vec::new();
        let mut hidden = Vec::new();
        for i in 0..w.len() {
            let settings = point_settings(&t.names, &settings_cols, &raw, i);
            let label = if settings.is_empty() {
                format!("point {i}")
            } else {
                settings.join(", ")
            };
            if !shown(i) {
                hidden.push(format!("{label} (error {})", e[i]));
                continue;
            }
            series.push(Series {
                label,
                x: vec![w[i]],
                y: vec![e[i]],
                dashed: false,
                markers: true,
                color: None,
            });
        }
        // The front's legend entry only when a line is drawn (two points or more).
        if front.len() >= 2 {
            series.push(Series {
                label: "Pareto front".into(),
                x: front.iter().map(|&i| w[i]).collect(),
                y: front.iter().map(|&i| e[i]).collect(),
                dashed: true,
                markers: false,
                color: Some("#d62728".into()),
            });
        }
        let mut x_label = "wall time [s]".to_string();
        if !hidden.is_empty() {
            crate::output::io::err_line(&format!(
                "note: {}: not on the log axes (error 0 or not finite): {}",
                inp.csv.display(),
                hidden.join("; ")
            ));
            x_label = format!("{x_label} ({} not drawn: error 0)", hidden.len());
        }
        panels.push(Panel {
            title: format!("{}: {} against wall time", inp.label, inp.metric),
            x_label,
            y_label: format!("{} [-]", inp.metric),
            series,
            log_x: true,
            log_y: true,
            ..Default::default()
        });
    }
    let svg = panels_svg("What accuracy costs in time", &panels, 1);
    let io = |p: &Path, e: std::io::Error| crate::error::RunError::io(p, "", e);
    crate::output::io::write_atomic(out, svg.as_bytes()).map_err(|e| io(out, e))?;
    let acc = out.with_file_name("accuracy.csv");
    let bytes = csv.into_inner().map_err(|e| io(&acc, e.into_error()))?;
    crate::output::io::write_atomic(&acc, &bytes).map_err(|e| io(&acc, e))
}

/// Sweep point `i`'s settings: `name=value` for each of the columns `cols`.
fn point_settings(names: &[String], cols: &[usize], raw: &[Vec<String>], i: usize) -> Vec<String> {
    cols.iter()
        .map(|&c| {
            let v = raw
                .get(i)
                .and_then(|r| r.get(c))
                .cloned()
                .unwrap_or_default();
            format!("{}={v}", names[c])
        })
        .collect()
}

fn csv_err(p: &Path, e: csv::Error) -> InputError {
    InputError {
        file: p.display().to_string(),
        key: e
            .position()
            .map(|p| format!("line {}", p.line()))
            .unwrap_or_default(),
        message: e.to_string(),
    }
}

/// The data rows of a CSV as text cells (quoted cells unquoted).
fn read_cells(path: &Path) -> Result<Vec<Vec<String>>, InputError> {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .flexible(true)
        .from_path(path)
        .map_err(|e| csv_err(path, e))?;
    r.records()
        .map(|rec| {
            rec.map(|r| r.iter().map(str::to_string).collect())
                .map_err(|e| csv_err(path, e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_keeps_only_undominated_points() {
        let t = [1.0, 2.0, 3.0, 4.0, 2.5];
        let e = [0.5, 0.6, 0.2, 0.1, 0.3];
        assert_eq!(pareto_front(&t, &e), vec![0, 4, 2, 3]);
    }

    #[test]
    fn quoted_cells_with_commas_keep_their_columns() {
        let dir = tempfile::tempdir().unwrap();
        let sweep = dir.path().join("sweep.csv");
        // As `sph sweep` writes it: a text column quoted because it holds commas.
        std::fs::write(
            &sweep,
            "point,dx,status,effects,wall_s,err\n\
             0,0.02,ok,\"a=1,b=2\",2.5,0.1\n\
             1,0.01,ok,\"a=1,b=3\",9,0.05\n",
        )
        .unwrap();
        let out = dir.path().join("p.svg");
        let input = parse_input(&format!("{}:err:my, scene", sweep.display())).unwrap();
        pareto(&out, &[input]).unwrap();
        let mut r = csv::Reader::from_path(dir.path().join("accuracy.csv")).unwrap();
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(&rows[1][0], "my, scene");
        assert_eq!(&rows[1][2], "dx=0.01");
        assert_eq!(
            (&rows[1][3], &rows[1][5], &rows[1][6]),
            ("9", "0.05", "true")
        );
    }
}
