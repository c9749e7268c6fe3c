//! SIGINT/SIGTERM: the first asks a tiled run to stop after the tile in flight; a second exits at
//! once (finished tiles are already on disk, written atomically, so nothing half-written remains).

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    if STOP.swap(true, Ordering::SeqCst) {
        // Second signal: abandon the tile in flight. Only async-signal-safe calls here.
        unsafe { libc::_exit(130) };
    }
    let msg = b"\ninterrupt: finishing the tile in flight, then stopping (again to abandon it)\n";
    unsafe { libc::write(2, msg.as_ptr().cast(), msg.len()) };
}

/// Installs the handler (idempotent) and returns the flag it sets.
pub fn stop_flag() -> &'static AtomicBool {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only touches an atomic and calls async-signal-safe functions.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
    &STOP
}
