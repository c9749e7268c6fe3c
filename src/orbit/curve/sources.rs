//! What curves are seeded from, as data: the bifurcation points of a one-parameter continuation
//! (read from a `bifurcations.json` by `products::continuation`) and the labelled cells of a map
//! (read from a map folder by `products::curves`).

use super::super::strobe::Parameter;
use super::super::BifurcationKind;
use crate::job::grid::AxisSpec;
use crate::model::{CurrentKind, Params, TorqueModel};
use std::path::PathBuf;

/// One bifurcation point of a `bifurcations.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct BifurcationEntry {
    /// Its index in the file's `bifurcations`.
    pub index: usize,
    /// Its kind.
    pub kind: BifurcationKind,
    /// The period of the branch it lies on.
    pub period: usize,
    /// f, Hz.
    pub f: f64,
    /// I_m, A.
    pub im: f64,
    /// The parameter that was continued (the other one was fixed).
    pub axis: Parameter,
    /// Its first Poincaré point (θ, ω).
    pub state: [f64; 2],
    /// The file's remark (set where a period-2p branch meets its parent: the point is the
    /// parent's, listed again).
    pub note: Option<String>,
}

/// The bifurcation points of a one-parameter continuation and the settings they were found with.
#[derive(Clone, Debug, PartialEq)]
pub struct BifurcationsFile {
    /// The file read.
    pub path: PathBuf,
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// Largest RK4 step of the run, s.
    pub dt_max: f64,
    /// Least steps per period of the run.
    pub min_steps: u32,
    /// The points.
    pub entries: Vec<BifurcationEntry>,
}

/// A map's labelled cells: what a map folder holds for seeding curves from its boundaries.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCells {
    /// The directory.
    pub dir: PathBuf,
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The f axis (columns).
    pub f: AxisSpec,
    /// The I_m axis (rows, row 0 lowest).
    pub im: AxisSpec,
    /// The map's largest RK4 step, s.
    pub dt_max: f64,
    /// The map's least steps per period.
    pub min_steps: u32,
    /// Labels, row-major (n_Im, n_f): period 1..=10, 0 chaotic, −1 diverged.
    pub label: Vec<i8>,
    /// Final states (θ, ω) at a period boundary, row-major.
    pub final_state: Vec<[f64; 2]>,
}
