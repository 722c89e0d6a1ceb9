//! `sph sweep`: a grid of overrides of a base case, run in parallel, one simulation per job.
//!
//! A sweep file (TOML):
//! ```text
//! base = "../still_water.toml"        # the base case, relative to the sweep file
//! set = ["run.t_end=0.5"]             # overrides applied to every point (optional)
//! [grid]                              # key = [values]: the points are the cartesian product
//! dx = [0.02, 0.015]
//! "shepard.period" = [0, 10]
//! ```
//! Grid keys are taken in alphabetical order, the last key varying fastest; values in the order
//! listed. Point k runs into `DIR/points/<k>/` (its summary, gauges, ...), and `DIR/sweep.csv`
//! has one row per point in grid order whatever the job count: `point`, the grid keys,
//! `status`, `particles`, `steps`, `wall_s`, `particle_steps_per_s`, then the case's metrics
//! (every summary key after `wall_reflections`). Every column but `wall_s` and
//! `particle_steps_per_s` is identical for any `--jobs`, because each run is bit-reproducible.
//!
//! `--shard I/N` (1 <= I <= N) runs the points with `k % N == I - 1` and writes
//! `sweep.shard-I-of-N.csv`, so a grid can be spread over a Slurm job array or GNU parallel;
//! `sph sweep merge DIR` joins the shards into `sweep.csv`. A point whose folder already holds
//! a `summary.csv` with `status,ok` is not run again, so an interrupted sweep resumes.
//!
//! When the points record gauges (the fault-rupture scene), `sweep.csv` ends with the column
//! `gauge_rms_vs_finest` \[m\]: for each successful point, the RMS over all gauges and the common
//! sample times of `eta - eta_finest` ([`crate::metrics::gauge_rms_difference`]), where the
//! finest run is the successful point with the smallest `dx` in the whole sweep (the lowest
//! point index among equal spacings, i.e. the first in grid order). One reference for every
//! point, so points that differ in other keys (integrator, walls, backend) are measured against
//! the same run and can share one accuracy-against-time plot. It is computed from the points'
//! folders (`summary.csv` for dx, `gauges.csv`) after all points have finished, so it does not
//! depend on `--jobs`; a shard's table leaves it out (it sees only its own points) and
//! `sph sweep merge` adds it, from `DIR/points/`, once the shards are joined.

use crate::case::{load_case, read_text, toml_syntax_error, InputError};
use crate::io::write_atomic;
use crate::run::{run_case, RunError, RunOptions};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// A parsed sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file (for messages).
    pub source: String,
    /// The base case file.
    pub base: PathBuf,
    /// Overrides for every point.
    pub set: Vec<String>,
    /// Grid keys and their values (as `--set` strings), keys in alphabetical order.
    pub grid: Vec<(String, Vec<String>)>,
}

fn err(file: &str, key: &str, m: impl Into<String>) -> InputError {
    InputError {
        file: file.into(),
        key: key.into(),
        message: m.into(),
    }
}

/// Reads a sweep file.
pub fn load(path: &Path) -> Result<Sweep, InputError> {
    let name = path.display().to_string();
    let text = read_text(path).map_err(|m| err(&name, "", m))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| toml_syntax_error(&name, &text, &e))?;
    let mut base = None;
    let mut set = Vec::new();
    let mut grid = Vec::new();
    for (k, v) in &table {
        match (k.as_str(), v) {
            ("base", toml::Value::String(s)) => {
                base = Some(path.parent().unwrap_or(Path::new(".")).join(s))
            }
            ("set", toml::Value::Array(a)) => {
                for x in a {
                    match x {
                        toml::Value::String(s) => set.push(s.clone()),
                        _ => return Err(err(&name, "set", "expected strings KEY=VALUE")),
                    }
                }
            }
            ("grid", toml::Value::Table(g)) => {
                for (key, vals) in g {
                    let toml::Value::Array(a) = vals else {
                        return Err(err(
                            &name,
                            &format!("grid.{key}"),
                            "expected an array of values",
                        ));
                    };
                    if a.is_empty() {
                        return Err(err(
                            &name,
                            &format!("grid.{key}"),
                            "expected at least one value",
                        ));
                    }
                    let vals = a
                        .iter()
                        .map(|x| match x {
                            toml::Value::String(s) => format!("\"{s}\""),
                            other => other.to_string(),
                        })
                        .collect();
                    grid.push((key.clone(), vals));
                }
            }
            ("base", _) => return Err(err(&name, "base", "expected a file name")),
            ("set", _) => return Err(err(&name, "set", "expected an array of KEY=VALUE strings")),
            ("grid", _) => return Err(err(&name, "grid", "expected a table of key = [values]")),
            (other, _) => return Err(err(&name, other, "unknown key: expected base, set or grid")),
        }
    }
    let base = base.ok_or_else(|| err(&name, "base", "missing: the base case file"))?;
    grid.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(Sweep {
        source: name,
        base,
        set,
        grid,
    })
}

