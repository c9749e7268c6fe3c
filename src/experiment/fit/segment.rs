//! One segment integrated from its initial state by the engines' RK4 on the record's step clock,
//! θ read at every sample by cubic Hermite interpolation between the two steps around it, over
//! any [`Real`]: f64 for the residuals, [`crate::integrate::Dual`] for them with their exact
//! derivatives in the segment's initial state and the fitted parameters.
//!
//! The interpolant uses θ and θ' = ω (the field's first component) at both ends of the step, so
//! it needs no extra evaluation of the field; its error is h⁴/384 · max|θ⁗|, below 1e-9 rad at
//! the default step (2.5e-4 s), far under the encoder's quantisation (0.36° = 6.3e-3 rad).

use super::grid::{Grid, Place, Segment};
use crate::integrate::{rk4_step, Real};
use crate::model::field::{Coeffs, Forced, TorqueLaw};

/// θ at fraction `u` of a step of size `h` from (θ0, ω0) to (θ1, ω1): the cubic Hermite
/// interpolant.
#[inline(always)]
pub fn hermite<R: Real>(x0: &[R; 2], x1: &[R; 2], h: R, u: f64) -> R {
    let (u2, u3) = (u * u, u * u * u);
    let r = R::from_f64;
    r(2.0 * u3 - 3.0 * u2 + 1.0) * x0[0]
        + r(u3 - 2.0 * u2 + u) * h * x0[1]
        + r(3.0 * u2 - 2.0 * u3) * x1[0]
        + r(u3 - u2) * h * x1[1]
}

/// Integrates `seg` from `x0` with constants `co` on `grid`; calls `sample(i, θ)` for each of the
/// segment's samples (index into the record, `at` the record's places) in order and returns the
/// state at the segment's last step, or `None` when the state leaves the finite numbers (`re`
/// reads a number's value).
pub fn integrate<R: Real, L: TorqueLaw>(
    co: &Coeffs<R>,
    grid: &Grid,
    seg: &Segment,
    at: &[Place],
    x0: [R; 2],
    re: impl Fn(R) -> f64,
    mut sample: impl FnMut(usize, R),
) -> Option<[R; 2]> {
    let h = R::from_f64(grid.h());
    let mut x = x0;
    let mut next = seg.samples.start;
    for j in 0..seg.steps as i64 {
        let k = seg.start + j;
        let field = Forced::<R, L>::new(co, grid.stages(k).map(R::from_f64));
        let y = rk4_step(&x, h, &field);
        while next < seg.samples.end && at[next].step == k {
            sample(next, hermite(&x, &y, h, at[next].frac));
            next += 1;
        }
        x = y;
        if !(re(x[0]).is_finite() && re(x[1]).is_finite()) || re(x[0]).abs() > 1e3 {
            return None;
        }
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_is_exact_for_cubics() {
        // θ(t) = t³ − t on a step [0.3, 0.5].
        let th = |t: f64| t * t * t - t;
        let om = |t: f64| 3.0 * t * t - 1.0;
        let (a, b) = (0.3, 0.5);
        for u in [0.0, 0.25, 0.7] {
            let v = hermite(&[th(a), om(a)], &[th(b), om(b)], b - a, u);
            assert!((v - th(a + u * (b - a))).abs() < 1e-15, "u {u}");
        }
    }
}
