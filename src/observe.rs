//! What engines and drivers report while they run, through one observer: progress (instances and
//! instance-steps finished), events (the backend `auto` chose, a fallback to the CPU engine, a
//! damaged or retried tile, every finished tile with its records, the end of the tiles) and a
//! stop request checked between tiles. The CLI renders progress as a bar and events as lines on stderr; a library
//! caller (an interactive server, a notebook binding) captures them; tests stay quiet.
//!
//! Observers are shared between threads (engines report from their worker threads), so every
//! method takes `&self`: keep state in atomics or behind a mutex.

use crate::record::Record;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Receives progress and events from engines and drivers.
pub trait Observer: Sync {
    /// `instances` more instances finished, having used `steps` instance-steps in all.
    fn done(&self, instances: u64, steps: u64);

    /// Something the user may want to know happened (default: ignored).
    fn event(&self, _event: &Event<'_>) {}

    /// Whether the run should stop; drivers ask before each tile (default: never).
    fn stop_requested(&self) -> bool {
        false
    }
}

/// A notable event of a run.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Event<'a> {
    /// Backend `auto` opened this GPU engine.
    GpuChosen {
        /// The engine's description.
        engine: &'a str,
    },
    /// Backend `auto` found no usable GPU; the CPU engine computes.
    NoGpu {
        /// Why the GPU could not be used.
        reason: &'a str,
    },
    /// The GPU failed during the run; the rest of the job runs on the CPU engine.
    FellBackToCpu {
        /// The GPU's error.
        reason: &'a str,
    },
    /// A stored tile is damaged (fails its check); it is recomputed.
    TileDamaged {
        /// The tile.
        tile: usize,
        /// Where it is stored (e.g. the tile file).
        location: &'a str,
        /// What is wrong with it.
        why: &'a str,
    },
    /// A tile failed on the engine and is computed once more.
    TileRetried {
        /// The tile.
        tile: usize,
        /// The engine's description.
        engine: &'a str,
        /// The engine's error.
        error: &'a str,
    },
    /// A tile is done: computed in this run, or found in the store (`resumed`).
    TileDone {
        /// The tile.
        tile: usize,
        /// Its cells (row-major instance indices of the job), in record order.
        cells: &'a [usize],
        /// Their records.
        records: &'a [Record],
        /// Whether the records were read from the store rather than computed.
        resumed: bool,
    },
    /// Every tile of the run is done (computed or found); what follows writes the outputs, and
    /// the stop request is no longer asked.
    TilesFinished,
    /// The number of units of progress of the run is known (e.g. the seeds of a `curves` run,
    /// once its source is read): the `done` calls that follow count towards `total` `what`.
    Units {
        /// Units the run will report.
        total: u64,
        /// What a unit is (`seeds`, `cell pairs`).
        what: &'a str,
    },
    /// A stage of a long computation finished (e.g. a bifurcation curve traced): one line.
    Note {
        /// The line.
        text: &'a str,
    },
}

/// An observer that counts progress and ignores events (tests, quiet library calls).
#[derive(Debug, Default)]
pub struct Counter {
    /// Instances finished.
    pub instances: AtomicU64,
    /// Instance-steps spent.
    pub steps: AtomicU64,
}

impl Observer for Counter {
    fn done(&self, instances: u64, steps: u64) {
        self.instances.fetch_add(instances, Ordering::Relaxed);
        self.steps.fetch_add(steps, Ordering::Relaxed);
    }
}

/// Wraps an observer with a stop flag that another thread (a signal handler, a server's cancel
/// request) can set; everything else is passed through.
pub struct Stoppable<'a> {
    /// The observer that receives progress and events.
    pub inner: &'a dyn Observer,
    /// Set to stop the run before its next tile.
    pub stop: &'a AtomicBool,
}

impl Observer for Stoppable<'_> {
    fn done(&self, instances: u64, steps: u64) {
        self.inner.done(instances, steps);
    }

    fn event(&self, event: &Event<'_>) {
        self.inner.event(event);
    }

    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::SeqCst) || self.inner.stop_requested()
    }
}
