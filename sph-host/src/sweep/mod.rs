//! `sph sweep`: a grid of overrides of a base case, run in parallel, one simulation per job;
//! shards of it spread over a job scheduler, and their merge. The user's guide, with the file
//! format, the schedulers' recipes and the guarantees, is `docs/reference/sweeps.md`.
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
//! has one row per point in grid order whatever the job count: `point`, the grid keys (a
//! string value as its text), `status`, `particles`, `steps`, `wall_s`, `particle_steps_per_s`,
//! `made_by` ([`crate::case::resolved::made_by`]: version, commit, numerics), then the case's metrics
//! (every summary key after `wall_reflections`). Every column but `wall_s` and
//! `particle_steps_per_s` is identical for any `--jobs`, because each run is bit-reproducible.
//!
//! **Fingerprints.** Each point's resolved case has a fingerprint: the SHA-256 of the run
//! fingerprint that checkpoints carry ([`crate::run::fingerprint`]: the case name, the precision
//! and every physical setting) together with what a point's results also depend on (the scene
//! kind, the end time, the step limit, the snapshot times). A finished point records it in
//! `points/<k>/sweep-point.toml` with the SHA-256 of its `summary.csv`; a rerun reuses the
//! point only when both still match, and runs it again (saying so on stderr) when the folder
//! holds a run of other settings, or one made by another binary (the record's `made_by` and the
//! `[provenance]` of the point's resolved case must name this one's version, commit and
//! numerics version). The record is removed before a point runs and written after
//! its summary, so a sweep killed at any moment never leaves a summary that passes for another
//! point's. The sweep's fingerprint is the SHA-256 of its grid (keys and values) and of every
//! point's fingerprint, so two sweeps with the same keys but other values or another base differ.
//!
//! **Shards.** `--shard I/N` (1 <= I <= N) runs the points with `k % N == I - 1` and writes
//! `sweep.shard-I-of-N.csv`, then `sweep.shard-I-of-N.manifest.toml` ([`Manifest`]: the
//! sweep's fingerprint, N, I, the grid, the points it owns with their fingerprints and statuses,
//! the table's SHA-256; relative paths only, so shards copied back from other machines merge).
//! [`parse_shard`] also reads the schedulers' own variables (`slurm`, `k8s/N`).
//! `sph sweep merge DIR` ([`merge`]) joins the shards into `sweep.csv` and refuses (exit 2,
//! naming the points and shards) shards of different sweeps, of different N, points owned twice
//! and points missing; with `--partial` it accepts missing points, gives them the status
//! `missing` and says so on stderr.
//!
//! **Exit status.** [`run`] and [`merge`] return a [`Tally`]; `sph sweep` prints it on one line
//! and exits 4 when any point failed or was refused (unless `--keep-going`).
//!
//! **Locks and signals.** A sweep holds its folder's lock for its whole run (shards of one
//! sweep share it, each holding its own `sweep.shard-I-of-N.lock`; a merge holds it alone): a
//! second sweep is refused at once. After a signal caught by [`crate::run::catch_signals`] the
//! points in progress checkpoint, no point starts, the table is written with their status
//! `interrupted: ...` (a shard writes no manifest) and [`Report::interrupted_by`] is set; a
//! rerun resumes those points from their checkpoints. Shards record their `made_by` and
//! numerics version in their manifests, and [`merge_with`] refuses shards of different
//! numerics versions unless asked to mix them.
//!
//! When the points record gauges (the fault-rupture scene), `sweep.csv` ends with the column
//! `gauge_rms_vs_finest` \[m\]: for each successful point, the RMS over all gauges and the common
//! sample times of `eta - eta_finest` ([`crate::analysis::metrics::gauge_rms_difference`]), where the
//! finest run is the successful point with the smallest `dx` in the whole sweep (the lowest
//! point index among equal spacings, i.e. the first in grid order). One reference for every
//! point, so points that differ in other keys (integrator, walls, backend) are measured against
//! the same run and can share one accuracy-against-time plot. It is computed from the points'
//! folders (`summary.csv` for dx, `gauges.csv`) after all points have finished, so it does not
//! depend on `--jobs`; a shard's table leaves it out (it sees only its own points) and
//! `sph sweep merge` adds it, from `DIR/points/`, once the shards are joined.

use crate::case::{load_case, read_text, toml_syntax_error, Case};

use crate::error::InputError;
use crate::error::{IoContext as _, RunError};
use crate::output::io::write_atomic;
use crate::run::{point_fingerprint, run_case, sha256_hex, RunOptions};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::io::Write as _;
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

/// A line on stderr that is dropped, not a panic, when stderr is closed.
fn note(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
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

/// The points of a grid: for each, the grid values (as `--set` strings) in key order, the
/// last key varying fastest.
fn grid_points(grid: &[(String, Vec<String>)]) -> Vec<Vec<String>> {
    let mut pts: Vec<Vec<String>> = vec![Vec::new()];
    for (_, vals) in grid {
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
        grid_points(&self.grid)
    }

    /// The overrides of point `p`: the sweep's `set`, then the grid values.
    fn overrides(&self, p: &[String]) -> Vec<String> {
        let mut set = self.set.clone();
        for ((key, _), v) in self.grid.iter().zip(p) {
            set.push(format!("{key}={v}"));
        }
        set
    }
}

/// Which points one process of a sharded sweep runs: those with `k % count == index - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I, from 1 to `count`.
    pub index: usize,
    /// N, the number of shards.
    pub count: usize,
}

