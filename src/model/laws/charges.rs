//! Model `charges` (eq. 3): the coil and the magnet as magnetic charges,
//! Γ1 = σ i sin θ / (1 + ε − cos θ)^{3/2}, σ and ε from Table 1's k, Q, r, ℓ (or given directly).
//! WGSL twin: `shaders/laws/charges.wgsl`.

use super::{ActiveZone, LawConstant, Series, TorqueLaw, TorqueModel, LAW_CONSTANTS};
use crate::integrate::Real;
use crate::model::field::Coeffs;
use crate::model::keys::Values;
use crate::model::params::Params;

/// Model `charges` (eq. 3).
#[derive(Clone, Copy, Debug)]
pub struct Charges;

/// `1 + ε − cos θ`, computed without cancellation near θ = 0.
///
/// For cos θ > 0 it uses `1 − cos θ = sin²θ / (1 + cos θ)`: in f32 the direct form loses about
/// 1e-4 relative accuracy where the torque is largest (|θ| ≈ 0.04 rad). Shaders use the same form.
#[inline(always)]
pub fn charges_denominator_base<R: Real>(eps: R, sin: R, cos: R) -> R {
    let one = R::from_f64(1.0);
    R::select_positive(cos, eps + sin * sin / (one + cos), eps + one - cos)
}

/// Γ1 per ampere, given sin θ and cos θ: `σ sin θ / x^{3/2}` with `x = 1 + ε − cos θ`.
#[inline(always)]
pub fn charges_per_amp<R: Real>(sigma: R, eps: R, sin: R, cos: R) -> R {
    let x = charges_denominator_base(eps, sin, cos);
    sigma * sin / (x * x.sqrt())
}

impl Charges {
    /// (σ, ε) in working precision from the engine's constants.
    #[inline(always)]
    pub fn sigma_eps<R: Real>(co: &Coeffs<R>) -> (R, R) {
        let k = co.law[TorqueModel::Charges as usize];
        (k[0], k[1])
    }
}

impl TorqueLaw for Charges {
    const MODEL: TorqueModel = TorqueModel::Charges;
    const NAME: &'static str = "charges";
    const DESCRIPTION: &'static str =
        "Magnetic charges, eq. (3): Γ1 = σ i sin θ / (1 + ε − cos θ)^{3/2}";
    const SYMBOL: &'static str = "1";
    const WGSL: &'static str = include_str!("../../../shaders/laws/charges.wgsl");
    const CONSTANTS: &'static [LawConstant] = &[];

    fn constants<R: Real>(v: &Values<R>) -> [R; LAW_CONSTANTS] {
        let zero = R::from_f64(0.0);
        [v.sigma(), v.epsilon(), zero, zero]
    }

    #[inline(always)]
    fn per_amp<R: Real>(co: &Coeffs<R>, _theta: R, sin: R, cos: R) -> R {
        let (sigma, eps) = Self::sigma_eps(co);
        charges_per_amp(sigma, eps, sin, cos)
    }

    #[inline(always)]
    fn per_amp_and_slope<R: Real>(co: &Coeffs<R>, _theta: R, sin: R, cos: R) -> (R, R) {
        let (sigma, eps) = Self::sigma_eps(co);
        // g = σ s x^{-3/2}, x = 1 + ε − cos θ, x' = sin θ: g' = σ x^{-5/2} (x cos θ − 3/2 sin²θ).
        let x = charges_denominator_base(eps, sin, cos);
        let inv = R::from_f64(1.0) / (x * x.sqrt());
        let g = sigma * sin * inv;
        let slope = sigma * inv / x * (x * cos - R::from_f64(1.5) * sin * sin);
        (g, slope)
    }

    fn slope(p: &Params, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        let x = charges_denominator_base(p.epsilon(), s, c);
        p.sigma() * (c / (x * x.sqrt()) - 1.5 * s * s / (x * x * x.sqrt()))
    }

    /// 2σI/√(1 + ε − cos θ) (eq. 15).
    fn coil_potential(p: &Params, i: f64, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        let x = charges_denominator_base(p.epsilon(), s, c);
        2.0 * p.sigma() * i / x.sqrt()
    }

    /// θ1 and Γ1m of eqs. (8a), (8b).
    fn active_zone(p: &Params, i: f64) -> Option<ActiveZone> {
        let e = p.epsilon();
        let root = (e * e + 2.0 * e + 4.0).sqrt();
        let cos1 = root - e - 1.0;
        Some(ActiveZone {
            theta_peak: cos1.acos(),
            peak: p.sigma() * i * ((1.0 - cos1 * cos1) / (2.0 * e + 2.0 - root).powi(3)).sqrt(),
        })
    }

    /// I* = (C + γ) ε^{3/2} / σ.
    fn pitchfork_threshold(p: &Params) -> f64 {
        (p.c + p.gamma) * p.epsilon().powf(1.5) / p.sigma()
    }

    /// U1m = −γ + 2σI/√ε (eq. 17).
    fn barrier_eq17(p: &Params, i: f64) -> Option<f64> {
        Some(-p.gamma + 2.0 * p.sigma() * i / p.epsilon().sqrt())
    }

    /// Eq. (11), root eq. (13).
    fn series(p: &Params, i: f64) -> Option<Series> {
        let (c, g) = (p.c, p.gamma);
        let (e, s) = (p.epsilon(), p.sigma());
        let si = s * i * e.sqrt();
        Some(Series {
            coefficients: [
                480.0 * (c * e * e + g * e * e - si),
                20.0 * (9.0 * c * e + 9.0 * g * e - 2.0 * g * e * e + 2.0 * si),
                45.0 * c - 30.0 * c * e + 45.0 * g - 90.0 * g * e + 4.0 * g * e * e - 4.0 * si,
            ],
            root_equation: 13,
        })
    }
}
