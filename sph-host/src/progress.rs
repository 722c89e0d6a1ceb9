//! Progress on stderr: a bar with ETA in simulated time (hidden with `--quiet` or when stderr
//! is not a terminal).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Progress of one run.
pub struct Progress {
    bar: Option<ProgressBar>,
    t_end: f64,
}

const TICKS: u64 = 1000;

impl Progress {
    /// A bar over `[0, t_end]` seconds of simulated time.
    pub fn new(t_end: f64, quiet: bool) -> Self {
        if quiet {
            return Progress { bar: None, t_end };
        }
        let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr_with_hz(4));
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {percent:>3}% t = {msg} ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        Progress {
            bar: Some(bar),
            t_end,
        }
    }

    /// Simulated time `t` reached after `steps` steps.
    pub fn update(&self, t: f64, steps: u64) {
        if let Some(b) = &self.bar {
            b.set_position(((t / self.t_end) * TICKS as f64).clamp(0.0, TICKS as f64) as u64);
            b.set_message(format!("{t:.4} s, step {steps}"));
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
