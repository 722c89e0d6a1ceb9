//! Progress on stderr: a bar with ETA in simulated time on a terminal; on a log file (stderr
//! not a terminal) a plain line every 5 % of the simulated time and at least every
//! [`LOG_EVERY`] of wall-clock time, so a slow run is visibly slow. Nothing with `--quiet`.
//! A closed or full stderr drops the lines (never a panic, never a stopped run).
//! A resumed run starts part way: its ETA counts only the simulated time covered since it
//! started (else the first lines after a resume promise the end in seconds).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::Cell;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// The longest wall-clock time between two progress lines on a log.
pub const LOG_EVERY: Duration = Duration::from_secs(10);
/// The shortest wall-clock time between two updates of the bar's text.
const BAR_EVERY: Duration = Duration::from_millis(250);

/// Progress of one run.
pub struct Progress {
    bar: Option<ProgressBar>,
    log: bool,
    next_log: Cell<f64>,
    /// When the last line (log) or text (bar) was written.
    last: Cell<Instant>,
    /// When the last progress line was written (to stderr or the run's log).
    last_line: Cell<Instant>,
    start: Instant,
    /// Simulated time at the start of this run (0, or where a checkpoint left off) \[s\].
    t_start: f64,
    t_end: f64,
}

/// Seconds left when the simulated time went from `t_start` to `t` of `[0, t_end]` in
/// `elapsed` seconds of this run, at the same pace (0 until the run has moved).
fn eta(elapsed: f64, t_start: f64, t: f64, t_end: f64) -> f64 {
    let (done, left) = (t - t_start, t_end - t);
    if done > 0.0 && left > 0.0 {
        elapsed * left / done
    } else {
        0.0
    }
}

const TICKS: u64 = 1000;

/// Whether a log line is due at fraction `frac` of the run, the next 5 % mark being `next`,
/// `since` after the last line.
fn log_due(frac: f64, next: f64, since: Duration) -> bool {
    frac >= next || since >= LOG_EVERY
}

impl Progress {
    /// Progress over `[0, t_end]` seconds of simulated time, starting at `t_start`.
    pub fn new(t_start: f64, t_end: f64, quiet: bool) -> Self {
        let start = Instant::now();
        let frac0 = (t_start / t_end).clamp(0.0, 1.0);
        let mut p = Progress {
            bar: None,
            log: false,
            // The first 5 % mark after the start.
            next_log: Cell::new(0.05 * ((frac0 / 0.05).floor() + 1.0)),
            last: Cell::new(start),
            last_line: Cell::new(start),
            start,
            t_start,
            t_end,
        };
        if quiet {
            return p;
        }
        if !std::io::stderr().is_terminal() {
            p.log = true;
            return p;
        }
        let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr_with_hz(4));
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {percent:>3}% t = {msg} ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        // Where a resumed run starts, with the rate (and so the ETA) measured from there.
        bar.set_position((frac0 * TICKS as f64) as u64);
        bar.set_message(format!("{t_start:.4} s"));
        bar.reset_eta();
        p.bar = Some(bar);
        p
    }

    /// Simulated time `t` reached after `steps` steps (cheap: call it after every step).
    pub fn update(&self, t: f64, steps: u64) {
        if self.bar.is_none() && !self.log && !crate::output::runlog::collecting() {
            return;
        }
        let frac = (t / self.t_end).clamp(0.0, 1.0);
        let now = Instant::now();
        let since = now.duration_since(self.last.get());
        if let Some(b) = &self.bar {
            b.set_position((frac * TICKS as f64) as u64);
            if since >= BAR_EVERY {
                b.set_message(format!("{t:.4} s, step {steps}"));
                self.last.set(now);
            }
        }
        // The bar's periodic lines go to the run's log alone; without a bar, to stderr too.
        let since_line = now.duration_since(self.last_line.get());
        if (self.bar.is_some() || self.log || crate::output::runlog::collecting())
            && log_due(frac, self.next_log.get(), since_line)
        {
            self.last.set(now);
            self.last_line.set(now);
            let el = self.start.elapsed().as_secs_f64();
            let eta = eta(el, self.t_start, t, self.t_end);
            let line = format!(
                "progress: t = {t:.4} s ({:.0} %), step {steps}, elapsed {el:.0} s, ETA {eta:.0} s",
                frac * 100.0
            );
            if self.log {
                crate::output::io::err_line(&line);
            } else {
                crate::output::runlog::note(&line);
            }
            while self.next_log.get() <= frac {
                self.next_log.set(self.next_log.get() + 0.05);
            }
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{eta, log_due, LOG_EVERY};
    use std::time::Duration;

    #[test]
    fn a_slow_run_logs_by_wall_time_between_the_five_percent_marks() {
        assert!(log_due(0.05, 0.05, Duration::ZERO));
        assert!(!log_due(0.01, 0.05, Duration::from_secs(1)));
        assert!(log_due(0.01, 0.05, LOG_EVERY));
        assert!(LOG_EVERY <= Duration::from_secs(10));
    }

    #[test]
    fn eta_counts_only_this_runs_progress() {
        // From the start: a quarter of the way in 10 s, 30 s to go.
        assert_eq!(eta(10.0, 0.0, 0.25, 1.0), 30.0);
        // Resumed at half way: a quarter more in 10 s, 10 s to go (not 10 * 0.25 / 0.75).
        assert_eq!(eta(10.0, 0.5, 0.75, 1.0), 10.0);
        // No progress yet, or past the end: nothing to promise.
        assert_eq!(eta(3.0, 0.5, 0.5, 1.0), 0.0);
        assert_eq!(eta(3.0, 0.0, 1.2, 1.0), 0.0);
    }
}
