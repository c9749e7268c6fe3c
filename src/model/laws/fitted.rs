//! Model `fitted` (eq. 6): the torque fitted to the experiment, Γ2 = (2 a i θ / b) exp(−θ²/b),
//! a and b from Table 1. WGSL twin: `shaders/laws/fitted.wgsl`.

use super::{ActiveZone, LawConstant, Series, TorqueLaw, TorqueModel, LAW_CONSTANTS};
use crate::integrate::{exp_decay, Real};
use crate::model::field::Coeffs;
use crate::model::keys::Values;
use crate::model::params::Params;

/// Model `fitted` (eq. 6).
#[derive(Clone, Copy, Debug)]
pub struct Fitted;

/// Γ2 per ampere: `(2a/b) θ exp(−θ²/b)`; `two_a_over_b = 2a/b`, `inv_b = 1/b`.
#[inline(always)]
pub fn fitted_per_amp<R: Real>(two_a_over_b: R, inv_b: R, theta: R) -> R {
    two_a_over_b * theta * exp_decay(-(theta * theta) * inv_b)
}

impl Fitted {
    /// (2a/b, 1/b) in working precision from the engine's constants.
    #[inline(always)]
    pub fn two_a_over_b_inv_b<R: Real>(co: &Coeffs<R>) -> (R, R) {
        let k = co.law[TorqueModel::Fitted as usize];
        (k[0], k[1])
    }
}

impl TorqueLaw for Fitted {
    const MODEL: TorqueModel = TorqueModel::Fitted;
    const NAME: &'static str = "fitted";
    const DESCRIPTION: &'static str =
        "Experimentally fitted, eq. (6): Γ2 = (2 a i θ / b) exp(−θ²/b)";
    const SYMBOL: &'static str = "2";
    const WGSL: &'static str = include_str!("../../../shaders/laws/fitted.wgsl");
    const CONSTANTS: &'static [LawConstant] = &[];

    fn constants<R: Real>(v: &Values<R>) -> [R; LAW_CONSTANTS] {
        let zero = R::from_f64(0.0);
        [
            R::from_f64(2.0) * v.a / v.b,
            R::from_f64(1.0) / v.b,
            zero,
            zero,
        ]
    }

    #[inline(always)]
    fn per_amp<R: Real>(co: &Coeffs<R>, theta: R, _sin: R, _cos: R) -> R {
        let (two_a_over_b, inv_b) = Self::two_a_over_b_inv_b(co);
        fitted_per_amp(two_a_over_b, inv_b, theta)
    }

    #[inline(always)]
    fn per_amp_and_slope<R: Real>(co: &Coeffs<R>, theta: R, _sin: R, _cos: R) -> (R, R) {
        let (two_a_over_b, inv_b) = Self::two_a_over_b_inv_b(co);
        let t2 = theta * theta;
        let e = two_a_over_b * exp_decay(-t2 * inv_b);
        (
            e * theta,
            e * (R::from_f64(1.0) - R::from_f64(2.0) * t2 * inv_b),
        )
    }

    fn slope(p: &Params, theta: f64) -> f64 {
        (2.0 * p.a / p.b) * (-theta * theta / p.b).exp() * (1.0 - 2.0 * theta * theta / p.b)
    }

    /// a I exp(−θ²/b) (eq. 16).
    fn coil_potential(p: &Params, i: f64, theta: f64) -> f64 {
        p.a * i * (-theta * theta / p.b).exp()
    }

    /// θ2 = √(b/2) and Γ2m = a I √(2/(b e)) (eq. 8).
    fn active_zone(p: &Params, i: f64) -> Option<ActiveZone> {
        Some(ActiveZone {
            theta_peak: (p.b / 2.0).sqrt(),
            peak: p.a * i * (2.0 / (p.b * std::f64::consts::E)).sqrt(),
        })
    }

    /// I* = b (C + γ) / (2a).
    fn pitchfork_threshold(p: &Params) -> f64 {
        p.b * (p.c + p.gamma) / (2.0 * p.a)
    }

    /// U2m = −γ + aI (eq. 17).
    fn barrier_eq17(p: &Params, i: f64) -> Option<f64> {
        Some(-p.gamma + p.a * i)
    }

    /// Eq. (12), root eq. (14); B0 is NaN for I ≤ 0 (its logarithm is undefined there).
    fn series(p: &Params, i: f64) -> Option<Series> {
        let (c, g) = (p.c, p.gamma);
        let (a, b) = (p.a, p.b);
        let ratio = 2.0 * a * i / (b * (c + g));
        Some(Series {
            coefficients: [
                if ratio > 0.0 {
                    -360.0 * ratio.ln()
                } else {
                    f64::NAN
                },
                30.0 * (6.0 * c + 6.0 * g - b * g) / (b * (c + g)),
                g * (3.0 * c - 2.0 * g) / ((c + g) * (c + g)),
            ],
            root_equation: 14,
        })
    }
}
