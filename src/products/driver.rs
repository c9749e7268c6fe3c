//! The shape every product's `run` shares, so that the CLI, the explorer and the Python bindings
//! get the same guarantees from one call:
//!
//! ```text
//! products::NAME::run(&Spec, &Plan, &dyn Engine, &Dest, &dyn Observer) -> Result<Report, ProductError>
//! ```
//!
//! (products that integrate nothing leave out the plan and the engine). Inside `run`, before any
//! allocation or integration, a product checks its spec and the combination of its modes
//! ([`ProductError::Invalid`]), its cost against [`Dest::max_steps`] and the memory available
//! ([`check_cost`]), and claims its folder ([`claim`]); then it computes, reporting progress and
//! asking for a stop through the observer, writes its outputs atomically, and records them in the
//! folder's marker.

use crate::engine::Engine;
use crate::io::outdir::{OutDirError, OutputDir};
use crate::job::cost::{self, Cost, CostError, Limits};
use crate::job::Plan;
use serde_json::Value;
use std::path::Path;

/// Where a product writes, and what its caller allows it there.
#[derive(Clone, Copy, Debug)]
pub struct Dest<'a> {
    /// The output folder (created if needed).
    pub dir: &'a Path,
    /// Replace what the folder holds if another product (or another run) wrote it.
    pub force: bool,
    /// Only continue a run already in the folder; refuse to start a new one.
    pub resume: bool,
    /// Most instance-steps (one RK4 step of one instance) the run may cost.
    pub max_steps: u64,
}

impl<'a> Dest<'a> {
    /// `dir` with the defaults: no force, no resume, [`cost::DEFAULT_MAX_STEPS`].
    pub fn new(dir: &'a Path) -> Self {
        Dest {
            dir,
            force: false,
            resume: false,
            max_steps: cost::DEFAULT_MAX_STEPS,
        }
    }
}

/// Why a product did not deliver.
#[derive(Debug, thiserror::Error)]
pub enum ProductError {
    /// A value, or a combination of settings, refused before anything is computed: one line
    /// naming the value and what was expected.
    #[error("{0}")]
    Invalid(String),
    /// The output folder cannot be claimed (another product's, another run's, foreign, busy).
    #[error(transparent)]
    Folder(#[from] OutDirError),
    /// The job costs more than the limits allow.
    #[error(transparent)]
    Cost(#[from] CostError),
    /// The observer asked the run to stop; what is finished is kept where it can be resumed.
    #[error("interrupted with {done} of {total} {unit} done: run the same again to continue")]
    Interrupted {
        /// Units finished.
        done: usize,
        /// Units the run was to compute.
        total: usize,
        /// What was counted (tiles, branches, curves).
        unit: &'static str,
    },
    /// The computation or writing the outputs failed.
    #[error(transparent)]
    Failed(#[from] anyhow::Error),
}

impl ProductError {
    /// A refusal of a value or combination (see [`ProductError::Invalid`]).
    pub fn invalid(text: impl Into<String>) -> Self {
        ProductError::Invalid(text.into())
    }

    /// Whether the error is the caller's input (a refusal before any work) rather than a failure.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            ProductError::Invalid(_) | ProductError::Cost(_) | ProductError::Folder(_)
        )
    }
}

/// Claims `dest.dir` for `product` made with `settings` (see [`crate::io::outdir::claim_run`]):
/// the folder is locked until the returned handle is dropped or finished.
pub fn claim(dest: &Dest<'_>, product: &str, settings: &Value) -> Result<OutputDir, ProductError> {
    Ok(crate::io::outdir::claim_run(
        dest.dir, product, settings, dest.force,
    )?)
}

/// An input that cannot be read (a file named by the spec) as a refusal, its causes on one line.
pub fn invalid_input(e: anyhow::Error) -> ProductError {
    ProductError::Invalid(format!("{e:#}"))
}

/// `value` (a spec, a product's settings) as the JSON recorded in a folder's marker.
pub fn settings_of(value: &impl serde::Serialize) -> Value {
    serde_json::to_value(value).expect("product settings serialise")
}

/// Checks the cost of `groups` (`(f, instances at f)`) under `plan` on `engine` with `kept`
/// records held for the outputs, against `max_steps` and the memory available (see
/// [`crate::job::cost`]).
pub fn check_cost(
    plan: &Plan,
    groups: &[(f64, u64)],
    engine: &dyn Engine,
    kept: u64,
    max_steps: u64,
) -> Result<Cost, CostError> {
    cost::check(
        plan,
        groups,
        engine.in_flight() as u64,
        kept,
        &Limits::machine(max_steps),
    )
}

/// Refuses a plan that cannot classify anything: fewer than 2 samples, or an adaptive transient
/// whose most periods are below its least (the CLI's words: `--samples`, `--max-periods`).
pub fn check_plan(plan: &Plan) -> Result<(), ProductError> {
    if plan.samples < 2 {
        return Err(ProductError::invalid(format!(
            "--samples {} is too few: expected at least 2 (and 20 to test periods up to 10)",
            plan.samples
        )));
    }
    if let crate::job::Transient::Adaptive {
        min_periods,
        max_periods,
        ..
    } = plan.transient
    {
        if max_periods < min_periods {
            return Err(ProductError::invalid(format!(
                "--max-periods {max_periods} is below --min-periods {min_periods}: expected max >= min"
            )));
        }
    }
    Ok(())
}

/// Refuses a duty with a current that has none (the duty is the square current's; 0.5 is the
/// default every current accepts).
pub fn check_duty(current: crate::model::CurrentKind, duty: f64) -> Result<(), ProductError> {
    if duty != 0.5 && current != crate::model::CurrentKind::Square {
        return Err(ProductError::invalid(format!(
            "--duty {} applies to --current square only, not {}: expected no --duty with it",
            crate::text::num(duty),
            current.name()
        )));
    }
    Ok(())
}

/// Steps per period at `f` with the step rule (`dt_max`, `min_steps`), refused as a cost when
/// the step counter cannot hold them.
pub fn steps_per_period(
    f: f64,
    dt_max: f64,
    min_steps: u32,
) -> Result<crate::integrate::StepsPerPeriod, ProductError> {
    Ok(cost::steps_per_period(f, dt_max, min_steps)?)
}

/// Refuses a point range (`--NAME MIN:MAX:N`, both ends included) of fewer than 2 or more than
/// [`crate::job::parse::MAX_POINTS`] points, or whose ends are not finite and ascending: what the
/// CLI's parser refuses, for callers that build the range themselves.
pub fn check_points(range: &crate::job::PointRange, flag: &str) -> Result<(), ProductError> {
    // Display of f64 reads back to the same value.
    let text = format!("{}:{}:{}", range.min, range.max, range.n);
    crate::job::parse::point_range(&text)
        .map(|_| ())
        .map_err(|e| ProductError::invalid(format!("--{flag}: {e}")))
}

/// Refuses `steps` instance-steps above `max_steps` (products whose cost is not a plan's).
pub fn check_steps(steps: u64, max_steps: u64) -> Result<(), ProductError> {
    if steps > max_steps {
        return Err(CostError::TooManySteps {
            steps,
            limit: max_steps,
        }
        .into());
    }
    Ok(())
}
