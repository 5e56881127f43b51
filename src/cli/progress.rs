//! A progress bar for long headless runs: it appears only after about a second, and only on a
//! terminal.

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Shows progress of a run of `total` steps once it has taken longer than a second.
pub struct Progress {
    total: u64,
    started: Instant,
    bar: Option<ProgressBar>,
}

const DELAY: Duration = Duration::from_secs(1);

impl Progress {
    /// Starts timing a run of `total` steps.
    pub fn new(total: u64) -> Self {
        Self {
            total,
            started: Instant::now(),
            bar: None,
        }
    }

    /// Reports that `done` steps are complete at simulated time `t` [s]; cheap to call often.
    pub fn update(&mut self, done: u64, t: f64) {
        if !done.is_multiple_of(1024) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() > DELAY {
            let bar = ProgressBar::new(self.total);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40.cyan/blue} {percent:>3}%  t = {msg} s  ({elapsed} elapsed, ~{eta} left)",
                )
                .expect("the template is valid"),
            );
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(done);
            bar.set_message(format!("{t:.1}"));
        }
    }

    /// Removes the bar, if one was shown.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
