//! Progress on stderr: a bar with ETA in simulated time on a terminal; on a log file (stderr
//! not a terminal) a plain line every 5 % of the simulated time. Nothing with `--quiet`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::Cell;
use std::io::IsTerminal;
use std::time::Instant;

/// Progress of one run.
pub struct Progress {
    bar: Option<ProgressBar>,
    log: bool,
    next_log: Cell<f64>,
    start: Instant,
    t_end: f64,
}

const TICKS: u64 = 1000;

impl Progress {
    /// Progress over `[0, t_end]` seconds of simulated time.
    pub fn new(t_end: f64, quiet: bool) -> Self {
        let start = Instant::now();
        let mut p = Progress {
            bar: None,
            log: false,
            next_log: Cell::new(0.05),
            start,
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
        p.bar = Some(bar);
        p
    }

    /// Simulated time `t` reached after `steps` steps.
    pub fn update(&self, t: f64, steps: u64) {
        let frac = (t / self.t_end).clamp(0.0, 1.0);
        if let Some(b) = &self.bar {
            b.set_position((frac * TICKS as f64) as u64);
            b.set_message(format!("{t:.4} s, step {steps}"));
        } else if self.log && frac >= self.next_log.get() {
            let el = self.start.elapsed().as_secs_f64();
            let eta = if frac > 0.0 {
                el * (1.0 - frac) / frac
            } else {
                0.0
            };
            eprintln!(
                "progress: t = {t:.4} s ({:.0} %), step {steps}, elapsed {el:.0} s, ETA {eta:.0} s",
                frac * 100.0
            );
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
