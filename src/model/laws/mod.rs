//! The torque laws. Each law is one type (in its own file, with its WGSL twin in
//! `shaders/laws/`) implementing [`TorqueLaw`], which carries everything model-specific: the
//! torque per ampere and its slope in any precision (the engines' arithmetic), its constants
//! from the parameter set, its WGSL functions, and what the analysis needs in f64 (the slope as
//! the statics use it, the coil's potential, closed-form active zone, pitchfork threshold, the
//! paper's series and barrier where they exist).
//!
//! This file is the registry, the one place that lists the laws: [`TorqueModel`] (the runtime
//! choice, [`TorqueModel::ALL`] drives every "for each model" loop: verify, statics, tests) and
//! [`with_torque_law!`](crate::with_torque_law) (the runtime choice turned into the type). The
//! shaders' model selection is generated from the same list (`engine::gpu::prelude`), so a law
//! cannot be left out of the GPU. Adding a law: `docs/guide/how-to/add-a-torque-law.md`.

pub mod charges;
pub mod fitted;

pub use charges::Charges;
pub use fitted::Fitted;

use super::field::Coeffs;
use super::params::Params;
use crate::choice::Choice;
use crate::integrate::Real;
use serde::{Deserialize, Serialize};

/// Constants each law takes from the parameter set (slots of [`Coeffs::law`]).
pub const LAW_CONSTANTS: usize = 4;

/// Which torque law drives the pendulum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TorqueModel {
    /// Magnetic charges, eq. (3): Γ1 = σ i sin θ / (1 + ε − cos θ)^{3/2}.
    Charges,
    /// Experimentally fitted, eq. (6): Γ2 = (2 a i θ / b) exp(−θ²/b).
    Fitted,
}

impl TorqueModel {
    /// Every law, in registry order (the order of figures, tables and [`Coeffs::law`]).
    pub const ALL: [TorqueModel; 2] = [TorqueModel::Charges, TorqueModel::Fitted];

    /// The lowercase name used on the command line and in files.
    pub fn name(self) -> &'static str {
        crate::with_torque_law!(self, L => L::NAME)
    }

    /// The symbol of its torque, potential and peak in the paper's notation (`1` for Γ1, U1, θ1).
    pub fn symbol(self) -> &'static str {
        crate::with_torque_law!(self, L => L::SYMBOL)
    }

    /// Its position in [`TorqueModel::ALL`]: the shader's model number (`MODEL_<NAME>`) and its
    /// slot of [`Coeffs::law`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The constants of its `[laws.NAME]` table of a parameter file, with their defaults.
    pub fn constants_declared(self) -> &'static [LawConstant] {
        crate::with_torque_law!(self, L => L::CONSTANTS)
    }
}

impl Choice for TorqueModel {
    const ALL: &'static [Self] = &TorqueModel::ALL;

    fn name(self) -> &'static str {
        TorqueModel::name(self)
    }

    fn description(self) -> &'static str {
        crate::with_torque_law!(self, L => L::DESCRIPTION)
    }
}

/// A constant of a law that the parameter set does not have: read from the parameter file's
/// `[laws.NAME]` table, else its default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawConstant {
    /// Key in the `[laws.NAME]` table.
    pub key: &'static str,
    /// Value when the table does not give it.
    pub default: f64,
    /// What it is, with its unit.
    pub meaning: &'static str,
}

/// The active zone of a torque: where its positive-side peak lies and how large it is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ActiveZone {
    /// Angle of the positive-side peak, θ1 or θ2, rad.
    pub theta_peak: f64,
    /// Torque at that angle, Γ1m or Γ2m, N·m (sign of the current).
    pub peak: f64,
}

/// A law's 6th-order series for its side equilibria (eqs. 11–14).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Series {
    /// (A0, A1, A2) of eq. (11) or (B0, B1, B2) of eq. (12), as printed.
    pub coefficients: [f64; 3],
    /// The equation number of its side root (13 or 14).
    pub root_equation: u32,
}

