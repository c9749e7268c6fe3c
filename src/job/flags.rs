//! The command-line words of a plan and of a job's physics, described once: each flag's name,
//! and the flags (with their values) that reproduce a given [`Plan`] or physics. The CLI
//! declares its arguments under these names and the explorer writes its commands back with
//! [`physics`], [`steps`] and [`plan`], so what is written is what is parsed (a test in
//! `cli::common` parses the flags of several plans back to the same plan).

use super::{Plan, Transient};
use crate::model::{CurrentKind, TorqueModel};

/// `--model NAME`: the torque law.
pub const MODEL: &str = "model";
/// `--current KIND`: sine, square or dc.
pub const CURRENT: &str = "current";
/// `--duty D`: the square current's duty.
pub const DUTY: &str = "duty";
/// `--dt-max SECONDS`: the largest RK4 step.
pub const DT_MAX: &str = "dt-max";
/// `--min-steps STEPS`: the least steps per period.
pub const MIN_STEPS: &str = "min-steps";
/// `--min-periods PERIODS`: the adaptive transient's least periods.
pub const MIN_PERIODS: &str = "min-periods";
/// `--max-periods PERIODS`: the adaptive transient's most periods.
pub const MAX_PERIODS: &str = "max-periods";
/// `--max-time SECONDS`: the adaptive transient's most simulated time.
pub const MAX_TIME: &str = "max-time";
/// `--check-every PERIODS`: periods between the adaptive transient's period tests.
pub const CHECK_EVERY: &str = "check-every";
/// `--transient PERIODS`: a fixed transient instead of the adaptive one.
pub const TRANSIENT: &str = "transient";
/// `--samples S`: the classified window.
pub const SAMPLES: &str = "samples";
/// `--tol-theta RAD`: the period test's tolerance on θ.
pub const TOL_THETA: &str = "tol-theta";
/// `--tol-omega RAD_PER_S`: the period test's tolerance on ω.
pub const TOL_OMEGA: &str = "tol-omega";
/// `--lyapunov`: also the largest Lyapunov exponent.
pub const LYAPUNOV: &str = "lyapunov";

/// A flag by name (without `--`) and its value (`None`: a switch).
pub type Flag = (&'static str, Option<String>);

fn value(name: &'static str, v: impl ToString) -> Flag {
    (name, Some(v.to_string()))
}

/// `--model`, `--current` and, for the square current, `--duty`.
pub fn physics(model: TorqueModel, current: CurrentKind, duty: f64) -> Vec<Flag> {
    let mut flags = vec![value(MODEL, model.name()), value(CURRENT, current.name())];
    if current == CurrentKind::Square {
        flags.push(value(DUTY, duty));
    }
    flags
}

/// `--dt-max` and `--min-steps` of `plan`'s step rule.
pub fn steps(plan: &Plan) -> Vec<Flag> {
    vec![value(DT_MAX, plan.dt_max), value(MIN_STEPS, plan.min_steps)]
}

/// The transient (`--transient`, or the four adaptive flags), `--samples`, the tolerances and,
/// when `plan` computes it, `--lyapunov`.
pub fn plan(plan: &Plan) -> Vec<Flag> {
    let mut flags = match plan.transient {
        Transient::Fixed { periods } => vec![value(TRANSIENT, periods)],
        Transient::Adaptive {
            min_periods,
            max_periods,
            max_time,
            check_every,
        } => vec![
            value(MIN_PERIODS, min_periods),
            value(MAX_PERIODS, max_periods),
            value(MAX_TIME, max_time),
            value(CHECK_EVERY, check_every),
        ],
    };
    flags.extend([
        value(SAMPLES, plan.samples),
        value(TOL_THETA, plan.tol.theta),
        value(TOL_OMEGA, plan.tol.omega),
    ]);
    if plan.lyapunov {
        flags.push((LYAPUNOV, None));
    }
    flags
}
