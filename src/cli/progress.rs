//! How the CLI shows what a run reports: a progress bar on stderr (cells done, rate, ETA) and one
//! line per event.

use crate::observe::{Event, Observer};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The line an event prints on stderr (`None`: nothing to say).
pub fn event_line(event: &Event<'_>) -> Option<String> {
    Some(match *event {
        Event::GpuChosen { engine } => format!("magpend: backend auto: using {engine}"),
        Event::NoGpu { reason } => {
            format!("magpend: backend auto: no usable GPU ({reason}); using the CPU engine")
        }
        Event::FellBackToCpu { reason } => {
            format!("magpend: backend auto: GPU failed ({reason}); continuing on the CPU engine")
        }
        Event::TileDamaged { location, why, .. } => {
            format!("warning: {location} is damaged ({why}): recomputing it")
        }
        Event::TileRetried {
            tile,
            engine,
            error,
        } => format!("warning: tile {tile} failed on {engine} ({error}): retrying once"),
        Event::Note { text } => format!("magpend: {text}"),
        _ => return None,
    })
}

/// Events as lines on stderr, no bar (before a bar exists, or for commands without one).
pub struct Lines;

impl Observer for Lines {
    fn done(&self, _: u64, _: u64) {}

    fn event(&self, event: &Event<'_>) {
        if let Some(line) = event_line(event) {
            eprintln!("{line}");
        }
    }
}

/// A bar over `total` instances that also counts instance-steps; events are printed above it
/// (also when the bar is hidden).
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

impl Observer for Bar {
    fn done(&self, instances: u64, steps: u64) {
        let total = self.steps.fetch_add(steps, Ordering::Relaxed) + steps;
        self.bar.inc(instances);
        let secs = self.started.elapsed().as_secs_f64().max(1e-9);
        self.bar
            .set_message(format!("{:.2e} instance-steps/s", total as f64 / secs));
    }

    fn event(&self, event: &Event<'_>) {
        if let Event::Units { total, .. } = *event {
            self.bar.set_length(total);
        }
        if let Some(line) = event_line(event) {
            self.bar.suspend(|| eprintln!("{line}"));
        }
    }
}