impl Shard {
    /// Whether point `k` belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    fn stem(&self) -> String {
        format!("sweep.shard-{}-of-{}", self.index, self.count)
    }

    /// The shard's table, `sweep.shard-I-of-N.csv`.
    pub fn table_name(&self) -> String {
        format!("{}.csv", self.stem())
    }

    /// The shard's manifest, `sweep.shard-I-of-N.manifest.toml`.
    pub fn manifest_name(&self) -> String {
        format!("{}.manifest.toml", self.stem())
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Parses `--shard`: `I/N` (1 <= I <= N); `slurm`, from a Slurm job array's
/// `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_MIN`, `SLURM_ARRAY_TASK_COUNT` (and
/// `SLURM_ARRAY_TASK_MAX`, `SLURM_ARRAY_TASK_STEP` when set), so `--array=0-3`, `--array=1-4`
/// and `--array=0-6:2` all give shards 1/4 to 4/4; `k8s/N`, from a Kubernetes Indexed Job's
/// `JOB_COMPLETION_INDEX` (0 to N-1) and the Job's `completions` N. `env` reads a variable
/// (`std::env::var` in the `sph` command, a table in the tests).
pub fn parse_shard(spec: &str, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, InputError> {
    let bad = |m: String| err("command line", "--shard", m);
    let number = |s: &str, what: &str| -> Result<usize, InputError> {
        s.trim().parse::<usize>().map_err(|_| {
            bad(format!(
                "expected {what} to be a whole number >= 0, got `{s}`"
            ))
        })
    };
    let var = |name: &str, why: &str| -> Result<usize, InputError> {
        let v = env(name).ok_or_else(|| bad(format!("{name} is not set: {why}")))?;
        number(&v, name)
    };
    let spec = spec.trim();
    if spec == "slurm" {
        let why = "--shard slurm runs inside a Slurm job array (sbatch --array=...)";
        let id = var("SLURM_ARRAY_TASK_ID", why)?;
        let min = var("SLURM_ARRAY_TASK_MIN", why)?;
        let count = var("SLURM_ARRAY_TASK_COUNT", why)?;
        let step = match env("SLURM_ARRAY_TASK_STEP") {
            Some(s) => number(&s, "SLURM_ARRAY_TASK_STEP")?.max(1),
            None => 1,
        };
        let max = match env("SLURM_ARRAY_TASK_MAX") {
            Some(s) => Some(number(&s, "SLURM_ARRAY_TASK_MAX")?),
            None => None,
        };
        let range = |m: &str| {
            bad(format!(
                "{m}: the array must be one range such as --array=0-3, --array=1-4 or \
                 --array=0-6:2 (SLURM_ARRAY_TASK_ID={id}, _MIN={min}, _MAX={}, _COUNT={count}, \
                 _STEP={step})",
                max.map_or("unset".into(), |m| m.to_string())
            ))
        };
        if count == 0 || id < min || (id - min) % step != 0 || (id - min) / step >= count {
            return Err(range("the task is not in the array"));
        }
        if max.is_some_and(|m| m < min || m - min != (count - 1) * step) {
            return Err(range("the array has gaps"));
        }
        return Ok(Shard {
            index: (id - min) / step + 1,
            count,
        });
    }
    if let Some(n) = spec.strip_prefix("k8s/") {
        let count = number(n, "N in k8s/N")?;
        if count == 0 {
            return Err(bad("expected N >= 1 in k8s/N".into()));
        }
        let why = "--shard k8s/N runs in a Kubernetes Indexed Job (completionMode: Indexed)";
        let i = var("JOB_COMPLETION_INDEX", why)?;
        if i >= count {
            return Err(bad(format!(
                "JOB_COMPLETION_INDEX = {i} is not below N = {count}: N must be the Job's \
                 completions"
            )));
        }
        return Ok(Shard {
            index: i + 1,
            count,
        });
    }
    let form = || {
        bad(format!(
            "expected I/N with 1 <= I <= N, `slurm` or `k8s/N`, got `{spec}`"
        ))
    };
    let (i, n) = spec.split_once('/').ok_or_else(form)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| form())?,
        n.trim().parse().map_err(|_| form())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(form());
    }
    Ok(Shard { index: i, count: n })
}

/// How the points of a sweep, a shard or a merge ended.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Tally {
    /// Points in the table.
    pub points: usize,
    /// Points with status `ok`.
    pub ok: usize,
    /// Points whose run failed (numerically, or could not write).
    pub failed: usize,
    /// Points whose case the solver refused.
    pub refused: usize,
    /// Points missing from a `--partial` merge.
    pub missing: usize,
    /// Points run now (a sweep or shard; 0 for a merge).
    pub ran: usize,
    /// Points found done by an earlier run with the same fingerprint (not run again).
    pub reused: usize,
    /// Points stopped by a signal (their checkpoints resume on the next run) or not started.
    pub interrupted: usize,
}

impl Tally {
    fn count(&mut self, status: &str) {
        self.points += 1;
        match status_word(status) {
            "ok" => self.ok += 1,
            "refused" => self.refused += 1,
            "missing" => self.missing += 1,
            "interrupted" => self.interrupted += 1,
            _ => self.failed += 1,
        }
    }

    /// Whether every point that was run or merged succeeded (missing points of a `--partial`
    /// merge do not count against it).
    pub fn succeeded(&self) -> bool {
        self.failed == 0 && self.refused == 0
    }
}

impl fmt::Display for Tally {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = if self.points == 1 { "" } else { "s" };
        write!(
            f,
            "{} point{s}: {} ok, {} failed, {} refused",
            self.points, self.ok, self.failed, self.refused
        )?;
        if self.missing > 0 {
            write!(f, ", {} missing", self.missing)?;
        }
        if self.interrupted > 0 {
            write!(f, ", {} interrupted", self.interrupted)?;
        }
        if self.ran + self.reused > 0 {
            write!(f, " ({} run now, {} already done)", self.ran, self.reused)?;
        }
        Ok(())
    }
}

/// The first word of a table status (`ok`, `failed: ...`, `refused: ...`, `missing`).
fn status_word(status: &str) -> &str {
    status.split(':').next().unwrap_or("").trim()
}

/// What a sweep, a shard or a merge produced.
#[derive(Debug, Clone)]
pub struct Report {
    /// The table written (`sweep.csv` or the shard's table).
    pub table: PathBuf,
    /// How the points ended.
    pub tally: Tally,
    /// The signal that stopped the sweep (its table is partial), if any.
    pub interrupted_by: Option<i32>,
}

/// One point in a shard's manifest.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
pub struct ManifestPoint {
    /// The point index k.
    pub index: usize,
    /// Its folder relative to the sweep's folder (`points/0003`); empty for a refused point.
    pub folder: String,
    /// [`point_fingerprint`] (or, for a point whose case did not resolve, a hash of its
    /// overrides).
    pub fingerprint: String,
    /// `ok`, `failed` or `refused` (the table has the message).
    pub status: String,
}

fn unknown_maker() -> String {
    "unknown (an sph that did not record it)".into()
}

/// One grid key of a manifest, with its values as `--set` strings.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
pub struct ManifestKey {
    /// The key.
    pub key: String,
    /// Its values.
    pub values: Vec<String>,
}

