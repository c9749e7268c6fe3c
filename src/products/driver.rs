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