impl Sweep {
    /// The error of point `k` (grid values `p`), every point being refused: charged to the
    /// sweep file's `grid.KEY` or `set` when the refused key is one the sweep sets, else left
    /// as it is (the base case is at fault).
    fn blame(&self, k: usize, p: &[String], e: InputError) -> InputError {
        let hit = |key: &str| {
            e.key == key
                || e.key.starts_with(&format!("{key}["))
                || e.key.starts_with(&format!("{key}."))
        };
        fn set_key(s: &str) -> &str {
            s.split_once('=').map_or(s, |(a, _)| a).trim()
        }
        let (key, point) = match self.grid.iter().zip(p).find(|((gk, _), _)| hit(gk)) {
            Some(((gk, _), v)) => (format!("grid.{gk}"), format!("point {k} ({gk} = {v})")),
            None if self.set.iter().any(|s| hit(set_key(s))) => {
                ("set".into(), format!("point {k}"))
            }
            None => return e,
        };
        InputError {
            file: self.source.clone(),
            key,
            message: format!("every point is refused; {point}: {e}"),
        }
    }

    /// The points: for each, the grid values (as `--set` strings) in key order.
    pub fn points(&self) -> Vec<Vec<String>> {
        let mut pts: Vec<Vec<String>> = vec![Vec::new()];
        for (_, vals) in &self.grid {
            pts = pts
                .into_iter()
                .flat_map(|p| {
                    vals.iter().map(move |v| {
                        let mut q = p.clone();
                        q.push(v.clone());
                        q
                    })
                })
                .collect();
        }
        pts
    }
}

const COMMON: [&str; 5] = [
    "status",
    "particles",
    "steps",
    "wall_s",
    "particle_steps_per_s",
];

/// Runs the sweep (or one shard of it) into `out` with `jobs` simulations at a time.
pub fn run(
    sweep: &Sweep,
    out: &Path,
    jobs: usize,
    shard: Option<(usize, usize)>,
) -> Result<PathBuf, RunError> {
    let points = sweep.points();
    // Validate every point before running any. A point the solver refuses (e.g. the fixed-point
    // backend at a spacing it cannot hold) gets a `refused: ...` row; if every point is refused
    // the sweep itself is bad input (exit 2, nothing run).
    let mut cases = Vec::new();
    let mut refused: Vec<(usize, Vec<(String, String)>)> = Vec::new();
    let mut first_err: Option<(usize, InputError)> = None;
    for (k, p) in points.iter().enumerate() {
        if let Some((i, n)) = shard {
            if k % n != i - 1 {
                continue;
            }
        }
        let mut set = sweep.set.clone();
        for ((key, _), v) in sweep.grid.iter().zip(p) {
            set.push(format!("{key}={v}"));
        }
        let checked = load_case(&sweep.base, &set).and_then(|c| {
            let cfg = c.scene_config()?;
            crate::run::validate(&c, &cfg)?;
            Ok(c)
        });
        match checked {
            Ok(case) => cases.push((k, case)),
            Err(e) => {
                refused.push((
                    k,
                    vec![("status".into(), format!("refused: {e}").replace(',', ";"))],
                ));
                first_err.get_or_insert((k, e));
            }
        }
    }
    if cases.is_empty() {
        if let Some((k, e)) = first_err {
            return Err(sweep.blame(k, &points[k], e).into());
        }
    }
    std::fs::create_dir_all(out.join("points"))
        .map_err(|e| RunError::Io(format!("{}: {e}", out.display())))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| RunError::Io(e.to_string()))?;
    let results: Vec<(usize, Vec<(String, String)>)> = pool.install(|| {
        cases
            .par_iter()
            .map(|(k, case)| {
                let dir = out.join("points").join(format!("{k:04}"));
                if let Some(done) = read_summary(&dir) {
                    if done.iter().any(|(a, b)| a == "status" && b == "ok") {
                        return (*k, done);
                    }
                }
                let opts = RunOptions {
                    out: dir,
                    threads: 1,
                    quiet: true,
                    force: true,
                    write_files: true,
                    checkpoint_every: None,
                    resume: None,
                };
                match run_case(case, &opts) {
                    Ok(o) => (*k, o.summary),
                    Err(e) => (
                        *k,
                        vec![("status".into(), format!("failed: {e}").replace(',', ";"))],
                    ),
                }
            })
            .collect()
    });
    let mut results = results;
    results.extend(refused);
    results.sort_by_key(|r| r.0);
    let name = match shard {
        Some((i, n)) => format!("sweep.shard-{i}-of-{n}.csv"),
        None => "sweep.csv".to_string(),
    };
    let path = out.join(name);
    let mut text = render(sweep, &points, &results);
    if shard.is_none() {
        text = with_gauge_rms_vs_finest(out, &text);
    }
    write_atomic(&path, text.as_bytes())
        .map_err(|e| RunError::Io(format!("{}: {e}", path.display())))?;
    Ok(path)
}

