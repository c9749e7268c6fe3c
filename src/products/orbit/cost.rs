//! What the Newton products (`orbit`, `continue`, `curves`) cost, checked before they run: the
//! steps per period must fit the step counter, and each unit of work (an orbit search, a branch, a
//! curve, the location of a map's boundary pair) must stay within a limit of RK4 steps, estimated
//! from its terms (transient periods, Newton iterations, points × corrector solves × period × N).
//! The units themselves are bounded by their inputs (the switched branches, a file's points, a
//! map's boundary pairs), so a long run of many small units is allowed; one unit that would run
//! for days is refused, naming its terms.

use super::super::driver::ProductError;
use crate::integrate::StepsPerPeriod;
use crate::io::text::num;
use crate::job::cost;
use crate::orbit::ContinuationSettings;

/// Default limit on the RK4 steps of one unit of work of a Newton product: these run on one
/// thread at some 1e7 steps/s, so about a quarter of an hour per unit.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000_000;

/// Steps per period at `f` (Hz) for `dt_max` (s) and `min_steps`, refused (naming f and dt_max)
/// when the step counter cannot hold them.
pub fn steps_per_period(
    f: f64,
    dt_max: f64,
    min_steps: u32,
) -> Result<StepsPerPeriod, ProductError> {
    Ok(cost::steps_per_period(f, dt_max, min_steps)?)
}

/// Refuses a unit of work of `periods` periods at `n` steps per period above `limit` RK4 steps:
/// `what` names the unit, `terms` the periods' terms; returns the steps.
pub fn check(
    what: &str,
    n: StepsPerPeriod,
    periods: u128,
    terms: &str,
    limit: u64,
) -> Result<u64, ProductError> {
    let steps = periods.saturating_mul(n.get() as u128);
    if steps > limit as u128 {
        return Err(ProductError::invalid(format!(
            "{what} needs about {} RK4 steps ({terms}, at N = {} steps per period), above the limit of {}: expected fewer steps per period (--dt-max, --min-steps), fewer periods or points, or a larger --max-steps",
            num(steps as f64),
            n.get(),
            num(limit as f64)
        )));
    }
    Ok(steps as u64)
}

/// The periods of one run of the corrector along a branch or curve: `directions` runs of at most
/// `max_points` points, each up to `max_newton` solves plus the point's own integrations (its
/// Poincaré points, θm and the step control's retries), over `period` periods; with its terms.
pub fn continuation_periods(
    directions: u64,
    s: &ContinuationSettings,
    period: usize,
) -> (u128, String) {
    let solves = s.max_newton as u128 + 3;
    let periods = directions as u128 * s.max_points as u128 * solves * period as u128;
    (
        periods,
        format!(
            "{directions} direction(s) × {} points × {solves} solves × period {period}",
            s.max_points
        ),
    )
}