/// `sweep.shard-I-of-N.manifest.toml`: what one shard ran, written after its table. Paths are
/// relative to the sweep's folder.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
pub struct Manifest {
    /// The manifest format, 1.
    pub format: u32,
    /// The sweep's fingerprint (module docs).
    pub sweep_fingerprint: String,
    /// N.
    pub shards: usize,
    /// I.
    pub shard: usize,
    /// Points in the whole sweep.
    pub points_total: usize,
    /// The shard's table, relative (`sweep.shard-I-of-N.csv`).
    pub table: String,
    /// SHA-256 of the table.
    pub table_sha256: String,
    /// The sweep's grid, keys in table order.
    pub grid: Vec<ManifestKey>,
    /// What made the shard's points ([`crate::case::resolved::made_by`]).
    #[serde(default = "unknown_maker")]
    pub made_by: String,
    /// The kernel's numerics version of the binary that ran the shard (`None` in manifests of
    /// an sph that did not record it).
    #[serde(default)]
    pub numerics: Option<u32>,
    /// The points the shard owns, in order.
    pub point: Vec<ManifestPoint>,
}

const MANIFEST_FORMAT: u32 = 1;

/// The record a finished point leaves in its folder (module docs).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
struct PointRecord {
    fingerprint: String,
    summary_sha256: String,
    /// What made the point ([`crate::case::resolved::made_by`]).
    #[serde(default = "unknown_maker")]
    made_by: String,
}

/// The file name of the record a finished point leaves in its folder: its fingerprint and the
/// SHA-256 of its `summary.csv` (see the module docs).
pub const POINT_RECORD: &str = "sweep-point.toml";

fn point_folder(k: usize) -> String {
    format!("points/{k:04}")
}

/// What a point's folder holds, against the fingerprint it should have.
enum Found {
    /// A finished run of these settings: its summary.
    Done(Vec<(String, String)>),
    /// A summary that no matching record vouches for: why.
    Stale(String),
    /// Nothing finished.
    Nothing,
}

/// What made the run in `dir` by its `case.resolved.toml`'s `[provenance]` (version, commit,
/// numerics), in the form of [`crate::case::resolved::made_by`]; `None` without the file.
fn provenance(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join(crate::case::resolved::FILE)).ok()?;
    let t: toml::Table = text.parse().ok()?;
    let p = t.get("provenance")?.as_table()?;
    let get = |k: &str| {
        p.get(k)
            .map(|v| v.as_str().map_or(v.to_string(), str::to_string))
    };
    Some(format!(
        "sph {} (commit {}, numerics {})",
        get("version").unwrap_or("?".into()),
        get("commit").unwrap_or("?".into()),
        get("numerics").unwrap_or("?".into())
    ))
}

/// What `dir` holds. With `maker` (a sweep's own binary), a point counts as done only if it
/// was made by that binary, by its record and by its resolved case's provenance.
fn found(dir: &Path, fingerprint: &str, maker: Option<&str>) -> Found {
    let summary = std::fs::read(dir.join("summary.csv")).ok();
    let record = std::fs::read_to_string(dir.join(POINT_RECORD))
        .ok()
        .and_then(|t| toml::from_str::<PointRecord>(&t).ok());
    let stale = |m: &str| Found::Stale(m.to_string());
    match (summary, record) {
        (None, _) => Found::Nothing,
        (Some(_), None) => stale(
            "holds a summary without a sweep record (an interrupted run, or one of an older sph)",
        ),
        (Some(_), Some(r)) if r.fingerprint != fingerprint => {
            stale("holds a run of other settings")
        }
        (Some(s), Some(r)) if r.summary_sha256 != sha256_hex(&s) => {
            stale("holds a summary changed since its run")
        }
        (Some(_), Some(r)) if maker.is_some_and(|m| r.made_by != m) => Found::Stale(format!(
            "was made by {}, not by this {}",
            r.made_by,
            maker.unwrap_or_default()
        )),
        (Some(_), Some(_)) if maker.is_some_and(|m| provenance(dir).is_some_and(|p| p != m)) => {
            Found::Stale(format!(
                "was made by {} (its {}), not by this {}",
                provenance(dir).unwrap_or_default(),
                crate::case::resolved::FILE,
                maker.unwrap_or_default()
            ))
        }
        (Some(s), Some(_)) => match parse_summary(&String::from_utf8_lossy(&s)) {
            Some(v) if v.iter().any(|(a, b)| a == "status" && b == "ok") => Found::Done(v),
            _ => stale("holds a run that did not end ok"),
        },
    }
}

