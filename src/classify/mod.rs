//! Classification of a run: period detection on stroboscopic samples, the sliding window that
//! produces the per-instance record, and the Lyapunov renormalisation.

pub mod lyapunov;
pub mod period;
pub mod window;

pub use period::{detect_period, settled_period, Tolerance, CHAOTIC, DIVERGED, MAX_PERIOD};
pub use window::{PeriodStats, Window};