fn read_summary(dir: &Path) -> Option<Vec<(String, String)>> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).ok()?;
    Some(
        text.lines()
            .skip(1)
            .filter_map(|l| {
                l.split_once(',')
                    .map(|(a, b)| (a.to_string(), b.to_string()))
            })
            .collect(),
    )
}

fn render(
    sweep: &Sweep,
    points: &[Vec<String>],
    results: &[(usize, Vec<(String, String)>)],
) -> String {
    // Metric columns: every key after `wall_reflections`, in order of first appearance.
    let mut metrics: Vec<String> = Vec::new();
    for (_, s) in results {
        let after = s
            .iter()
            .position(|(k, _)| k == "wall_reflections")
            .map(|i| i + 1)
            .unwrap_or(s.len());
        for (k, _) in &s[after..] {
            if !metrics.contains(k) {
                metrics.push(k.clone());
            }
        }
    }
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(sweep.grid.iter().map(|(k, _)| k.clone()));
    header.extend(COMMON.iter().map(|s| s.to_string()));
    header.extend(metrics.iter().cloned());
    let mut text = header.join(",") + "\n";
    let mut rows: Vec<&(usize, Vec<(String, String)>)> = results.iter().collect();
    rows.sort_by_key(|r| r.0);
    for (k, s) in rows {
        let get = |key: &str| {
            s.iter()
                .find(|(a, _)| a == key)
                .map(|(_, b)| b.clone())
                .unwrap_or_default()
        };
        let mut row = vec![k.to_string()];
        row.extend(
            points[*k]
                .iter()
                .map(|v| v.replace(',', ";").replace('"', "")),
        );
        row.extend(COMMON.iter().map(|c| get(c)));
        row.extend(metrics.iter().map(|m| get(m)));
        text.push_str(&row.join(","));
        text.push('\n');
    }
    text
}

/// Joins `sweep.shard-*-of-*.csv` in `dir` into `sweep.csv` (rows by point index).
pub fn merge(dir: &Path) -> Result<PathBuf, InputError> {
    let name = dir.display().to_string();
    let mut shards: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| err(&name, "", format!("cannot read: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("sweep.shard-") && n.ends_with(".csv"))
        })
        .collect();
    shards.sort();
    if shards.is_empty() {
        return Err(err(&name, "", "no sweep.shard-*.csv files to merge"));
    }
    let mut header: Option<String> = None;
    let mut rows: Vec<(usize, String)> = Vec::new();
    for s in &shards {
        let text = std::fs::read_to_string(s)
            .map_err(|e| err(&s.display().to_string(), "", e.to_string()))?;
        let mut lines = text.lines();
        let h = lines.next().unwrap_or_default().to_string();
        match &header {
            None => header = Some(h),
            Some(h0) if *h0 != h => {
                return Err(err(
                    &s.display().to_string(),
                    "line 1",
                    "header differs from the other shards (shards of different sweeps?)",
                ))
            }
            _ => {}
        }
        for (i, l) in lines.enumerate() {
            let k: usize = l
                .split(',')
                .next()
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| {
                    err(
                        &s.display().to_string(),
                        &format!("line {}", i + 2),
                        "expected a point index",
                    )
                })?;
            rows.push((k, l.to_string()));
        }
    }
    rows.sort_by_key(|r| r.0);
    let mut text = header.unwrap_or_default() + "\n";
    for (_, l) in rows {
        text.push_str(&l);
        text.push('\n');
    }
    let text = with_gauge_rms_vs_finest(dir, &text);
    let path = dir.join("sweep.csv");
    write_atomic(&path, text.as_bytes()).map_err(|e| err(&name, "", e.to_string()))?;
    Ok(path)
}

