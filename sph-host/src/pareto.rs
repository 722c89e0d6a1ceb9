//! `sph pareto`: error against wall time of sweep points, log-log, one marker per point, the
//! Pareto front drawn (the points no other point beats in both time and error), and the
//! combined table `accuracy.csv`.

use crate::case::InputError;
use crate::compare::read_table;
use crate::plot::{panels_svg, Panel, Series};
use std::fmt::Write as _;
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
/// [`crate::run::RunError::Input`], files that cannot be written [`crate::run::RunError::Io`].
pub fn pareto(out: &Path, inputs: &[Input]) -> Result<(), crate::run::RunError> {
    let mut panels = Vec::new();
    let mut csv = String::from("scene,point,settings,wall_s,metric,error,pareto\n");
    for inp in inputs {
        let t = read_table(&inp.csv).or_else(|_| read_text_table(&inp.csv))?;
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
        // The settings as written (text columns such as precision are not numbers).
        let raw: Vec<Vec<String>> = std::fs::read_to_string(&inp.csv)
            .unwrap_or_default()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        for i in 0..w.len() {
            let settings: Vec<String> = settings_cols
                .iter()
                .map(|&c| {
                    let v = raw
                        .get(i)
                        .and_then(|r| r.get(c))
                        .cloned()
                        .unwrap_or_default();
                    format!("{}={v}", t.names[c])
                })
                .collect();
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{}",
                inp.label,
                i,
                settings.join(";"),
                w[i],
                inp.metric,
                e[i],
                front.contains(&i)
            );
        }
        panels.push(Panel {
            title: format!("{}: {} against wall time", inp.label, inp.metric),
            x_label: "wall time [s]".into(),
            y_label: inp.metric.clone(),
            series: vec![
                Series {
                    label: "sweep points".into(),
                    x: w.clone(),
                    y: e.clone(),
                    dashed: false,
                    markers: true,
                    color: None,
                },
                Series {
                    label: "Pareto front".into(),
                    x: front.iter().map(|&i| w[i]).collect(),
                    y: front.iter().map(|&i| e[i]).collect(),
                    dashed: true,
                    markers: false,
                    color: Some("#d62728".into()),
                },
            ],
            log_x: true,
            log_y: true,
            ..Default::default()
        });
    }
    let svg = panels_svg("What accuracy costs in time", &panels, 1);
    let io =
        |p: &Path, e: std::io::Error| crate::run::RunError::Io(format!("{}: {e}", p.display()));
    crate::io::write_atomic(out, svg.as_bytes()).map_err(|e| io(out, e))?;
    let acc = out.with_file_name("accuracy.csv");
    crate::io::write_atomic(&acc, csv.as_bytes()).map_err(|e| io(&acc, e))
}

/// A sweep.csv has text columns (status, settings): keep the numeric ones, NaN elsewhere.
fn read_text_table(path: &Path) -> Result<crate::compare::Table, InputError> {
    let name = path.display().to_string();
    let text = crate::case::read_text(path).map_err(|m| InputError {
        file: name.clone(),
        key: String::new(),
        message: m,
    })?;
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols = vec![Vec::new(); names.len()];
    for l in lines {
        for (c, v) in l.split(',').enumerate().take(names.len()) {
            cols[c].push(v.trim_matches('"').parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    Ok(crate::compare::Table { names, cols })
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
}
