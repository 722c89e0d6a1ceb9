//! `sph run`: one case run into its output folder, with its run.log.

use super::{bad_option, positive, CaseOverrides, Outcome};
use crate::error::{InputError, RunError};
use crate::output::io::{err_line, out_line};
use crate::run::{run_case_with, RunExtra, RunOptions};
use clap::Args;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The arguments of `sph run`.
#[derive(Args)]
pub struct RunArgs {
    /// Case file (TOML), or the name of a shipped case (`sph cases`).
    case: Option<PathBuf>,
    /// Output folder (default out/CASE_NAME/, the case's `name`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// --dx, --t-end and --set.
    #[command(flatten)]
    overrides: CaseOverrides,
    /// Worker threads (default: all cores). Results are bit-identical for any count.
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<usize>,
    /// Print only the `state-hash:` line on stdout: no progress bar, no note about the
    /// default case, no summary lines. Warnings and errors still go to stderr.
    #[arg(long)]
    quiet: bool,
    /// Write into a folder that holds another case's output, the files of a run with other
    /// settings or outputs (removed; files sph did not write are left alone), or the
    /// checkpoint of an interrupted run (kept as checkpoint.previous.bin until this run
    /// writes its own). (A folder is locked while a run writes into it: a second run is
    /// refused even with --force.)
    #[arg(long)]
    force: bool,
    /// Write DIR/checkpoint.bin (atomically) every N steps.
    #[arg(
        long = "checkpoint-every",
        value_name = "STEPS",
        allow_negative_numbers = true
    )]
    checkpoint_every: Option<u64>,
    /// Write DIR/checkpoint.bin at the first step at or after every multiple of T seconds
    /// of simulated time.
    #[arg(
        long = "checkpoint-every-t",
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    checkpoint_every_t: Option<f64>,
    /// Write DIR/checkpoint.bin whenever this many seconds of wall-clock time have passed
    /// since the start or the last checkpoint (after the step in progress). SIGINT, SIGTERM
    /// and SIGHUP also write one, after the step in progress, and stop the run.
    #[arg(
        long = "checkpoint-every-wall",
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    checkpoint_every_wall: Option<f64>,
    /// The pair loop's instruction set: auto (the widest this CPU has), scalar (the
    /// reference, one neighbour at a time), avx2, avx512. Every path gives the same bits;
    /// only the speed differs (docs/reports/performance.md).
    #[arg(long = "vector-path", value_name = "PATH", default_value = "auto")]
    vector_path: String,
    /// Continue from a checkpoint (written by --checkpoint-every*, or by SIGINT, SIGTERM or
    /// SIGHUP) with the same case and settings; --t-end may be later and run.snapshots may
    /// gain later times. The result equals the uninterrupted run bit for bit.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
}

/// `sph run`. Unlike the other subcommands it prints its own error (always `Ok`): run.log,
/// written after it, records the message and the exit status.
pub fn run(a: RunArgs) -> Outcome {
    crate::output::runlog::start();
    // The folder of a run that got past its input checks: it gets the run's log.
    let mut log_dir: Option<PathBuf> = None;
    let result = run_in_folder(&a, &mut log_dir);
    let status = match &result {
        Ok(None) => 0,
        Ok(Some(sig)) => (128 + sig).clamp(0, 255) as u8,
        Err(e) => {
            err_line(&format!("error: {e}"));
            e.exit_code()
        }
    };
    // Bad input writes nothing, not even a log; nor does a run whose folder was
    // replaced (the new folder has no record of this run).
    let input_error = matches!(result, Err(RunError::Input(_)));
    let ours = |d: &PathBuf| d.join(crate::run::FOLDER_RECORD).is_file();
    if let Some(dir) = log_dir.filter(|d| !input_error && ours(d)) {
        if let Err(e) = crate::output::runlog::write(&dir, status) {
            let _ = writeln!(
                std::io::stderr(),
                "warning: {}: {e}",
                dir.join(crate::output::runlog::FILE).display()
            );
        }
    }
    Ok(status)
}

