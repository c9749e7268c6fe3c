//! The progress bar on stderr (cells done, rate, ETA), driven by the engines' Progress reports.

use crate::engine::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// A bar over `total` instances that also counts instance-steps.
pub struct Bar {
    bar: ProgressBar,
    steps: AtomicU64,
    started: Instant,
}

impl Bar {
    /// A bar of `total` cells; hidden when `quiet`.
    pub fn new(total: u64, what: &str, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(total),
            if quiet {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template(&format!(
                "{{elapsed_precise}} [{{wide_bar}}] {{pos}}/{{len}} {what} ({{per_sec}}, ETA {{eta}}) {{msg}}"
            ))
            .expect("valid template")
            .progress_chars("=> "),
        );
        Bar {
            bar,
            steps: AtomicU64::new(0),
            started: Instant::now(),
        }
    }

    /// Instance-steps reported so far (computed in this run, not resumed).
    pub fn steps(&self) -> u64 {
        self.steps.load(Ordering::Relaxed)
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for Bar {
    fn done(&self, instances: u64, steps: u64) {
        let total = self.steps.fetch_add(steps, Ordering::Relaxed) + steps;
        self.bar.inc(instances);
        let secs = self.started.elapsed().as_secs_f64().max(1e-9);
        self.bar
            .set_message(format!("{:.2e} instance-steps/s", total as f64 / secs));
    }
}
