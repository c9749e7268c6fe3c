//! Torque shapes of Fig 2: Γ1(θ) (eq. 3) and Γ2(θ) (eq. 6) at a constant current, and the active
//! zone of each: the angle θ1, θ2 of the peak and the peak torque Γ1m, Γ2m, from the closed forms
//! of eqs. (8a)–(8b) and located numerically.

use super::numeric::maximise;
use crate::model::torque::{charges_per_amp, fitted_per_amp};
use crate::model::{Params, TorqueModel};

/// The coil torque of `model` at angle `theta` (rad) with constant current `i` (A), N·m.
pub fn torque(p: &Params, model: TorqueModel, i: f64, theta: f64) -> f64 {
    i * per_amp(p, model, theta)
}

/// The coil torque per ampere g(θ), N·m/A.
pub fn per_amp(p: &Params, model: TorqueModel, theta: f64) -> f64 {
    match model {
        TorqueModel::Charges => {
            let (s, c) = theta.sin_cos();
            charges_per_amp(p.sigma(), p.epsilon(), s, c)
        }
        TorqueModel::Fitted => fitted_per_amp(2.0 * p.a / p.b, 1.0 / p.b, theta),
    }
}

/// dg/dθ, N·m/(A·rad).
pub fn per_amp_slope(p: &Params, model: TorqueModel, theta: f64) -> f64 {
    match model {
        TorqueModel::Charges => {
            let (s, c) = theta.sin_cos();
            let x = crate::model::torque::charges_denominator_base(p.epsilon(), s, c);
            p.sigma() * (c / (x * x.sqrt()) - 1.5 * s * s / (x * x * x.sqrt()))
        }
        TorqueModel::Fitted => {
            (2.0 * p.a / p.b) * (-theta * theta / p.b).exp() * (1.0 - 2.0 * theta * theta / p.b)
        }
    }
}

/// The active zone of a torque: where its peak lies and how large it is.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ActiveZone {
    /// Angle of the positive-side peak, θ1 or θ2, rad.
    pub theta_peak: f64,
    /// Torque at that angle, Γ1m or Γ2m, N·m (sign of the current).
    pub peak: f64,
}

/// θ1, Γ1m (eqs. 8a, 8b, model `charges`) or θ2, Γ2m (model `fitted`) at current `i`, closed forms.
pub fn closed_form(p: &Params, model: TorqueModel, i: f64) -> ActiveZone {
    match model {
        TorqueModel::Charges => {
            let e = p.epsilon();
            let root = (e * e + 2.0 * e + 4.0).sqrt();
            let cos1 = root - e - 1.0;
            ActiveZone {
                theta_peak: cos1.acos(),
                peak: p.sigma() * i * ((1.0 - cos1 * cos1) / (2.0 * e + 2.0 - root).powi(3)).sqrt(),
            }
        }
        TorqueModel::Fitted => ActiveZone {
            theta_peak: (p.b / 2.0).sqrt(),
            peak: p.a * i * (2.0 / (p.b * std::f64::consts::E)).sqrt(),
        },
    }
}

/// The same, located numerically: the maximiser of g(θ) on (0, π/2) by grid and golden section.
pub fn numeric(p: &Params, model: TorqueModel, i: f64) -> ActiveZone {
    let theta = maximise(|t| per_amp(p, model, t), 0.0, std::f64::consts::FRAC_PI_2);
    ActiveZone {
        theta_peak: theta,
        peak: torque(p, model, i, theta),
    }
}
