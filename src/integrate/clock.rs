//! The integer clock: steps per forcing period, chosen from a maximum step.
//!
//! Time is never accumulated in floating point: a state is at step `k` of period `n`, and the
//! forcing phase is `k / N`. `t = (n + k/N) / f` is only computed for output.

use serde::{Deserialize, Serialize};

/// Default largest time step, seconds (see `docs` in the crate root for the convergence study).
pub const DEFAULT_DT_MAX: f64 = 2.5e-4;
/// Default least number of steps per period, whatever the frequency.
pub const DEFAULT_MIN_STEPS: u32 = 400;

/// The number N of RK4 steps per forcing period: even, at least a floor, step at most `dt_max`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepsPerPeriod(u32);

impl StepsPerPeriod {
    /// `N = max(min_steps, ⌈1 / (f · dt_max)⌉)`, rounded up to even.
    ///
    /// `f` and `dt_max` must be positive and finite (validated by the caller).
    pub fn for_frequency(f: f64, dt_max: f64, min_steps: u32) -> Self {
        let by_step = (1.0 / (f * dt_max)).ceil();
        let n = by_step
            .max(min_steps as f64)
            .max(2.0)
            .min(u32::MAX as f64 - 1.0) as u32;
        Self(n + n % 2)
    }

    /// A given N (rounded up to even, at least 2).
    pub fn exact(n: u32) -> Self {
        let n = n.max(2);
        Self(n + n % 2)
    }

    /// N.
    pub fn get(self) -> u32 {
        self.0
    }

    /// The step `h = T / N` for forcing frequency `f`.
    pub fn step(self, f: f64) -> f64 {
        1.0 / (f * self.0 as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn n_is_even_and_respects_floor_and_step() {
        let n = StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400).get();
        assert_eq!(n, 1250);
        assert_eq!(StepsPerPeriod::for_frequency(10.0, 2.5e-4, 400).get(), 400);
        assert_eq!(StepsPerPeriod::for_frequency(0.3, 2.5e-4, 400).get(), 13334);
        assert_eq!(StepsPerPeriod::exact(401).get(), 402);
    }
}
