//! The gauge files beside `gauges.svg`: `gauges.csv` and `gauges_stacked.svg`, the eight
//! records stacked on one time axis as papers show them.

use crate::output::io::write_atomic;
use sph_plot::{stacked_svg, Series};
use std::path::Path;

/// `gauges.csv`: the header `t,WG1,...,WGn` on the first line (so that `pandas.read_csv`
/// reads it as it is), then one row per sample: t \[s\] with 6 decimals and each gauge's
/// elevation \[m\] with 7 significant digits. What eta is measured against is not in the file
/// but beside it: `gauge_level` and `gauge_eta` in `summary.csv` / `summary.json`, and
/// `gauges.level` in `case.resolved.toml`.
pub fn gauges_csv(t: &[f64], eta: &[Vec<f64>]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = std::iter::once("t".to_string()).chain((1..=eta.len()).map(|k| format!("WG{k}")));
    w.write_record(header).expect("a CSV in memory");
    for (i, ti) in t.iter().enumerate() {
        let row =
            std::iter::once(format!("{ti:.6}")).chain(eta.iter().map(|e| format!("{:.6e}", e[i])));
        w.write_record(row).expect("a CSV in memory");
    }
    w.into_inner().expect("a CSV in memory")
}

/// Writes `gauges_stacked.svg` into `out`: one strip per gauge, top to bottom, on one time axis
/// and one elevation scale, whose axis names the `definition` of eta. `labels[k]` names gauge
/// `k`.
pub fn write_stacked(
    out: &Path,
    title: &str,
    definition: &str,
    labels: &[String],
    t: &[f64],
    eta: &[Vec<f64>],
) -> std::io::Result<()> {
    let rows: Vec<Series> = eta
        .iter()
        .zip(labels)
        .map(|(e, l)| Series {
            label: l.clone(),
            x: t.to_vec(),
            y: e.clone(),
            dashed: false,
            markers: false,
            color: Some("#1f3b73".into()),
        })
        .collect();
    let svg = stacked_svg(title, "t [s]", &format!("{definition} [m]"), &rows);
    write_atomic(&out.join("gauges_stacked.svg"), svg.as_bytes())
}
