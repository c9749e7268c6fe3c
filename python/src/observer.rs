//! The observer of a run called from Python: it counts finished instances from the tiles the
//! driver reports, calls the Python `progress(done, total)` callback after each, and — asked
//! between tiles whether to stop — runs Python's signal handlers (so Ctrl-C raises
//! `KeyboardInterrupt` within one tile). An exception from either is kept and raised once the run
//! has returned.

use magpend::observe::{Event, Observer};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::thread::ThreadId;

/// Progress and stop requests of one run, bridged to Python.
pub struct PyObserver {
    /// `progress(done, total)`, or `None`.
    callback: Option<Py<PyAny>>,
    /// Units the run computes (the callback's `total`).
    total: AtomicU64,
    /// Count finished tiles' instances (a map) rather than the engine's finished instances.
    by_tiles: bool,
    /// Units finished so far.
    done: AtomicU64,
    /// The thread that called in from Python: the driver asks for a stop and reports tiles on it.
    caller: ThreadId,
    /// Set once an exception is kept: every later question gets "stop".
    stop: AtomicBool,
    /// The first exception raised by the callback or a signal handler.
    error: Mutex<Option<PyErr>>,
}

impl PyObserver {
    /// An observer of a run of `total` units reported to `callback`, counted from the finished
    /// tiles (`by_tiles`, a map) or from the instances the engine finishes.
    pub fn new(callback: Option<Py<PyAny>>, total: u64, by_tiles: bool) -> Self {
        PyObserver {
            callback,
            total: AtomicU64::new(total),
            by_tiles,
            done: AtomicU64::new(0),
            caller: std::thread::current().id(),
            stop: AtomicBool::new(false),
            error: Mutex::new(None),
        }
    }

    /// Sets the units the run computes (known once the engine is built).
    pub fn set_total(&self, total: u64) {
        self.total.store(total, Ordering::Relaxed);
    }

    /// Tells the callback the run is complete (for runs whose units finish on the engine's
    /// workers, where Python is not called).
    pub fn finish(&self) -> PyResult<()> {
        let left = self
            .total
            .load(Ordering::Relaxed)
            .saturating_sub(self.done.load(Ordering::Relaxed));
        if left > 0 {
            self.advance(left);
        }
        self.take_error().map_or(Ok(()), Err)
    }

    /// The exception that stopped the run, if one did.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap().take()
    }

    fn keep(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap();
        if slot.is_none() {
            *slot = Some(e);
        }
        self.stop.store(true, Ordering::SeqCst);
    }

    /// Tells the callback that `units` more are done (on the calling thread only: Python code
    /// runs there, between tiles, never on the engine's workers).
    fn advance(&self, units: u64) {
        let done = self.done.fetch_add(units, Ordering::Relaxed) + units;
        let Some(callback) = &self.callback else {
            return;
        };
        if std::thread::current().id() != self.caller || self.stop.load(Ordering::SeqCst) {
            return;
        }
        let total = self.total.load(Ordering::Relaxed);
        let done = done.min(total);
        if let Err(e) = Python::attach(|py| callback.bind(py).call1((done, total)).map(drop)) {
            self.keep(e);
        }
    }
}

impl Observer for PyObserver {
    fn done(&self, instances: u64, _steps: u64) {
        if !self.by_tiles {
            self.advance(instances);
        }
    }

    fn event(&self, event: &Event<'_>) {
        if let Event::TileDone { cells, .. } = event {
            if self.by_tiles {
                self.advance(cells.len() as u64);
            }
        }
    }

    fn stop_requested(&self) -> bool {
        if self.stop.load(Ordering::SeqCst) {
            return true;
        }
        // Signal handlers run on the main thread only; elsewhere this finds nothing to run.
        if std::thread::current().id() == self.caller {
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.keep(e);
                return true;
            }
        }
        false
    }
}

/// Runs `work` with the GIL released, observed by `observer`; then raises what stopped it (a
/// `KeyboardInterrupt`, the callback's exception) or a signal that arrived during the last unit.
pub fn detached<T: Send>(
    py: Python<'_>,
    observer: &PyObserver,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let out = py.detach(work);
    if let Some(e) = observer.take_error() {
        return Err(e);
    }
    py.check_signals()?;
    Ok(out)
}