/// The run: its case and options checked, then run into its folder (set in `log_dir` once
/// the input checks passed); `Some(signal)` when a signal stopped it.
fn run_in_folder(a: &RunArgs, log_dir: &mut Option<PathBuf>) -> Result<Option<i32>, RunError> {
    positive(a.checkpoint_every_t, "--checkpoint-every-t")?;
    positive(a.checkpoint_every_wall, "--checkpoint-every-wall")?;
    let c = a.overrides.resolve(a.case.as_deref())?;
    if a.case.is_none() && !a.quiet {
        // The effective spacing and end time (after --dx and --t-end).
        err_line(&format!(
            "No case given: running the paper's fault-rupture scene \
             (cases/fault_rupture.toml) at a coarse default, dx = {} m in a 3 m tank, \
             to t = {} s.",
            c.dx(),
            c.t_end
        ));
    }
    let threads = threads(a.threads)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| super::default_out(&[&c.name]));
    if a.checkpoint_every == Some(0) {
        return Err(bad_option("--checkpoint-every", "expected at least 1 step").into());
    }
    let opts = RunOptions {
        out: out.clone(),
        threads,
        quiet: a.quiet,
        force: a.force,
        write_files: true,
        checkpoint_every: a.checkpoint_every,
        resume: a.resume.clone(),
    };
    let extra = RunExtra {
        checkpoint_every_t: a.checkpoint_every_t,
        checkpoint_every_wall: a.checkpoint_every_wall.map(Duration::from_secs_f64),
        vector_path: parse_vector_path(&a.vector_path)?,
    };
    if let Err(e) = crate::run::catch_signals() {
        err_line(&format!(
            "warning: cannot catch SIGINT, SIGTERM and SIGHUP ({e}): a signal ends the \
             run without a checkpoint"
        ));
    }
    *log_dir = Some(out.clone());
    let located = |e: RunError| match e {
        RunError::Input(i) => RunError::Input(c.locate(i)),
        e => e,
    };
    let o = run_case_with(&c, &opts, &extra).map_err(located)?;
    if let Some(sig) = o.interrupted_by {
        report_interrupted(sig, &o, &out);
        return Ok(Some(sig));
    }
    report_finished(&o, &out, a.quiet);
    Ok(None)
}

/// `--threads`, or every core: warned about when more than the cores, refused when 0 or
/// more than the process may use.
fn threads(asked: Option<usize>) -> Result<usize, InputError> {
    let cores = super::cores();
    let threads = asked.unwrap_or(cores);
    if threads > cores {
        err_line(&format!(
            "warning: --threads {threads} is more than the {cores} cores this machine \
             has: the extra threads only wait for each other (the results are the \
             same bits for any count)"
        ));
    }
    crate::analysis::limits::check_threads(threads).map_err(|m| bad_option("--threads", m))?;
    if threads == 0 {
        return Err(bad_option("--threads", "expected at least 1"));
    }
    Ok(threads)
}

/// What a run stopped by a signal says on stderr: where it stopped and how to resume.
fn report_interrupted(sig: i32, o: &crate::run::Outcome, out: &Path) {
    let ckpt = out.join("checkpoint.bin");
    err_line(&format!(
        "interrupted by {} at t = {} s, step {}: checkpoint written to {}, \
         summary (status interrupted) to {}",
        crate::run::signal_name(sig),
        o.get("t_end").unwrap_or("?"),
        o.get("steps").unwrap_or("?"),
        ckpt.display(),
        out.join("summary.csv").display()
    ));
    err_line(&format!(
        "resume with: {}",
        crate::output::folder::resume_command(&ckpt, out)
    ));
}

/// What a finished run says on stdout: the summary (unless quiet) and the state hash.
fn report_finished(o: &crate::run::Outcome, out: &Path, quiet: bool) {
    if !quiet {
        for (k, v) in &o.summary {
            if k != "state_hash" {
                out_line(&format!("{k} = {v}"));
            }
        }
        out_line(&format!("output: {}", out.display()));
    }
    out_line(&format!("state-hash: {}", o.state_hash));
}

/// `--vector-path`: `auto` (`None`: the widest this CPU has), or a path this CPU can run.
fn parse_vector_path(name: &str) -> Result<Option<sph_kernel::Checked>, InputError> {
    use sph_kernel::VectorPath;
    if name == "auto" {
        return Ok(None);
    }
    let names: Vec<&str> = VectorPath::ALL.into_iter().map(VectorPath::name).collect();
    let path = VectorPath::from_name(name).ok_or_else(|| {
        bad_option(
            "--vector-path",
            format!("expected auto or one of {}, got `{name}`", names.join(", ")),
        )
    })?;
    let available: Vec<&str> = VectorPath::ALL
        .into_iter()
        .filter(|p| p.check().is_some())
        .map(VectorPath::name)
        .collect();
    path.check().map(Some).ok_or_else(|| {
        bad_option(
            "--vector-path",
            format!(
                "this CPU cannot run `{name}` (available here: auto, {})",
                available.join(", ")
            ),
        )
    })
}
