//! Classic fixed-step fourth-order Runge–Kutta, knowing nothing of the physics.
//!
//! The right-hand side is a [`Field`] of the stage (start, middle or end of the step) and the state:
//! the caller decides what the stage means for its time-dependent terms. This keeps the forcing
//! phase in the caller's integer step counter instead of a floating-point time. Closures are fields
//! too; hot loops use structs, whose `#[inline(always)]` methods inherit the caller's SIMD target
//! features (closures would not).

use super::real::Real;

/// Where in the step `[t_k, t_k + h]` a right-hand-side evaluation lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// `t_k` (stage 1).
    Start,
    /// `t_k + h/2` (stages 2 and 3).
    Mid,
    /// `t_k + h` (stage 4).
    End,
}

/// A right-hand side `x' = F(stage, x)`.
pub trait Field<R, const D: usize> {
    /// The derivative at `x` at the given stage time.
    fn eval(&self, stage: Stage, x: &[R; D]) -> [R; D];
}

impl<R, const D: usize, F: Fn(Stage, &[R; D]) -> [R; D]> Field<R, D> for F {
    #[inline(always)]
    fn eval(&self, stage: Stage, x: &[R; D]) -> [R; D] {
        self(stage, x)
    }
}

/// One RK4 step of size `h` for a `D`-dimensional state.
#[inline(always)]
pub fn rk4_step<R: Real, const D: usize, F: Field<R, D>>(x: &[R; D], h: R, field: &F) -> [R; D] {
    let d = rk4_increment(x, h, field);
    let mut out = *x;
    for i in 0..D {
        out[i] += d[i];
    }
    out
}

/// The increment `h/6 (k1 + 2 (k2 + k3) + k4)` of one RK4 step from `x` (the step is `x` plus it;
/// a caller may add it with compensated summation instead).
#[inline(always)]
pub fn rk4_increment<R: Real, const D: usize, F: Field<R, D>>(
    x: &[R; D],
    h: R,
    field: &F,
) -> [R; D] {
    let half = R::from_f64(0.5) * h;
    let sixth = h / R::from_f64(6.0);
    let two = R::from_f64(2.0);
    let k1 = field.eval(Stage::Start, x);
    let x2 = axpy(x, half, &k1);
    let k2 = field.eval(Stage::Mid, &x2);
    let x3 = axpy(x, half, &k2);
    let k3 = field.eval(Stage::Mid, &x3);
    let x4 = axpy(x, h, &k3);
    let k4 = field.eval(Stage::End, &x4);
    let mut d = [R::from_f64(0.0); D];
    for i in 0..D {
        d[i] = sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
    }
    d
}

#[inline(always)]
fn axpy<R: Real, const D: usize>(x: &[R; D], a: R, y: &[R; D]) -> [R; D] {
    let mut out = *x;
    for i in 0..D {
        out[i] += a * y[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = -x: one step must match e^{-h} to O(h^5).
    #[test]
    fn local_error_is_fifth_order() {
        let err = |h: f64| {
            let x = rk4_step(&[1.0f64], h, &|_, x: &[f64; 1]| [-x[0]]);
            (x[0] - (-h).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 32.0).abs() < 2.0, "ratio {ratio}");
    }
}