/// A torque law: everything model-specific, chosen at compile time so that hot loops carry no
/// per-step branch on the model.
pub trait TorqueLaw: Copy + Send + Sync + 'static {
    /// Which model this is.
    const MODEL: TorqueModel;
    /// The lowercase name used on the command line and in files.
    const NAME: &'static str;
    /// One line for `--help`: the law and its equation.
    const DESCRIPTION: &'static str;
    /// The symbol of its torque in the paper's notation (`1` for Γ1).
    const SYMBOL: &'static str;
    /// Its WGSL functions `NAME_per_amp(k, θ, sin θ, cos θ) -> f32` and
    /// `NAME_per_amp_and_slope(k, θ, sin θ, cos θ) -> vec2<f32>`, `k` its constants as a
    /// `vec4<f32>` (the twins of [`TorqueLaw::per_amp`] and [`TorqueLaw::per_amp_and_slope`]).
    const WGSL: &'static str;
    /// The constants it reads from the parameter file's `[laws.NAME]` table (none for the paper's
    /// laws, whose constants are Table 1's).
    const CONSTANTS: &'static [LawConstant] = &[];

    /// Its constants from the parameter set, in the slots [`TorqueLaw::per_amp`] reads.
    fn constants(p: &Params) -> [f64; LAW_CONSTANTS];

    /// g(θ) = torque per ampere, given θ and its sine and cosine.
    fn per_amp<R: Real>(co: &Coeffs<R>, theta: R, sin: R, cos: R) -> R;

    /// (g(θ), g'(θ)) for the variational equation.
    fn per_amp_and_slope<R: Real>(co: &Coeffs<R>, theta: R, sin: R, cos: R) -> (R, R);

    /// dg/dθ in f64 as the statics evaluate it, N·m/(A·rad).
    fn slope(p: &Params, theta: f64) -> f64;

    /// The coil's part of the potential at constant current `i`: U = ½Cθ² − γ cos θ + this, with
    /// dU/dθ = Cθ + γ sin θ − i g(θ), N·m.
    fn coil_potential(p: &Params, i: f64, theta: f64) -> f64;

    /// The active zone at current `i` from closed forms, where the law has them.
    fn active_zone(_p: &Params, _i: f64) -> Option<ActiveZone> {
        None
    }

    /// The pitchfork threshold I* where θ = 0 loses stability, A: where C + γ = I g'(0).
    fn pitchfork_threshold(p: &Params) -> f64 {
        (p.c + p.gamma) / Self::slope(p, 0.0)
    }

    /// The paper's barrier U(0) of eq. (17) at current `i`, where the paper gives it, N·m.
    fn barrier_eq17(_p: &Params, _i: f64) -> Option<f64> {
        None
    }

    /// The paper's series for the side equilibria at current `i` (eqs. 11–14), where it exists.
    fn series(_p: &Params, _i: f64) -> Option<Series> {
        None
    }
}

/// Calls `$body` with the type alias `$law` bound to the torque law of `$model`.
#[macro_export]
macro_rules! with_torque_law {
    ($model:expr, $law:ident => $body:expr) => {
        match $model {
            $crate::model::TorqueModel::Charges => {
                type $law = $crate::model::Charges;
                $body
            }
            $crate::model::TorqueModel::Fitted => {
                type $law = $crate::model::Fitted;
                $body
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_is_consistent() {
        for (i, m) in TorqueModel::ALL.iter().enumerate() {
            assert_eq!(m.index(), i, "ALL is in declaration order");
            assert_eq!(crate::with_torque_law!(*m, L => L::MODEL), *m);
            assert_eq!(TorqueModel::from_name(m.name()), Some(*m));
            let wgsl = crate::with_torque_law!(*m, L => L::WGSL);
            for f in ["per_amp(", "per_amp_and_slope("] {
                assert!(
                    wgsl.contains(&format!("fn {}_{f}", m.name())),
                    "{}: WGSL lacks {f}",
                    m.name()
                );
            }
        }
    }
}
