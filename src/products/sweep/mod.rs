//! One-parameter sweeps: the brute-force orbit diagram (Poincaré θ points after the transient) and
//! the amplitude response (θm and mean θ) along I_m or f, by continuation up and down (hysteresis)
//! or from one initial condition at every step.
//!
//! - The sweep points are `MIN + k (MAX − MIN)/(N − 1)`, k = 0..N: both ends included.
//! - **Continuation** (`up`, `down`, `both`): step k starts from the final state of step k − 1 (a
//!   stroboscopic point at the end of a period, so the next step starts at phase 0 of its own
//!   forcing); step 0 starts from the initial condition, and so does the step after a diverged one.
//!   Steps are sequential by nature, so all branches (up and down, and the branches of several
//!   sweeps) advance together: step k of every branch is one engine batch ([`continuation`]).
//! - **Independent**: every step from the initial condition, all steps in one engine batch.
//! - Several values of the fixed parameter make several sweeps, run together in the same batches:
//!   one branch per (fixed value, direction), in that order.
//! - Every step runs the Plan (adaptive transient and classification) on the engine. The engine's
//!   record keeps one canonical Poincaré point only, so the orbit diagram's points are recovered
//!   on the CPU f64 reference path from the step's final state (`trajectory::strobe_points`), in parallel
//!   over steps: p points for a step labelled period p (its cycle), `samples` points for a chaotic
//!   step (a stretch of the same attractor just after the classified window).
//!
//! Module map: the types here; `compute.rs` runs the branches on an engine and recovers the
//! Poincaré points ([`compute`], [`continuation`]); `outputs.rs` writes the arrays, tables, figures
//! and sidecar ([`write_outputs`]); `run.rs` is `magpend sweep` as one call ([`SweepRun`],
//! [`run`]: checks, cost, folder claim, both of the above).

mod compute;
mod outputs;
mod read;
mod run;

pub use compute::{compute, continuation};
pub use outputs::{branch_color, write_outputs};
pub use read::{read_sweep, trace_of, SweepDir};
pub use run::{run, SweepRange, SweepRun};

use crate::job::{Instance, Record};

/// The swept parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepAxis {
    /// Current amplitude I_m, A (f fixed).
    Im,
    /// Forcing frequency f, Hz (I_m fixed).
    F,
}

impl SweepAxis {
    /// The axis label with unit.
    pub fn label(self) -> &'static str {
        match self {
            SweepAxis::Im => "I_m (A)",
            SweepAxis::F => "f (Hz)",
        }
    }

    /// The instance at swept value `v` with the other parameter `fixed`.
    pub fn instance(self, v: f64, fixed: f64, ic: [f64; 2]) -> Instance {
        match self {
            SweepAxis::Im => Instance {
                f: fixed,
                amplitude: v,
                ic,
            },
            SweepAxis::F => Instance {
                f: v,
                amplitude: fixed,
                ic,
            },
        }
    }
}

/// How steps are chained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Continuation from the lowest value up.
    Up,
    /// Continuation from the highest value down.
    Down,
    /// Both continuation branches, run together.
    Both,
    /// Every step from the initial condition, all in one batch.
    Independent,
}

impl crate::choice::Choice for Direction {
    const ALL: &'static [Self] = &[
        Direction::Up,
        Direction::Down,
        Direction::Both,
        Direction::Independent,
    ];

    fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Both => "both",
            Direction::Independent => "independent",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Direction::Up => "Continuation from the lowest value up",
            Direction::Down => "Continuation from the highest value down",
            Direction::Both => "Both continuation branches, run together",
            Direction::Independent => "Every step from the initial condition, all in one batch",
        }
    }
}

/// What to sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SweepSpec {
    /// The swept parameter.
    pub axis: SweepAxis,
    /// The swept values, ascending.
    pub values: Vec<f64>,
    /// The other parameter (f in Hz or I_m in A): one sweep per value, all run together.
    pub fixed: Vec<f64>,
    /// Initial condition (θ0, ω0), rad and rad/s.
    pub ic: [f64; 2],
    /// How steps are chained.
    pub direction: Direction,
}

/// One branch of a sweep, indexed by sweep point (ascending values), whatever order it ran in.
#[derive(Clone, Debug)]
pub struct BranchResult {
    /// `up`, `down` or `independent`.
    pub name: &'static str,
    /// The value of the other parameter (f in Hz or I_m in A).
    pub fixed: f64,
    /// Point indices in the order they ran.
    pub order: Vec<usize>,
    /// The record of each point.
    pub records: Vec<Record>,
    /// The Poincaré points (θ, ω) of each point: the p points of a step labelled period p, `samples`
    /// points of a chaotic step, none of a diverged one.
    pub poincare: Vec<Vec<[f64; 2]>>,
    /// The period of each point: the least period of its recovered points ([`least_cycle`](crate::classify::attractor::least_cycle) at the
    /// default identity tolerance) for a periodic record, else its label (0 chaotic, −1 diverged).
    /// It can be below the engine's label: an orbit spiralling into a q-cycle passes the period
    /// test at a multiple of q first.
    pub period: Vec<i8>,
}

/// A computed sweep.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// What was swept.
    pub spec: SweepSpec,
    /// The branches.
    pub branches: Vec<BranchResult>,
    /// Wall time of the engine runs, s.
    pub engine_s: f64,
    /// Wall time of the Poincaré point recovery, s.
    pub points_s: f64,
    /// Instance-steps integrated by the engine.
    pub instance_steps: u64,
    /// The engine's description.
    pub engine: String,
}

impl SweepResult {
    /// Branches in all (fixed values × directions).
    pub fn branch_count(spec: &SweepSpec) -> usize {
        let per_value = if spec.direction == Direction::Both {
            2
        } else {
            1
        };
        per_value * spec.fixed.len()
    }
}
