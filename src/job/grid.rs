//! Grid specs turned into instances: the Job.

use crate::model::{CurrentKind, Params, TorqueModel};
use serde::{Deserialize, Serialize};

/// The working point of the commands at one point of the plane (`simulate`, `basins`, `orbit`;
/// the fixed frequency of an I_m sweep): f = 3.2 Hz, as in the paper's Figs 6–8, Hz.
pub const DEFAULT_F: f64 = 3.2;
/// The working current amplitude (Fig 6a: f = 3.2 Hz, I_m = 200 mA; the fixed amplitude of an f
/// sweep), A.
pub const DEFAULT_IM: f64 = 0.2;
/// The initial condition (θ0 rad, ω0 rad/s) of a map's cells, a sweep's first step and a
/// trajectory.
pub const DEFAULT_IC: [f64; 2] = [0.1, 0.0];
/// The paper plane's frequency axis (Figs 16, 17): 0.2–10 Hz in 48 cells.
pub const DEFAULT_F_AXIS: AxisSpec = AxisSpec {
    min: 0.2,
    max: 10.0,
    n: 48,
};
/// The paper plane's current axis (Figs 16, 17): 0–5 A in 48 cells.
pub const DEFAULT_IM_AXIS: AxisSpec = AxisSpec {
    min: 0.0,
    max: 5.0,
    n: 48,
};

/// A grid axis: `n` cells over `[min, max]`, values at cell centres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisSpec {
    /// Lower edge.
    pub min: f64,
    /// Upper edge.
    pub max: f64,
    /// Number of cells.
    pub n: usize,
}

impl std::fmt::Display for AxisSpec {
    /// `MIN:MAX:N`, as [`crate::job::parse::axis`] reads it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.min, self.max, self.n)
    }
}

impl AxisSpec {
    /// The centre of cell `i`: `min + (i + ½)(max − min)/n`.
    pub fn centre(&self, i: usize) -> f64 {
        self.min + (i as f64 + 0.5) * (self.max - self.min) / self.n as f64
    }

    /// All cell centres.
    pub fn centres(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.centre(i)).collect()
    }
}

/// A sampled range `MIN:MAX:N`: N points from MIN to MAX, both ends included (N >= 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRange {
    /// First point.
    pub min: f64,
    /// Last point.
    pub max: f64,
    /// Number of points, ends included.
    pub n: usize,
}

impl PointRange {
    /// The points `MIN + k (MAX − MIN)/(N − 1)`, k = 0..N.
    pub fn points(&self) -> Vec<f64> {
        (0..self.n)
            .map(|k| self.min + (self.max - self.min) * k as f64 / (self.n - 1) as f64)
            .collect()
    }
}

/// One instance: forcing frequency, current amplitude and initial condition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    /// f, Hz.
    pub f: f64,
    /// I_m (or I for dc), A.
    pub amplitude: f64,
    /// (θ0, ω0), rad and rad/s.
    pub ic: [f64; 2],
}

/// What to run: shared physics and the instances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The instances.
    pub instances: Vec<Instance>,
}
