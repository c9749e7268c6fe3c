//! Branches of periodic orbits in one parameter (I_m, or f with N fixed) and their bifurcation
//! points: the periodic-orbit residual for the generic driver (`residual.rs`), the runs from an
//! orbit (`run.rs`), and the classification of their events (`classify.rs`).
//!
//! Unknowns u = (θ, ω, λ): a Poincaré point and the parameter; G(u) = P^p(x; λ) − x with
//! Jacobian [M − I | ∂P^p/∂λ] from the variational equations. Test functions: the tangent's λ
//! component (turning points), det(M − I), det(M + I) and det M − 1
//! ([`super::floquet::test_functions`]). Their sign changes are classified as:
//! - **fold** (limit point, μ = +1): λ turns and det(M − I) changes sign;
//! - **branch point** (μ = +1 without a fold, e.g. the symmetry-breaking pitchfork of a symmetric
//!   orbit): det(M − I) changes sign while λ goes on, or λ turns without det(M − I) changing sign
//!   (a side branch reaching the pitchfork; the run goes on along the mirror side branch);
//! - **period doubling** (μ = −1): det(M + I) changes sign; a period-2p branch that comes back to
//!   its period-p parent (λ turns where its least period drops to p) ends there;
//! - **Neimark–Sacker** (a complex pair on the unit circle): det M − 1 changes sign with complex
//!   multipliers (with real ones it is a neutral saddle and is not reported).

mod classify;
mod residual;
mod run;

pub use residual::{
    driver_settings, scale_of, OrbitAux, PeriodicOrbits, TEST_FOLD, TEST_NS, TEST_PD, TEST_TURN,
};
pub use run::{branch_of_run, continue_orbit, run_from};

use super::continuation::End;
use super::floquet::Floquet;
use super::strobe::{Parameter, Strobe};
use crate::integrate::StepsPerPeriod;
use crate::job::cost::{self, CostError};
use serde::{Deserialize, Serialize};

/// Which way to continue from the start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Towards larger λ first.
    Up,
    /// Towards smaller λ first.
    Down,
    /// Both ways, joined into one branch.
    Both,
}

/// One point of a branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// The parameter λ.
    pub parameter: f64,
    /// The Poincaré points x_0 (continued) and x_k = P^k(x_0).
    pub points: Vec<[f64; 2]>,
    /// Multipliers and stability.
    pub floquet: Floquet,
    /// θm, rad.
    pub theta_m: f64,
    /// Mean θ, rad.
    pub mean_theta: f64,
    /// Scaled arclength along the branch.
    pub s: f64,
    /// Corrector iterations.
    pub newton: usize,
}

/// The kind of a bifurcation point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BifurcationKind {
    /// Limit point: a multiplier +1 where λ turns.
    Fold,
    /// A multiplier +1 without a fold (pitchfork, e.g. symmetry breaking).
    BranchPoint,
    /// A multiplier −1.
    PeriodDoubling,
    /// A complex pair on the unit circle.
    NeimarkSacker,
}

impl BifurcationKind {
    /// Short label: LP, BP, PD, NS.
    pub fn short(self) -> &'static str {
        match self {
            BifurcationKind::Fold => "LP",
            BifurcationKind::BranchPoint => "BP",
            BifurcationKind::PeriodDoubling => "PD",
            BifurcationKind::NeimarkSacker => "NS",
        }
    }

    /// Long name.
    pub fn name(self) -> &'static str {
        match self {
            BifurcationKind::Fold => "fold",
            BifurcationKind::BranchPoint => "branch point",
            BifurcationKind::PeriodDoubling => "period doubling",
            BifurcationKind::NeimarkSacker => "Neimark-Sacker",
        }
    }
}