fn remove_if_there(path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// Runs point `k` into `dir` unless it is done; returns its summary (or status) and whether it
/// ran.
fn run_point(
    k: usize,
    case: &Case,
    fingerprint: &str,
    out: &Path,
) -> (Vec<(String, String)>, bool) {
    let dir = out.join(point_folder(k));
    let failed = |m: String| {
        // Messages name files under the sweep's folder relative to it, so that a table does
        // not depend on where the sweep ran.
        let prefix = format!("{}/", out.components().as_path().display());
        let m = m.replace(&prefix, "");
        vec![("status".to_string(), format!("failed: {m}"))]
    };
    let maker = crate::case::resolved::made_by();
    if crate::run::signal_caught().is_some() {
        let status = "interrupted: not started (the sweep was stopped by a signal)";
        return (vec![("status".into(), status.into())], true);
    }
    let interrupted = crate::output::folder::interrupted_checkpoint(&dir);
    match found(&dir, fingerprint, Some(&maker)) {
        Found::Done(summary) => return (summary, false),
        Found::Stale(_) | Found::Nothing if interrupted.is_some() => {}
        Found::Stale(why) => note(&format!(
            "note: point {k} ({}) {why}: running it again",
            point_folder(k)
        )),
        Found::Nothing => {}
    }
    let record = dir.join(POINT_RECORD);
    if let Err(e) = remove_if_there(&record) {
        return (failed(format!("{}: {e}", record.display())), true);
    }
    let opts = RunOptions {
        force: true,
        ..RunOptions::quiet(dir.clone())
    };
    // A point a signal stopped resumes its checkpoint (if that checkpoint cannot continue it,
    // the point runs again from the start).
    let resumed = interrupted.and_then(|ck| {
        let o = RunOptions {
            resume: Some(ck),
            ..opts.clone()
        };
        match run_case(case, &o) {
            Err(RunError::Input(_)) => None,
            r => Some(r),
        }
    });
    let summary = match resumed.unwrap_or_else(|| run_case(case, &opts)) {
        Ok(o) if o.interrupted_by.is_some() => {
            let status = format!(
                "interrupted: its checkpoint {}/checkpoint.bin resumes on the next run of the sweep",
                point_folder(k)
            );
            return (vec![("status".into(), status)], true);
        }
        Ok(o) => o.summary,
        Err(e) => return (failed(e.to_string()), true),
    };
    let written = std::fs::read(dir.join("summary.csv")).and_then(|bytes| {
        let r = PointRecord {
            fingerprint: fingerprint.to_string(),
            summary_sha256: sha256_hex(&bytes),
            made_by: maker.clone(),
        };
        let text = toml::to_string(&r).map_err(std::io::Error::other)?;
        write_atomic(&record, text.as_bytes())
    });
    match written {
        Ok(()) => (summary, true),
        Err(e) => (failed(format!("{}: {e}", record.display())), true),
    }
}

const COMMON: [&str; 6] = [
    "status",
    "particles",
    "steps",
    "wall_s",
    "particle_steps_per_s",
    "made_by",
];

/// A table row's cells after the grid values: the common columns, then the metrics, as
/// (column, value) in order; absent cells are left out.
type Cells = Vec<(String, String)>;

/// The cells of a run's summary: the common columns and every key after `wall_reflections`.
fn cells_of_summary(s: &[(String, String)]) -> Cells {
    let after = s
        .iter()
        .position(|(k, _)| k == "wall_reflections")
        .map(|i| i + 1)
        .unwrap_or(s.len());
    let mut c: Cells = COMMON
        .iter()
        .filter_map(|key| s.iter().find(|(a, _)| a == key).cloned())
        .collect();
    c.extend(s[after..].iter().cloned());
    c
}

/// Runs the sweep (or one shard of it) into `out` with `jobs` simulations at a time.
pub fn run(
    sweep: &Sweep,
    out: &Path,
    jobs: usize,
    shard: Option<Shard>,
) -> Result<Report, RunError> {
    let points = sweep.points();
    // Resolve every point, the shard's or not: the sweep's fingerprint covers them all, so
    // that every shard computes the same one.
    let resolved: Vec<Result<(Case, String), InputError>> = points
        .iter()
        .map(|p| {
            let case = load_case(&sweep.base, &sweep.overrides(p))?;
            let fp = point_fingerprint(&case)?;
            Ok((case, fp))
        })
        .collect();
    let (fingerprints, sweep_fingerprint) = sweep_fingerprint(sweep, &points, &resolved);
    // Validate every point before running any (the scene's checks, no allocation). A point
    // the solver refuses (e.g. the fixed-point backend at a spacing it cannot hold) gets a
    // `refused: ...` row; if every point of the sweep is refused, the sweep itself is bad
    // input (exit 2, nothing run), whichever shard this is.
    let (cases, refused, first_err, any_valid) = checked_points(resolved, shard);
    if !any_valid {
        if let Some((k, e)) = first_err {
            return Err(sweep.blame(k, &points[k], e).into());
        }
    }
    let _lock = lock_sweep(out, shard)?;
    std::fs::create_dir_all(out.join("points")).at(out)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| RunError::Io(e.to_string()))?;
    let ran: Vec<(usize, Cells, bool)> = pool.install(|| {
        cases
            .par_iter()
            .map(|(k, case, fp)| {
                let (mut summary, ran) = run_point(*k, case, fp, out);
                summary.push(("made_by".into(), crate::case::resolved::made_by()));
                (*k, cells_of_summary(&summary), ran)
            })
            .collect()
    });
    let mut tally = Tally::default();
    let mut results: Vec<(usize, Cells)> = Vec::new();
    for (k, cells, r) in ran {
        if r {
            tally.ran += 1;
        } else {
            tally.reused += 1;
        }
        results.push((k, cells));
    }
    results.extend(refused);
    results.sort_by_key(|r| r.0);
    for (_, c) in &results {
        tally.count(cell(c, "status"));
    }
    let keys: Vec<String> = sweep.grid.iter().map(|(k, _)| k.clone()).collect();
    let mut text = render(&keys, &points, &results);
    let path = match shard {
        Some(s) => out.join(s.table_name()),
        None => {
            text = with_gauge_rms_vs_finest(out, &text);
            out.join("sweep.csv")
        }
    };
    write_atomic(&path, text.as_bytes()).at(&path)?;
    let interrupted_by = crate::run::signal_caught();
    if let Some(sig) = interrupted_by {
        // No manifest: a merge sees an unfinished shard.
        note(&format!(
            "sweep interrupted by {}: the table {} is partial ({} points ok, {} interrupted or \
             not started); run the same command again to finish it (the interrupted points \
             resume from their checkpoints)",
            crate::run::signal_name(sig),
            path.display(),
            tally.ok,
            tally.interrupted
        ));
        return Ok(Report {
            table: path,
            tally,
            interrupted_by,
        });
    }
    if let Some(s) = shard {
        let manifest = Manifest {
            format: MANIFEST_FORMAT,
            sweep_fingerprint,
            shards: s.count,
            shard: s.index,
            points_total: points.len(),
            table: s.table_name(),
            table_sha256: sha256_hex(text.as_bytes()),
            grid: sweep
                .grid
                .iter()
                .map(|(key, values)| ManifestKey {
                    key: key.clone(),
                    values: values.clone(),
                })
                .collect(),
            made_by: crate::case::resolved::made_by(),
            numerics: Some(sph_kernel::NUMERICS),
            point: results
                .iter()
                .map(|(k, c)| {
                    let status = status_word(cell(c, "status")).to_string();
                    ManifestPoint {
                        index: *k,
                        folder: if status == "refused" {
                            String::new()
                        } else {
                            point_folder(*k)
                        },
                        fingerprint: fingerprints[*k].clone(),
                        status,
                    }
                })
                .collect(),
        };
        let body = toml::to_string(&manifest).map_err(|e| RunError::Io(e.to_string()))?;
        let text = format!(
            "# What `sph sweep --shard {s}` ran (docs/reference/sweeps.md); read by `sph sweep merge`.\n{body}"
        );
        let mpath = out.join(s.manifest_name());
        write_atomic(&mpath, text.as_bytes()).at(&mpath)?;
    }
    Ok(Report {
        table: path,
        tally,
        interrupted_by: None,
    })
}

