//! `magpend convert`: between the constants of the two torque models (eq. 8 and the text after
//! Table 1), and from (σ, ε) to the geometry (r, Q) of eq. (3).

use super::driver::ProductError;
use crate::analysis::conversion::{self, Charges, Fitted, Geometry};
use crate::model::params::ChargeGeometry;
use crate::model::Params;
use crate::text::num;

/// What to convert: (a, b) to (σ, ε), (σ, ε) to (a, b), or, with neither given, the parameter
/// set's constants both ways. Each pair goes together.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvertSpec {
    /// The parameter set (its (a, b), (σ, ε), and ℓ, k where not given).
    pub params: Params,
    /// Fitted-torque amplitude a, N·m (with `b`).
    pub a: Option<f64>,
    /// Fitted-torque width b, rad (with `a`).
    pub b: Option<f64>,
    /// σ of eq. (3), N·m/A (with `epsilon`).
    pub sigma: Option<f64>,
    /// ε of eq. (3), dimensionless (with `sigma`).
    pub epsilon: Option<f64>,
    /// Pendulum length ℓ, m, for (r, Q); `None`: the parameter set's.
    pub l: Option<f64>,
    /// Coil charge per ampere k, m, for (r, Q); `None`: the parameter set's.
    pub k: Option<f64>,
}

/// (a, b) converted to (σ, ε) and the geometry.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FromFitted {
    /// The constants converted.
    pub input: Fitted,
    /// (σ, ε) with θ2 = θ1 and Γ2m = Γ1m (eq. 8).
    pub charges: Charges,
    /// (r, Q) of eq. (3).
    pub geometry: Geometry,
}

/// (σ, ε) converted to (a, b) and the geometry.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FromCharges {
    /// The constants converted.
    pub input: Charges,
    /// (a, b) of eq. (8) inverted.
    pub fitted: Fitted,
    /// (r, Q) of eq. (3).
    pub geometry: Geometry,
}

/// The conversions asked for, with the ℓ and k of the geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConvertReport {
    /// Pendulum length ℓ used, m.
    pub l: f64,
    /// Coil charge per ampere k used, m.
    pub k: f64,
    /// (a, b) to (σ, ε), where asked.
    pub from_fitted: Option<FromFitted>,
    /// (σ, ε) to (a, b), where asked.
    pub from_charges: Option<FromCharges>,
}

/// Converts what `spec` asks for; a pair given half, a b beyond the model's range or a result
/// that is not finite is refused ([`ProductError::Invalid`]).
///
/// No plan, no engine, no folder and no cost: closed forms only, printed by the caller.
pub fn run(spec: &ConvertSpec) -> Result<ConvertReport, ProductError> {
    let p = &spec.params;
    let (l, k) = match (spec.l, spec.k, &p.charges) {
        (Some(l), Some(k), _) => (l, k),
        (l, k, ChargeGeometry::Physical { k: pk, l: pl, .. }) => {
            (l.unwrap_or(*pl), k.unwrap_or(*pk))
        }
        _ => return Err(ProductError::invalid("the parameter set gives sigma and epsilon directly: pass --l METRES and --k METRES for (r, Q)")),
    };
    if let Some(b) = spec
        .b
        .filter(|b| (b / 2.0).sqrt() >= std::f64::consts::FRAC_PI_2)
    {
        return Err(ProductError::invalid(format!(
            "--b {b} puts the peak θ2 = √(b/2) beyond π/2: expected b < π²/2"
        )));
    }
    let fitted_in = match (spec.a, spec.b) {
        (Some(a), Some(b)) => Some(Fitted { a, b }),
        (None, None) => None,
        _ => {
            return Err(ProductError::invalid(
                "--a and --b go together: give both a (N·m) and b (rad)",
            ))
        }
    };
    let charges_in = match (spec.sigma, spec.epsilon) {
        (Some(sigma), Some(epsilon)) => Some(Charges { sigma, epsilon }),
        (None, None) => None,
        _ => {
            return Err(ProductError::invalid(
                "--sigma and --epsilon go together: give both sigma (N·m/A) and epsilon",
            ))
        }
    };
    let (fitted_in, charges_in) = match (fitted_in, charges_in) {
        (None, None) => (
            Some(Fitted { a: p.a, b: p.b }),
            Some(Charges {
                sigma: p.sigma(),
                epsilon: p.epsilon(),
            }),
        ),
        other => other,
    };
    let from_fitted = fitted_in
        .map(|f| {
            let ch = conversion::charges_from_fitted(f);
            let g = conversion::geometry(ch, l, k);
            let from = format!("a = {} N·m, b = {} rad", num(f.a), num(f.b));
            finite(&from, &[("sigma", ch.sigma), ("epsilon", ch.epsilon)], g)?;
            Ok::<_, ProductError>(FromFitted {
                input: f,
                charges: ch,
                geometry: g,
            })
        })
        .transpose()?;
    let from_charges = charges_in
        .map(|ch| {
            let f = conversion::fitted_from_charges(ch);
            let g = conversion::geometry(ch, l, k);
            let from = format!(
                "sigma = {} N·m/A, epsilon = {}",
                num(ch.sigma),
                num(ch.epsilon)
            );
            finite(&from, &[("a", f.a), ("b", f.b)], g)?;
            Ok::<_, ProductError>(FromCharges {
                input: ch,
                fitted: f,
                geometry: g,
            })
        })
        .transpose()?;
    Ok(ConvertReport {
        l,
        k,
        from_fitted,
        from_charges,
    })
}

/// Refuses a conversion whose result overflows (or underflows into 0/0): the inputs are out of
/// any physical range.
fn finite(from: &str, results: &[(&str, f64)], g: Geometry) -> Result<(), ProductError> {
    let all = results.iter().copied().chain([("r", g.r), ("Q", g.q)]);
    for (name, value) in all {
        if !value.is_finite() {
            return Err(ProductError::invalid(format!(
                "converting {from} gives {name} = {}: expected inputs whose conversion is finite",
                num(value)
            )));
        }
    }
    Ok(())
}