/// A located bifurcation point on a branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bifurcation {
    /// Its kind.
    pub kind: BifurcationKind,
    /// The parameter there.
    pub parameter: f64,
    /// The period of the branch it lies on.
    pub period: usize,
    /// The Poincaré points there.
    pub points: Vec<[f64; 2]>,
    /// The monodromy matrix there, row-major.
    pub monodromy: [[f64; 2]; 2],
    /// Multipliers there.
    pub floquet: Floquet,
    /// Unit eigenvector of the critical real multiplier (−1 at a period doubling, +1 at a fold or
    /// branch point), in (rad, rad/s).
    pub eigenvector: Option<[f64; 2]>,
    /// The branch's unit tangent there, du/ds = (dθ, dω, dλ)/ds with s the scaled arclength
    /// (see [`scale_of`]), oriented along the branch.
    pub tangent: [f64; 3],
    /// Width of the final bracket in the parameter.
    pub bracket: f64,
    /// Whether the bracket reached the location tolerance.
    pub located: bool,
    /// Stability of the branch just before and just after it, along the branch's arclength.
    pub stable_before: bool,
    /// See `stable_before`.
    pub stable_after: bool,
    /// Scaled arclength along the branch.
    pub s: f64,
    /// A remark (e.g. that a period-2p branch meets its period-p parent here).
    pub note: Option<String>,
}

/// Why a branch ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", content = "detail", rename_all = "kebab-case")]
pub enum EndReason {
    /// At the end of the parameter range.
    RangeEnd,
    /// At the limit of points.
    MaxPoints,
    /// The corrector failed down to the smallest step (the error).
    StepTooSmall(String),
    /// The branch met its parent or diverged (the reason).
    Stopped(String),
}

impl From<End> for EndReason {
    fn from(e: End) -> Self {
        match e {
            End::Bound { .. } => EndReason::RangeEnd,
            End::MaxPoints => EndReason::MaxPoints,
            End::StepTooSmall(m) => EndReason::StepTooSmall(m),
            End::Stopped(m) => EndReason::Stopped(m),
        }
    }
}

/// An end of a branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchEnd {
    /// The parameter at the end.
    pub parameter: f64,
    /// Why it ends there.
    pub reason: EndReason,
}

/// A continued branch of period-p orbits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The period p.
    pub period: usize,
    /// The continuation parameter.
    pub axis: Parameter,
    /// The map at the start (the fixed parameter, N, model, current).
    pub map: Strobe,
    /// Points in order of arclength.
    pub points: Vec<BranchPoint>,
    /// Bifurcation points in order of arclength.
    pub bifurcations: Vec<Bifurcation>,
    /// The ends at the first and at the last point.
    pub ends: [BranchEnd; 2],
}

impl Branch {
    /// The smallest and largest parameter value of its points.
    pub fn parameter_span(&self) -> [f64; 2] {
        self.points
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], p| {
                [lo.min(p.parameter), hi.max(p.parameter)]
            })
    }

    /// The point nearest to parameter `value` on a stable part, if any part is stable there (the
    /// nearest point on each stable segment that spans `value`).
    pub fn stable_near(&self, value: f64) -> Vec<&BranchPoint> {
        self.points
            .windows(2)
            .filter(|w| {
                w[0].floquet.stable
                    && w[1].floquet.stable
                    && (w[0].parameter - value) * (w[1].parameter - value) <= 0.0
            })
            .map(|w| {
                if (w[0].parameter - value).abs() <= (w[1].parameter - value).abs() {
                    &w[0]
                } else {
                    &w[1]
                }
            })
            .collect()
    }
}

/// The steps per period for a continuation over `range` of `axis` (fixed along the run): the step
/// rule at the lowest frequency met, so the step stays below `dt_max` over the whole range;
/// refused when the step counter cannot hold them.
pub fn steps_for_range(
    axis: Parameter,
    range: (f64, f64),
    fixed_f: f64,
    dt_max: f64,
    min_steps: u32,
) -> Result<StepsPerPeriod, CostError> {
    let f = match axis {
        Parameter::F => range.0,
        Parameter::Im => fixed_f,
    };
    cost::steps_per_period(f, dt_max, min_steps)
}
