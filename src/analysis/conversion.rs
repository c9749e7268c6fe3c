//! Conversion between the two torque models (eq. 8 and the text after Table 1): matching the peak
//! angles θ1 = θ2 gives ε from b, matching the peaks Γ1m = Γ2m gives σ from (a, b); and the
//! geometry (r, Q) that produces a given (ε, σ) through eq. (3) for a pendulum length ℓ and coil
//! constant k.

use crate::model::params::MU0;
use std::f64::consts::{E, PI};

/// The constants of model `charges` (eq. 3).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Charges {
    /// σ, N·m/A.
    pub sigma: f64,
    /// ε, dimensionless.
    pub epsilon: f64,
}

/// The constants of model `fitted` (eq. 6).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Fitted {
    /// a, N·m.
    pub a: f64,
    /// b, rad (enters as exp(−θ²/b)).
    pub b: f64,
}

/// The geometry of eq. (3) that gives a (σ, ε).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Geometry {
    /// r (OB in Fig 1), m.
    pub r: f64,
    /// Magnet charge Q, A·m.
    pub q: f64,
}

/// Γ1m/(σ i) of eq. (8b) as a function of ε.
fn charges_peak_factor(epsilon: f64) -> f64 {
    let root = (epsilon * epsilon + 2.0 * epsilon + 4.0).sqrt();
    let c = root - epsilon - 1.0;
    ((1.0 - c * c) / (2.0 * epsilon + 2.0 - root).powi(3)).sqrt()
}

/// (σ, ε) from (a, b): cos θ2 = c solves c² + 2(1 + ε)c − 3 = 0 (eq. 8a), so ε = (3 − c²)/(2c) − 1,
/// then σ = a √(2/(b e)) / Γ1m-factor(ε) (eq. 8b). Requires θ2 = √(b/2) < π/2.
pub fn charges_from_fitted(f: Fitted) -> Charges {
    let c = (f.b / 2.0).sqrt().cos();
    let epsilon = (3.0 - c * c) / (2.0 * c) - 1.0;
    Charges {
        sigma: f.a * (2.0 / (f.b * E)).sqrt() / charges_peak_factor(epsilon),
        epsilon,
    }
}

/// (a, b) from (σ, ε): b = 2 θ1², a = Γ1m-per-ampere · √(b e / 2) (eqs. 8a–8b inverted).
pub fn fitted_from_charges(ch: Charges) -> Fitted {
    let root = (ch.epsilon * ch.epsilon + 2.0 * ch.epsilon + 4.0).sqrt();
    let theta1 = (root - ch.epsilon - 1.0).acos();
    let b = 2.0 * theta1 * theta1;
    Fitted {
        a: ch.sigma * charges_peak_factor(ch.epsilon) * (b * E / 2.0).sqrt(),
        b,
    }
}

/// (r, Q) from (σ, ε) for length `l` (m) and coil constant `k` (m): the positive root of
/// r² − 2ℓεr − 2ℓ²ε = 0, r = ℓ(ε + √(ε² + 2ε)), then Q = 8π σ √(2ℓ(ℓ + r)) / (k μ0).
pub fn geometry(ch: Charges, l: f64, k: f64) -> Geometry {
    let r = l * (ch.epsilon + (ch.epsilon * ch.epsilon + 2.0 * ch.epsilon).sqrt());
    Geometry {
        r,
        q: 8.0 * PI * ch.sigma * (2.0 * l * (l + r)).sqrt() / (k * MU0),
    }
}