/// Every point's fingerprint (a refused point's from its overrides and the key refused), and
/// the sweep's: its grid and those, the same in every shard.
fn sweep_fingerprint(
    sweep: &Sweep,
    points: &[Vec<String>],
    resolved: &[Result<(Case, String), InputError>],
) -> (Vec<String>, String) {
    let fingerprints: Vec<String> = points
        .iter()
        .zip(resolved)
        .map(|(p, r)| match r {
            Ok((_, fp)) => fp.clone(),
            // Not the message: it names the base file's path, which differs between machines.
            Err(e) => {
                sha256_hex(format!("refused;{};{}", sweep.overrides(p).join(";"), e.key).as_bytes())
            }
        })
        .collect();
    let mut text = String::new();
    for (k, v) in &sweep.grid {
        let _ = writeln!(text, "grid {k} = {}", v.join(" | "));
    }
    for f in &fingerprints {
        let _ = writeln!(text, "point {f}");
    }
    (fingerprints, sha256_hex(text.as_bytes()))
}

/// The points resolved, checked by the scene's checks (no allocation): this shard's cases
/// to run (index, case, fingerprint), its refused points' rows, the first refusal of any
/// point, and whether any point of the whole sweep is valid.
#[allow(clippy::type_complexity)]
fn checked_points(
    resolved: Vec<Result<(Case, String), InputError>>,
    shard: Option<Shard>,
) -> (
    Vec<(usize, Case, String)>,
    Vec<(usize, Cells)>,
    Option<(usize, InputError)>,
    bool,
) {
    let mut cases = Vec::new();
    let mut refused: Vec<(usize, Cells)> = Vec::new();
    let mut first_err: Option<(usize, InputError)> = None;
    let mut any_valid = false;
    for (k, r) in resolved.into_iter().enumerate() {
        let checked = r.and_then(|(c, fp)| {
            let cfg = c.scene_config()?;
            crate::run::validate(&c, &cfg)?;
            Ok((c, fp))
        });
        any_valid |= checked.is_ok();
        let owned = shard.is_none_or(|s| s.owns(k));
        match checked {
            Ok((case, fp)) if owned => cases.push((k, case, fp)),
            Err(e) if owned => {
                refused.push((k, vec![("status".into(), format!("refused: {e}"))]));
                first_err.get_or_insert((k, e));
            }
            Err(e) => {
                first_err.get_or_insert((k, e));
            }
            Ok(_) => {}
        }
    }
    (cases, refused, first_err, any_valid)
}

/// Locks a sweep's folder (made if missing): a whole sweep or a merge holds it alone; the
/// shards of a sweep share it, each holding its own `sweep.shard-I-of-N.lock` alone. A second
/// holder is refused at once (exit status 2).
fn lock_sweep(
    out: &Path,
    shard: Option<Shard>,
) -> Result<Vec<crate::output::io::FolderLock>, RunError> {
    let shown = out.display().to_string();
    std::fs::create_dir_all(out).at(out)?;
    let busy = |what: &str| -> RunError {
        err(
            &shown,
            "--out",
            format!("another sph {what} is writing into this folder: wait for it or choose another --out"),
        )
        .into()
    };
    let cannot = |e: std::io::Error| RunError::io(out, "cannot lock the folder", e);
    let mut locks = Vec::new();
    match shard {
        None => locks.push(
            crate::output::io::FolderLock::try_new(out)
                .map_err(cannot)?
                .ok_or_else(|| busy("sweep or merge"))?,
        ),
        Some(s) => {
            locks.push(
                crate::output::io::FolderLock::try_shared(out)
                    .map_err(cannot)?
                    .ok_or_else(|| busy("sweep or merge"))?,
            );
            let file = out.join(format!("{}.lock", s.stem()));
            locks.push(
                crate::output::io::FolderLock::try_file(&file)
                    .map_err(cannot)?
                    .ok_or_else(|| busy(&format!("sweep shard {s}")))?,
            );
        }
    }
    Ok(locks)
}

fn cell<'a>(c: &'a Cells, key: &str) -> &'a str {
    c.iter()
        .find(|(a, _)| a == key)
        .map_or("", |(_, b)| b.as_str())
}

/// The records of a CSV text, header included, as the `csv` crate reads them (quoted cells
/// with commas or quotes come back whole); `None` if a record is not valid CSV.
fn csv_rows(text: &str) -> Option<Vec<Vec<String>>> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes())
        .records()
        .map(|r| r.ok().map(|r| r.iter().map(str::to_string).collect()))
        .collect()
}

