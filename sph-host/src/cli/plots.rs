//! `sph compare` and `sph pareto`: pictures made from the files of earlier runs and sweeps.

use super::Outcome;
use crate::error::RunError;
use clap::Args;
use std::path::PathBuf;

/// The arguments of `sph pareto`.
#[derive(Args)]
pub struct ParetoArgs {
    /// Output SVG (accuracy.csv is written beside it).
    out: PathBuf,
    /// FILE:METRIC or FILE:METRIC:LABEL, e.g. out/sweeps/acc/sweep.csv:pressure_rms_error_rel:still water
    #[arg(long = "sweep", required = true)]
    sweeps: Vec<String>,
}

/// The arguments of `sph compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// Output SVG file.
    out: PathBuf,
    /// Run folders (each with a gauges.csv); the folder name is the label.
    runs: Vec<PathBuf>,
    /// Gauges to plot, 1-based (repeatable; default 1, 4, 8).
    #[arg(long = "gauge")]
    gauges: Vec<usize>,
    /// Linear-theory CSV (columns t_s, eta_x0.600_m, ...).
    #[arg(long)]
    linear: Option<PathBuf>,
    /// Title.
    #[arg(long, default_value = "gauge comparison")]
    title: String,
}

/// `sph pareto OUT --sweep FILE:METRIC...`.
pub fn pareto(a: ParetoArgs) -> Outcome {
    let inputs = a
        .sweeps
        .iter()
        .map(|s| crate::analysis::pareto::parse_input(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(RunError::from)?;
    crate::analysis::pareto::pareto(&a.out, &inputs)?;
    Ok(0)
}

/// The gauges of the paper's scene, for `sph compare` when the first run has no resolved case.
const PAPER_GAUGES: [f64; 8] = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3];

/// `sph compare OUT RUN...`.
pub fn compare(a: CompareArgs) -> Outcome {
    let gauges = if a.gauges.is_empty() {
        vec![1, 4, 8]
    } else {
        a.gauges
    };
    // The gauges of the first run's resolved case; the paper's without one.
    let xs = a
        .runs
        .first()
        .map(|r| r.join(crate::case::resolved::FILE))
        .filter(|p| p.is_file())
        .and_then(|p| crate::case::load_case(&p, &[]).ok())
        .map(|c| c.gauges)
        .filter(|g| !g.is_empty())
        .unwrap_or_else(|| PAPER_GAUGES.to_vec());
    crate::analysis::compare::compare(
        &a.out,
        &a.runs,
        &gauges,
        a.linear.as_deref(),
        &xs,
        &a.title,
    )?;
    Ok(0)
}
