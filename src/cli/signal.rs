//! SIGINT/SIGTERM. While a driver polls the stop flag between units of work (a tiled map between
//! its tiles, the explore server), the first signal asks it to stop after the unit in flight.
//! Anywhere else (plotting, writing outputs, computations held in memory), and at a second signal,
//! the process stops at once: the temporary files being written are removed (every file already
//! in place is complete, written atomically, and finished tiles stay to be resumed), each output
//! folder records what it holds, or is removed if this command created it and wrote nothing
//! there, and the process exits with status 130 after one line on stderr. A third signal exits
//! at once without that cleaning.
//!
//! The handler only sets atomics and writes a byte to a pipe; a watcher thread does the rest.

use crate::observe::{Event, Observer, Stoppable};
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU32, Ordering};
use std::sync::Once;

/// Set by the first signal.
static STOP: AtomicBool = AtomicBool::new(false);
/// Signals received.
static SIGNALS: AtomicU32 = AtomicU32::new(0);
/// Whether a driver polls [`STOP`] (then the first signal only sets it).
static POLLED: AtomicBool = AtomicBool::new(false);
/// The write end of the watcher's pipe (-1 until installed).
static PIPE: AtomicI32 = AtomicI32::new(-1);
/// Taken by the one thread that stops the process.
static STOPPING: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
    let n = SIGNALS.fetch_add(1, Ordering::SeqCst) + 1;
    let fd = PIPE.load(Ordering::SeqCst);
    if n >= 3 || fd < 0 {
        // Only async-signal-safe calls here.
        unsafe { libc::_exit(130) };
    }
    let byte = 1u8;
    unsafe { libc::write(fd, std::ptr::addr_of!(byte).cast(), 1) };
}

/// Installs the handlers and their watcher thread (idempotent): from now on a signal that no
/// driver polls for stops the process at once, cleanly (see the module docs).
pub fn install() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let mut fds = [0 as libc::c_int; 2];
        // SAFETY: `fds` has room for the two descriptors.
        if unsafe { libc::pipe(fds.as_mut_ptr()) } != 0 {
            return;
        }
        let read = fds[0];
        let spawned = std::thread::Builder::new()
            .name("magpend-signals".into())
            .spawn(move || watch(read));
        if spawned.is_err() {
            return;
        }
        PIPE.store(fds[1], Ordering::SeqCst);
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: the handler only touches atomics and calls async-signal-safe functions.
        unsafe {
            libc::signal(libc::SIGINT, handler);
            libc::signal(libc::SIGTERM, handler);
        }
    });
}

/// The watcher: one byte per signal.
fn watch(read: libc::c_int) {
    loop {
        let mut byte = 0u8;
        // SAFETY: reads one byte into `byte`.
        let n = unsafe { libc::read(read, std::ptr::addr_of_mut!(byte).cast(), 1) };
        if n < 0 && std::io::Error::last_os_error().kind() == std::io::ErrorKind::Interrupted {
            continue;
        }
        if n <= 0 {
            return;
        }
        if POLLED.load(Ordering::SeqCst) && SIGNALS.load(Ordering::SeqCst) == 1 {
            eprintln!(
                "\ninterrupt: finishing the tile in flight, then stopping (again to stop at once)"
            );
        } else {
            stop_now();
        }
    }
}

/// Stops the process at once, cleanly: temporary files removed, output folders settled, one line
/// on stderr, exit status 130.
pub fn stop_now() -> ! {
    if STOPPING.swap(true, Ordering::SeqCst) {
        // Another thread is stopping the process.
        loop {
            std::thread::park();
        }
    }
    let removed = crate::io::atomic::abandon_all();
    crate::io::outdir::settle_all();
    eprintln!(
        "\nError: interrupted: stopped at once ({removed} file(s) being written removed; every file left is complete): run the same command again (a tiled map resumes its finished tiles)"
    );
    // `_exit`: no exit handlers run while other threads still compute.
    unsafe { libc::_exit(130) };
}

/// The stop flag for a driver that polls it: installs the handlers, and from now on the first
/// signal only sets the flag (until [`not_polled`]).
pub fn stop_flag() -> &'static AtomicBool {
    install();
    POLLED.store(true, Ordering::SeqCst);
    &STOP
}

/// The flag is no longer polled: a signal (or one already received) stops the process at once.
pub fn not_polled() {
    POLLED.store(false, Ordering::SeqCst);
    if STOP.load(Ordering::SeqCst) && PIPE.load(Ordering::SeqCst) >= 0 {
        stop_now();
    }
}

/// The observer of a tiled run: passes everything to `inner`; the run stops after the tile in
/// flight at the first signal, and at once during what follows its tiles (writing the outputs).
pub struct TileStops<'a>(Stoppable<'a>);

impl<'a> TileStops<'a> {
    /// Wraps `inner` (and makes the first signal a request to stop between tiles).
    pub fn new(inner: &'a dyn Observer) -> Self {
        TileStops(Stoppable {
            inner,
            stop: stop_flag(),
        })
    }
}

impl Observer for TileStops<'_> {
    fn done(&self, instances: u64, steps: u64) {
        self.0.done(instances, steps);
    }

    fn event(&self, event: &Event<'_>) {
        if matches!(event, Event::TilesFinished) {
            not_polled();
        }
        self.0.event(event);
    }

    fn stop_requested(&self) -> bool {
        self.0.stop_requested()
    }
}