/// CSV text of `rows` through the `csv` crate (cells quoted where they need it).
fn csv_text<I, R>(rows: I) -> String
where
    I: IntoIterator<Item = R>,
    R: IntoIterator,
    R::Item: AsRef<[u8]>,
{
    let mut w = csv::WriterBuilder::new()
        .flexible(true)
        .from_writer(Vec::new());
    for r in rows {
        // Writing into memory cannot fail.
        let _ = w.write_record(r);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

fn parse_summary(text: &str) -> Option<Vec<(String, String)>> {
    let rows = csv_rows(text)?;
    let (header, rows) = rows.split_first()?;
    (header == &["key", "value"]).then(|| {
        rows.iter()
            .filter(|r| r.len() == 2)
            .map(|r| (r[0].clone(), r[1].clone()))
            .collect()
    })
}

fn read_summary(dir: &Path) -> Option<Vec<(String, String)>> {
    parse_summary(&std::fs::read_to_string(dir.join("summary.csv")).ok()?)
}

/// The table: `point`, the grid keys, the common columns, then the metric columns (every
/// other cell's column, in order of first appearance over the points in order).
fn render(keys: &[String], points: &[Vec<String>], results: &[(usize, Cells)]) -> String {
    let mut rows: Vec<&(usize, Cells)> = results.iter().collect();
    rows.sort_by_key(|r| r.0);
    let mut metrics: Vec<&str> = Vec::new();
    for (_, c) in &rows {
        for (k, _) in c {
            if !COMMON.contains(&k.as_str()) && !metrics.contains(&k.as_str()) {
                metrics.push(k);
            }
        }
    }
    let mut header: Vec<&str> = vec!["point"];
    header.extend(keys.iter().map(String::as_str));
    header.extend(COMMON);
    header.extend(metrics.iter().copied());
    let mut table: Vec<Vec<String>> = vec![header.iter().map(|h| h.to_string()).collect()];
    for (k, c) in rows {
        let mut row = vec![k.to_string()];
        // A string value as the text it holds (the table quotes it once, as CSV does).
        row.extend(points[*k].iter().map(|v| {
            v.strip_prefix('"')
                .and_then(|v| v.strip_suffix('"'))
                .unwrap_or(v)
                .to_string()
        }));
        row.extend(COMMON.iter().map(|h| cell(c, h).to_string()));
        row.extend(metrics.iter().map(|h| cell(c, h).to_string()));
        table.push(row);
    }
    csv_text(table)
}

/// Lists point indices for a message: all of them up to 20, else the first 20 and a count.
fn list(points: &[usize]) -> String {
    let mut s: Vec<String> = points.iter().take(20).map(|k| k.to_string()).collect();
    if points.len() > 20 {
        s.push(format!("... ({} in all)", points.len()));
    }
    s.join(", ")
}

/// The shard `I/N` a file name `sweep.shard-I-of-N<suffix>` names.
fn shard_of_name(name: &str, suffix: &str) -> Option<Shard> {
    let (i, n) = name
        .strip_prefix("sweep.shard-")?
        .strip_suffix(suffix)?
        .split_once("-of-")?;
    let (index, count) = (i.parse().ok()?, n.parse().ok()?);
    (index >= 1 && index <= count).then_some(Shard { index, count })
}

/// Joins the shards in `dir` (their manifests and tables, `sweep.shard-I-of-N.*`) into
/// `sweep.csv`, with rows by point index and the `gauge_rms_vs_finest` column when the points
/// have gauges. Refused, naming the shards and points, when the shards are of different
/// sweeps or of different N, when a point is owned twice, when a table or a point folder does
/// not match its manifest, and (unless `partial`) when a point is missing; a `partial` merge
/// gives missing points the status `missing` and says so on stderr.
pub fn merge(dir: &Path, partial: bool) -> Result<Report, InputError> {
    merge_with(dir, partial, false).map_err(|e| match e {
        RunError::Input(e) => e,
        e => err(&dir.display().to_string(), "merge", e.to_string()),
    })
}

/// [`merge`], under the folder's lock (refused while a shard or sweep writes there); shards
/// made by different numerics versions are refused unless `mixed_numerics`, which merges
/// them and says so on stderr.
pub fn merge_with(dir: &Path, partial: bool, mixed_numerics: bool) -> Result<Report, RunError> {
    if !dir.is_dir() {
        return Err(err(&dir.display().to_string(), "", "cannot read: not a folder").into());
    }
    let _lock = lock_sweep(dir, None)?;
    Ok(merge_locked(dir, partial, mixed_numerics)?)
}

fn merge_locked(dir: &Path, partial: bool, mixed_numerics: bool) -> Result<Report, InputError> {
    let name = dir.display().to_string();
    let fail = |m: String| err(&name, "merge", m);
    let entries: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| err(&name, "", format!("cannot read: {e}")))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    let manifests = read_manifests(dir, &entries)?;
    let with_manifest: Vec<Shard> = manifests.iter().map(|(s, _)| *s).collect();
    // Tables whose shard did not finish (a manifest is written last).
    let mut unfinished: Vec<Shard> = entries
        .iter()
        .filter_map(|f| shard_of_name(f, ".csv"))
        .filter(|s| !with_manifest.contains(s))
        .collect();
    unfinished.sort_by_key(|s| (s.count, s.index));
    if manifests.is_empty() {
        return Err(fail(no_manifests(&unfinished)));
    }
    let shards = ShardSet::of(&manifests);
    let mut problems = shards.problems(&manifests, mixed_numerics);
    let total = manifests[0].1.points_total;
    let owners = owners(&manifests, total);
    problems.extend(doubled(&owners));
    let missing: Vec<usize> = (0..total).filter(|&k| owners[k].is_empty()).collect();
    let missing_text = missing_text(&missing, &shards.counts, &with_manifest, &unfinished);
    if !missing.is_empty() && !partial {
        problems.push(format!(
            "{missing_text}; run the missing shards, or pass --partial for a table that marks \
             them `missing`"
        ));
    }
    if !problems.is_empty() {
        return Err(fail(problems.join("\n  ")));
    }
    let grid: Vec<(String, Vec<String>)> = manifests[0]
        .1
        .grid
        .iter()
        .map(|g| (g.key.clone(), g.values.clone()))
        .collect();
    let keys: Vec<String> = grid.iter().map(|(k, _)| k.clone()).collect();
    let mut results: Vec<(usize, Cells)> = Vec::new();
    for (s, m) in &manifests {
        results.extend(shard_rows(dir, *s, m, &keys)?);
        check_point_folders(dir, *s, m)?;
    }
    for &k in &missing {
        results.push((k, vec![("status".into(), "missing".into())]));
    }
    results.sort_by_key(|r| r.0);
    let mut tally = Tally::default();
    for (_, c) in &results {
        tally.count(cell(c, "status"));
    }
    let text = render(&keys, &grid_points(&grid), &results);
    let text = with_gauge_rms_vs_finest(dir, &text);
    let path = dir.join("sweep.csv");
    write_atomic(&path, text.as_bytes())
        .map_err(|e| err(&path.display().to_string(), "", e.to_string()))?;
    if !missing.is_empty() {
        note(&format!(
            "warning: partial merge: {missing_text}; their rows in {} say status `missing`",
            path.display()
        ));
    }
    shards.note_makers(&path);
    Ok(Report {
        table: path,
        tally,
        interrupted_by: None,
    })
}

/// The manifests in `dir` (`entries`: its file names), each checked against its name, in
/// order of N, then I.
fn read_manifests(dir: &Path, entries: &[String]) -> Result<Vec<(Shard, Manifest)>, InputError> {
    let mut manifests: Vec<(Shard, Manifest)> = Vec::new();
    for f in entries {
        let Some(s) = shard_of_name(f, ".manifest.toml") else {
            continue;
        };
        let path = dir.join(f);
        let file = path.display().to_string();
        let text = read_text(&path).map_err(|m| err(&file, "", m))?;
        let m: Manifest = toml::from_str(&text)
            .map_err(|e| err(&file, "", format!("not a shard manifest: {}", e.message())))?;
        if m.format != MANIFEST_FORMAT || m.shard != s.index || m.shards != s.count {
            return Err(err(
                &file,
                "",
                format!(
                    "expected format {MANIFEST_FORMAT} and shard {s} (its name), found format {} \
                     and shard {}/{}",
                    m.format, m.shard, m.shards
                ),
            ));
        }
        manifests.push((s, m));
    }
    manifests.sort_by_key(|(s, _)| (s.count, s.index));
    Ok(manifests)
}

/// The message of a folder without manifests (naming the tables of unfinished shards).
fn no_manifests(unfinished: &[Shard]) -> String {
    let mut m = "no shard manifests (sweep.shard-I-of-N.manifest.toml) to merge".to_string();
    if !unfinished.is_empty() {
        let names: Vec<String> = unfinished.iter().map(|s| s.table_name()).collect();
        let _ = write!(
            m,
            "; {} have no manifest: their shards did not finish (run them again)",
            names.join(", ")
        );
    }
    m
}

/// Shards as a list: `1/4, 3/4`.
fn shard_list(v: &[Shard]) -> String {
    v.iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The shards to merge, grouped by what must be the same for all of them.
struct ShardSet<'a> {
    /// By sweep fingerprint.
    sweeps: BTreeMap<&'a str, Vec<Shard>>,
    /// The shard counts N (in order, without repeats).
    counts: Vec<usize>,
    /// By the numerics version of the binary that made them.
    makers: BTreeMap<Option<u32>, Vec<Shard>>,
    /// By the build that made them.
    made_by: BTreeMap<&'a str, Vec<Shard>>,
}

impl<'a> ShardSet<'a> {
    fn of(manifests: &'a [(Shard, Manifest)]) -> Self {
        let mut set = ShardSet {
            sweeps: BTreeMap::new(),
            counts: manifests.iter().map(|(s, _)| s.count).collect(),
            makers: BTreeMap::new(),
            made_by: BTreeMap::new(),
        };
        set.counts.dedup();
        for (s, m) in manifests {
            set.sweeps
                .entry(m.sweep_fingerprint.as_str())
                .or_default()
                .push(*s);
            set.makers.entry(m.numerics).or_default().push(*s);
            set.made_by.entry(m.made_by.as_str()).or_default().push(*s);
        }
        set
    }

    /// Shards of other sweeps, of other N, of other numerics versions (unless
    /// `mixed_numerics`), manifests that list points their shard does not own.
    fn problems(&self, manifests: &[(Shard, Manifest)], mixed_numerics: bool) -> Vec<String> {
        let mut problems: Vec<String> = Vec::new();
        if self.sweeps.len() > 1 {
            let groups: Vec<String> = self
                .sweeps
                .iter()
                .map(|(fp, v)| {
                    format!(
                        "shards {} (sweep {})",
                        shard_list(v),
                        &fp[..fp.len().min(12)]
                    )
                })
                .collect();
            problems.push(format!(
                "shards of {} different sweeps: {}; merge the shards of one sweep (run each sweep \
                 into its own --out folder, or remove the other sweep's sweep.shard-* files)",
                self.sweeps.len(),
                groups.join(" and ")
            ));
        }
        if self.counts.len() > 1 {
            let all: Vec<Shard> = manifests.iter().map(|(s, _)| *s).collect();
            problems.push(format!(
                "shards of different N ({}): {}; merge the shards of one --shard I/N split \
                 (remove the other split's sweep.shard-* files)",
                self.counts
                    .iter()
                    .map(|n| n.to_string())
                    .collect::<Vec<_>>()
                    .join(" and "),
                shard_list(&all)
            ));
        }
        // Made by kernels of different numerics: the results may differ in their last bits.
        if self.makers.len() > 1 && !mixed_numerics {
            problems.push(format!(
                "shards made by sph binaries of different numerics versions: {}; rerun the \
                 shards of one version with one binary, or pass --mixed-numerics to merge them \
                 anyway (the made_by column says which made each point)",
                self.makers_text()
            ));
        }
        if self.sweeps.len() == 1 {
            let total = manifests[0].1.points_total;
            for (s, m) in manifests {
                let owned: Vec<usize> = m.point.iter().map(|p| p.index).collect();
                let expected: Vec<usize> = (0..total).filter(|&k| s.owns(k)).collect();
                if owned != expected || m.points_total != total {
                    problems.push(format!(
                        "{} lists points {} where shard {s} of {total} points owns {}",
                        s.manifest_name(),
                        list(&owned),
                        list(&expected)
                    ));
                }
            }
        }
        problems
    }

    /// The shards by numerics version: `shards 1/2 (numerics 2) and shards 2/2 (numerics 3)`.
    fn makers_text(&self) -> String {
        self.makers
            .iter()
            .map(|(n, v)| {
                let n = n.map_or("not recorded".to_string(), |n| n.to_string());
                format!("shards {} (numerics {n})", shard_list(v))
            })
            .collect::<Vec<_>>()
            .join(" and ")
    }

    /// On stderr after a merge into `table`: shards of several numerics versions (merged with
    /// --mixed-numerics), or of several builds of one.
    fn note_makers(&self, table: &Path) {
        if self.makers.len() > 1 {
            note(&format!(
                "warning: --mixed-numerics: merged {}; their results may differ in the last bits \
                 from one binary's (the made_by column of {} says which made each point)",
                self.makers_text(),
                table.display()
            ));
        } else if self.made_by.len() > 1 {
            let v: Vec<String> = self
                .made_by
                .iter()
                .map(|(m, v)| format!("shards {} by {m}", shard_list(v)))
                .collect();
            note(&format!(
                "note: the shards were made by different builds of one numerics version: {}",
                v.join(", ")
            ));
        }
    }
}

/// The shards listing each of the `total` points.
fn owners(manifests: &[(Shard, Manifest)], total: usize) -> Vec<Vec<Shard>> {
    let mut owners: Vec<Vec<Shard>> = vec![Vec::new(); total];
    for (s, m) in manifests {
        for p in &m.point {
            if let Some(o) = owners.get_mut(p.index) {
                o.push(*s);
            }
        }
    }
    owners
}

/// The problem of points listed by more than one shard (the first 20 named), if any.
fn doubled(owners: &[Vec<Shard>]) -> Option<String> {
    let doubled: Vec<String> = owners
        .iter()
        .enumerate()
        .filter(|(_, o)| o.len() > 1)
        .map(|(k, o)| format!("{k} ({})", shard_list(o)))
        .collect();
    if doubled.is_empty() {
        return None;
    }
    let n = doubled.len();
    let mut shown: Vec<String> = doubled.into_iter().take(20).collect();
    if n > 20 {
        shown.push(format!("... ({n} in all)"));
    }
    Some(format!(
        "points owned by more than one shard: {}",
        shown.join(", ")
    ))
}

/// What is said of the points no shard lists (empty when there are none): with one N, the
/// shards not found and those of them that did not finish.
fn missing_text(
    missing: &[usize],
    counts: &[usize],
    with_manifest: &[Shard],
    unfinished: &[Shard],
) -> String {
    if missing.is_empty() {
        return String::new();
    }
    let mut m = format!("points missing: {}", list(missing));
    if counts.len() == 1 {
        let n = counts[0];
        let absent: Vec<Shard> = (1..=n)
            .map(|index| Shard { index, count: n })
            .filter(|s| !with_manifest.contains(s))
            .collect();
        let _ = write!(m, " (shards {} not found", shard_list(&absent));
        let unfinished_here: Vec<Shard> = unfinished
            .iter()
            .filter(|s| absent.contains(s))
            .copied()
            .collect();
        if !unfinished_here.is_empty() {
            let _ = write!(
                m,
                "; {} did not finish: a table without a manifest",
                shard_list(&unfinished_here)
            );
        }
        m.push(')');
    }
    m
}

/// The rows of shard `s`'s table (the grid's `keys` left out), checked against its manifest
/// `m`: the table's digest, its points.
fn shard_rows(
    dir: &Path,
    s: Shard,
    m: &Manifest,
    keys: &[String],
) -> Result<Vec<(usize, Cells)>, InputError> {
    let tpath = dir.join(&m.table);
    let tfile = tpath.display().to_string();
    let bytes = std::fs::read(&tpath).map_err(|e| err(&tfile, "", format!("cannot read: {e}")))?;
    if m.table != s.table_name() || sha256_hex(&bytes) != m.table_sha256 {
        return Err(err(
            &tfile,
            "",
            format!(
                "does not match {} (the table was changed or replaced after the shard \
                 finished): run shard {s} again",
                s.manifest_name()
            ),
        ));
    }
    let text = String::from_utf8_lossy(&bytes);
    let table = csv_rows(&text).ok_or_else(|| err(&tfile, "", "expected a CSV table"))?;
    let (header, body) = table
        .split_first()
        .map_or((&[][..], &[][..]), |(h, b)| (&h[..], b));
    let skip = 1 + keys.len();
    let mut rows = Vec::new();
    for (i, c) in body.iter().enumerate() {
        let k: usize = c
            .first()
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| err(&tfile, &format!("line {}", i + 2), "expected a point index"))?;
        let cells: Cells = header
            .iter()
            .zip(c)
            .skip(skip)
            .filter(|(h, _)| h.as_str() != GAUGE_RMS_VS_FINEST)
            .map(|(h, v)| (h.to_string(), v.to_string()))
            .collect();
        rows.push((k, cells));
    }
    let seen: Vec<usize> = rows.iter().map(|r| r.0).collect();
    let listed: Vec<usize> = m.point.iter().map(|p| p.index).collect();
    if seen != listed {
        return Err(err(
            &tfile,
            "",
            format!("its rows are not the points of {}", s.manifest_name()),
        ));
    }
    Ok(rows)
}