/// The name of the column added by [`with_gauge_rms_vs_finest`].
pub const GAUGE_RMS_VS_FINEST: &str = "gauge_rms_vs_finest";

/// A point's gauge record: times and one eta series per gauge, from `gauges.csv`.
type GaugeRecord = (Vec<f64>, Vec<Vec<f64>>);

fn read_gauges(dir: &Path) -> Option<GaugeRecord> {
    let text = std::fs::read_to_string(dir.join("gauges.csv")).ok()?;
    let mut lines = text.lines();
    let gauges = lines.next()?.split(',').count().checked_sub(1)?;
    if gauges == 0 {
        return None;
    }
    let (mut t, mut eta) = (Vec::new(), vec![Vec::new(); gauges]);
    for l in lines {
        let v: Vec<f64> = l
            .split(',')
            .map(|c| c.parse().unwrap_or(f64::NAN))
            .collect();
        if v.len() != gauges + 1 {
            return None;
        }
        t.push(v[0]);
        for (e, &x) in eta.iter_mut().zip(&v[1..]) {
            e.push(x);
        }
    }
    Some((t, eta))
}

/// Appends (or recomputes) the `gauge_rms_vs_finest` column of a sweep table (see the module
/// docs) from the point folders under `dir`. The table is returned unchanged when no
/// successful point has a gauge record.
pub fn with_gauge_rms_vs_finest(dir: &Path, text: &str) -> String {
    let mut lines = text.lines();
    let Some(header) = lines.next() else {
        return text.to_string();
    };
    let mut cols: Vec<&str> = header.split(',').collect();
    let existing = cols.iter().position(|c| *c == GAUGE_RMS_VS_FINEST);
    let Some(status) = cols.iter().position(|c| *c == "status") else {
        return text.to_string();
    };
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // (row, dx, gauge record) of every successful point with gauges.
    let mut runs: Vec<(usize, f64, GaugeRecord)> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        if r.get(status) != Some(&"ok") {
            continue;
        }
        let Some(k) = r.first().and_then(|k| k.parse::<usize>().ok()) else {
            continue;
        };
        let folder = dir.join("points").join(format!("{k:04}"));
        let dx = read_summary(&folder).and_then(|s| {
            s.iter()
                .find(|(a, _)| a == "dx")
                .and_then(|(_, v)| v.parse::<f64>().ok())
        });
        if let (Some(dx), Some(g)) = (dx, read_gauges(&folder)) {
            runs.push((i, dx, g));
        }
    }
    // The finest: smallest dx, then the first row (rows are in point order).
    let Some(finest) = runs
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    else {
        return text.to_string();
    };
    let (t_ref, eta_ref) = &finest.2;
    let mut value = vec![String::new(); rows.len()];
    for (i, _, (t, eta)) in &runs {
        if let Some(v) = crate::metrics::gauge_rms_difference(t, eta, t_ref, eta_ref) {
            value[*i] = format!("{v:.6e}");
        }
    }
    let col = match existing {
        Some(c) => c,
        None => {
            cols.push(GAUGE_RMS_VS_FINEST);
            cols.len() - 1
        }
    };
    let mut out = cols.join(",") + "\n";
    for (i, r) in rows.iter().enumerate() {
        let mut r: Vec<&str> = r.clone();
        while r.len() <= col {
            r.push("");
        }
        r[col] = &value[i];
        out.push_str(&r.join(","));
        out.push('\n');
    }
    out
}
