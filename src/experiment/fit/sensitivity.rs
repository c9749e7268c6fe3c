//! Exact sensitivities: the vector field's constants on dual numbers seeded in the fitted keys.
//!
//! Each fitted key is one direction of a [`Dual`]: its value is seeded in the set's
//! [`Values`], and [`Coeffs::from_values`] carries it into every constant that depends on it
//! (1/J; Ms − Mc from both Mc and Ms; 1/v_s; the laws' constants: σ and ε derived from k, Q, r, ℓ
//! by eq. 3, 2a/b and 1/b), so the RK4 run on those constants gives the exact derivatives of the
//! discrete trajectory in the keys (up to round-off), the second derivatives of the field included
//! by the chain rule. The directions are relative: the derivative in key `j` is taken in u_j with
//! value = scale_j (1 + u_j), scale_j the starting value, so that every column of the Jacobian has
//! the units of θ.

use super::grid::{places, Grid, Segment};
use super::segment::integrate;
use crate::integrate::{Dual, Real};
use crate::model::{Coeffs, Current, Key, Params, TorqueModel, Values};
use crate::with_torque_law;

/// The constants of `p` on dual numbers, key `keys[j]` seeded in direction `first + j` with
/// derivative `scale[j]` (the derivative in the relative change of the key); `None` if `p` does
/// not give a key (k, Q, r, ℓ against σ, ε).
pub fn seeded_coeffs<const D: usize>(
    p: &Params,
    keys: &[Key],
    scale: &[f64],
    first: usize,
) -> Option<Coeffs<Dual<D>>> {
    let mut v = Values::<Dual<D>>::of(p);
    for (j, (&key, &s)) in keys.iter().zip(scale).enumerate() {
        let slot = v.get_mut(key)?;
        slot.d[first + j] = s;
    }
    Some(Coeffs::from_values(&v))
}

/// Whether key `key` of set `p` changes the field of `model` (every key but the other law's
/// constants; decided from the derivative of the constants the model reads, so a law needs no
/// list of its keys here). `false` too when `p` does not give the key.
pub fn used_by(p: &Params, model: TorqueModel, key: Key) -> bool {
    let Some(co) = seeded_coeffs::<1>(p, &[key], &[1.0], 0) else {
        return false;
    };
    let common = [
        co.inv_j,
        co.beta,
        co.c,
        co.gamma,
        co.mc,
        co.ms_minus_mc,
        co.inv_vs,
        co.chi,
    ];
    common
        .iter()
        .chain(&co.law[model.index()])
        .any(|c| c.d[0] != 0.0)
}

/// θ at the sorted times `t` (s, on the drive's clock) of the trajectory that starts from `x0`
/// at the step before `t[0]` and ends on the step after the last time, with its exact
/// derivatives: `(θ, dθ, end, d end)` where `dθ[i]` holds ∂θ(t_i)/∂θ0, ∂θ(t_i)/∂ω0, then
/// ∂θ(t_i)/∂key for each of `keys` (per unit of the key), and `d end` the same for the end state.
/// `D` must be `2 + keys.len()`; `None` when the state diverges or `p` lacks a key.
#[allow(clippy::type_complexity)]
#[allow(clippy::too_many_arguments)]
pub fn trajectory_with_sensitivities<const D: usize>(
    p: &Params,
    model: TorqueModel,
    current: &Current,
    f: Option<f64>,
    dt_max: f64,
    keys: &[Key],
    x0: [f64; 2],
    t: &[f64],
) -> Option<(Vec<f64>, Vec<[f64; D]>, [f64; 2], [[f64; D]; 2])> {
    assert_eq!(D, 2 + keys.len(), "D is 2 + the number of keys");
    let grid = Grid::new(
        current,
        f,
        dt_max,
        crate::integrate::clock::DEFAULT_MIN_STEPS,
    );
    let at = places(&grid, t);
    let seg = Segment {
        record: 0,
        index: 0,
        start: at.first()?.step,
        steps: (at.last()?.step + 1 - at.first()?.step) as u32,
        samples: 0..t.len(),
    };
    let co = seeded_coeffs::<D>(p, keys, &vec![1.0; keys.len()], 2)?;
    let start = [Dual::variable(x0[0], 0), Dual::variable(x0[1], 1)];
    let mut theta = vec![0.0; t.len()];
    let mut d = vec![[0.0; D]; t.len()];
    let end = with_torque_law!(model, L => integrate::<Dual<D>, L>(
        &co, &grid, &seg, &at, start, |v| v.re,
        |i, v| {
            theta[i] = v.re;
            d[i] = v.d;
        },
    ))?;
    Some((theta, d, end.map(|v| v.re), end.map(|v| v.d)))
}

/// θ at times `t` of the same trajectory in f64 (what [`trajectory_with_sensitivities`]
/// differentiates), and its end state.
pub fn trajectory(
    p: &Params,
    model: TorqueModel,
    current: &Current,
    f: Option<f64>,
    dt_max: f64,
    x0: [f64; 2],
    t: &[f64],
) -> Option<(Vec<f64>, [f64; 2])> {
    let grid = Grid::new(
        current,
        f,
        dt_max,
        crate::integrate::clock::DEFAULT_MIN_STEPS,
    );
    let at = places(&grid, t);
    let seg = Segment {
        record: 0,
        index: 0,
        start: at.first()?.step,
        steps: (at.last()?.step + 1 - at.first()?.step) as u32,
        samples: 0..t.len(),
    };
    let co = Coeffs::<f64>::new(p);
    let mut theta = vec![0.0; t.len()];
    let end = with_torque_law!(model, L => integrate::<f64, L>(
        &co, &grid, &seg, &at, x0, |v| v, |i, v| theta[i] = v,
    ))?;
    Some((theta, end))
}

/// The value of a [`Real`] that is f64 or a dual number (for divergence checks).
pub trait Value: Real {
    /// The value.
    fn value(self) -> f64;
}

impl Value for f64 {
    fn value(self) -> f64 {
        self
    }
}

impl<const K: usize> Value for Dual<K> {
    fn value(self) -> f64 {
        self.re
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_model_uses_its_own_law_s_keys() {
        let p = Params::paper();
        let d = p.with_direct_charges();
        for key in [Key::J, Key::Beta, Key::Mc, Key::Ms, Key::Vs, Key::Chi] {
            assert!(used_by(&p, TorqueModel::Charges, key), "{key:?}");
            assert!(used_by(&p, TorqueModel::Fitted, key), "{key:?}");
        }
        for key in [Key::K, Key::Q, Key::R, Key::L] {
            assert!(used_by(&p, TorqueModel::Charges, key), "{key:?}");
            assert!(!used_by(&p, TorqueModel::Fitted, key), "{key:?}");
        }
        assert!(used_by(&d, TorqueModel::Charges, Key::Sigma));
        assert!(!used_by(&d, TorqueModel::Fitted, Key::Epsilon));
        assert!(!used_by(&p, TorqueModel::Charges, Key::Sigma), "not given");
        assert!(used_by(&p, TorqueModel::Fitted, Key::A));
        assert!(!used_by(&p, TorqueModel::Charges, Key::B));
    }
}