/// Each point of shard `s` that succeeded still has its finished run in its folder.
fn check_point_folders(dir: &Path, s: Shard, m: &Manifest) -> Result<(), InputError> {
    for p in m.point.iter().filter(|p| p.status == "ok") {
        let folder = dir.join(&p.folder);
        let holds = match found(&folder, &p.fingerprint, None) {
            Found::Done(_) => None,
            Found::Stale(why) => Some(why),
            Found::Nothing => Some("has no finished run".to_string()),
        };
        if let Some(why) = holds {
            return Err(err(
                &folder.display().to_string(),
                "",
                format!(
                    "{why}, not point {} of shard {s}: merge needs each shard's points/ \
                     folders with its sweep.shard-* files (copy them together into one folder)",
                    p.index
                ),
            ));
        }
    }
    Ok(())
}

/// The name of the column added by [`with_gauge_rms_vs_finest`].
pub const GAUGE_RMS_VS_FINEST: &str = "gauge_rms_vs_finest";

/// A point's gauge record: times and one eta series per gauge, from `gauges.csv`.
type GaugeRecord = (Vec<f64>, Vec<Vec<f64>>);

fn read_gauges(dir: &Path) -> Option<GaugeRecord> {
    let text = std::fs::read_to_string(dir.join("gauges.csv")).ok()?;
    // The first line names what eta is measured against (`# gauges.level = ...`).
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .flat_map(|l| [l, "\n"])
        .collect();
    let rows = csv_rows(&text)?;
    let (header, body) = rows.split_first()?;
    let gauges = header.len().checked_sub(1)?;
    if gauges == 0 {
        return None;
    }
    let (mut t, mut eta) = (Vec::new(), vec![Vec::new(); gauges]);
    for r in body {
        let v: Vec<f64> = r.iter().map(|c| c.parse().unwrap_or(f64::NAN)).collect();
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
    let Some(table) = csv_rows(text) else {
        return text.to_string();
    };
    let Some((header, rows)) = table.split_first() else {
        return text.to_string();
    };
    let mut cols: Vec<&str> = header.iter().map(String::as_str).collect();
    let existing = cols.iter().position(|c| *c == GAUGE_RMS_VS_FINEST);
    let Some(status) = cols.iter().position(|c| *c == "status") else {
        return text.to_string();
    };
    // (row, dx, gauge record) of every successful point with gauges.
    let mut runs: Vec<(usize, f64, GaugeRecord)> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        if r.get(status).map(String::as_str) != Some("ok") {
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
        if let Some(v) = crate::analysis::metrics::gauge_rms_difference(t, eta, t_ref, eta_ref) {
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
    let mut out: Vec<Vec<&str>> = vec![cols];
    for (i, r) in rows.iter().enumerate() {
        let mut r: Vec<&str> = r.iter().map(String::as_str).collect();
        while r.len() <= col {
            r.push("");
        }
        r[col] = &value[i];
        out.push(r);
    }
    csv_text(out)
}
