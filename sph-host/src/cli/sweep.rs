//! `sph sweep FILE` and `sph sweep merge DIR`: grids of runs, their shards and their merge.

use super::Outcome;
use crate::error::RunError;
use crate::output::io::err_line;
use clap::{Args, Subcommand};
use std::io::Write as _;
use std::path::PathBuf;

/// The arguments of `sph sweep`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepSub>,
    /// Sweep file (TOML: base, set and a grid table; docs/reference/sweeps.md).
    #[arg(required = true)]
    file: Option<PathBuf>,
    /// Output folder (default out/sweeps/FILE_STEM/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Simulations at a time (default: all cores). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    jobs: Option<usize>,
    /// Run one shard, the points k with k % N == I - 1: `I/N` (1 <= I <= N); `slurm` (in a
    /// job array of any base: --array=0-3 and --array=1-4 both give 1/4 to 4/4); `k8s/N` (in a
    /// Kubernetes Indexed Job of N completions, from JOB_COMPLETION_INDEX). Writes
    /// sweep.shard-I-of-N.csv and its manifest; `sph sweep merge DIR` joins them.
    #[arg(long, value_name = "I/N|slurm|k8s/N")]
    shard: Option<String>,
    /// Exit 0 even when points failed or were refused (the tally still counts them).
    #[arg(long = "keep-going")]
    keep_going: bool,
}

#[derive(Subcommand)]
enum SweepSub {
    /// Join the shards in DIR (sweep.shard-I-of-N.csv and .manifest.toml) into DIR/sweep.csv.
    /// Refuses (exit 2) shards of different sweeps or N, doubled and missing points.
    Merge {
        /// The sweep's output folder, holding every shard's files and points/ folders.
        dir: PathBuf,
        /// Merge even when points are missing: their rows say status `missing` (a warning
        /// on stderr says which).
        #[arg(long)]
        partial: bool,
        /// Exit 0 even when points failed or were refused.
        #[arg(long = "keep-going")]
        keep_going: bool,
        /// Merge shards made by sph binaries of different numerics versions (their results
        /// may differ in the last bits; the table's made_by column says which made each point).
        #[arg(long = "mixed-numerics")]
        mixed_numerics: bool,
    },
}

/// Exit status of a sweep or merge whose table was written but not every point succeeded.
const SOME_POINTS_FAILED: u8 = 4;

/// `sph sweep FILE` or `sph sweep merge DIR`: the table's path on stdout, the tally on stderr.
pub fn sweep(a: SweepArgs) -> Outcome {
    let (report, what, keep_going) = match a.merge {
        Some(SweepSub::Merge {
            dir,
            partial,
            keep_going,
            mixed_numerics,
        }) => (
            crate::sweep::merge_with(&dir, partial, mixed_numerics)?,
            "merge",
            keep_going,
        ),
        None => {
            let keep_going = a.keep_going;
            (run_sweep(a)?, "sweep", keep_going)
        }
    };
    let _ = writeln!(std::io::stdout(), "{}", report.table.display());
    let _ = writeln!(std::io::stderr(), "{what}: {}", report.tally);
    if let Some(sig) = report.interrupted_by {
        return Ok((128 + sig).clamp(0, 255) as u8);
    }
    if report.tally.succeeded() || keep_going {
        Ok(0)
    } else {
        Ok(SOME_POINTS_FAILED)
    }
}

/// `sph sweep FILE`: the sweep (or its shard) run into its output folder.
fn run_sweep(a: SweepArgs) -> Result<crate::sweep::Report, RunError> {
    if let Err(e) = crate::run::catch_signals() {
        err_line(&format!(
            "warning: cannot catch SIGINT, SIGTERM and SIGHUP ({e}): a signal ends the \
             sweep without checkpoints"
        ));
    }
    let file = a.file.expect("required by clap");
    let sweep = crate::sweep::load(&file)?;
    let env = |name: &str| std::env::var(name).ok();
    let shard = a
        .shard
        .as_deref()
        .map(|s| crate::sweep::parse_shard(s, &env))
        .transpose()?;
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "sweep".into());
    let out = a
        .out
        .unwrap_or_else(|| super::default_out(&["sweeps", &stem]));
    let jobs = a.jobs.unwrap_or_else(super::cores);
    crate::sweep::run(&sweep, &out, jobs, shard)
}
