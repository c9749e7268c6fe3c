//! The vector field of eqs. (4)/(5): J θ'' + β θ' + C θ + γ sin θ + Γs(θ') = i(t) g(θ).
//!
//! `Coeffs` holds the constants converted once to the working precision; `TorqueLaw` (one type
//! per law, in `model::laws`) selects the torque at compile time so hot loops carry no per-step
//! branch on the model.

use super::friction::stribeck;
use super::keys::Values;
pub use super::laws::{Charges, Fitted, TorqueLaw};
use super::laws::{TorqueModel, LAW_CONSTANTS};
use super::params::Params;
use crate::integrate::{exp_decay, Field, Real, Stage};

/// The model's constants in working precision `R`.
#[derive(Clone, Copy, Debug)]
pub struct Coeffs<R> {
    /// 1/J.
    pub inv_j: R,
    /// β.
    pub beta: R,
    /// C.
    pub c: R,
    /// γ.
    pub gamma: R,
    /// Mc.
    pub mc: R,
    /// Ms − Mc.
    pub ms_minus_mc: R,
    /// 1/v_s.
    pub inv_vs: R,
    /// χ.
    pub chi: R,
    /// The torque laws' constants, `law[model.index()]` = `TorqueLaw::constants` of that law
    /// (charges: σ, ε; fitted: 2a/b, 1/b).
    pub law: [[R; LAW_CONSTANTS]; TorqueModel::ALL.len()],
}

impl<R: Real> Coeffs<R> {
    /// Converts a parameter set (built in f64, then rounded to `R`).
    pub fn new(p: &Params) -> Self {
        Coeffs::<f64>::from_values(&Values::of(p)).map(R::from_f64)
    }

    /// Builds the constants from a set's values in precision `R` (dual numbers seeded in some
    /// values carry the derivatives in them into every constant that depends on them).
    pub fn from_values(v: &Values<R>) -> Self {
        let one = R::from_f64(1.0);
        Coeffs {
            inv_j: one / v.j,
            beta: v.beta,
            c: v.c,
            gamma: v.gamma,
            mc: v.mc,
            ms_minus_mc: v.ms - v.mc,
            inv_vs: one / v.vs,
            chi: v.chi,
            law: TorqueModel::ALL.map(|m| crate::with_torque_law!(m, L => L::constants(v))),
        }
    }

    /// Every constant mapped by `f` (e.g. rounded to another precision).
    pub fn map<S>(&self, f: impl Fn(R) -> S) -> Coeffs<S> {
        Coeffs {
            inv_j: f(self.inv_j),
            beta: f(self.beta),
            c: f(self.c),
            gamma: f(self.gamma),
            mc: f(self.mc),
            ms_minus_mc: f(self.ms_minus_mc),
            inv_vs: f(self.inv_vs),
            chi: f(self.chi),
            law: self.law.map(|l| l.map(&f)),
        }
    }
}

/// θ'' at (θ, ω) with coil current `i`: one sincos per call.
#[inline(always)]
pub fn acceleration<R: Real, L: TorqueLaw>(co: &Coeffs<R>, theta: R, omega: R, i: R) -> R {
    let (sin, cos) = theta.sin_cos();
    let drive = i * L::per_amp(co, theta, sin, cos);
    let friction = stribeck(co.mc, co.ms_minus_mc, co.inv_vs, co.chi, omega);
    (drive - co.beta * omega - co.c * theta - co.gamma * sin - friction) * co.inv_j
}

/// The first-order field (θ', ω') = (ω, θ'').
#[inline(always)]
pub fn rhs<R: Real, L: TorqueLaw>(co: &Coeffs<R>, x: &[R; 2], i: R) -> [R; 2] {
    [x[1], acceleration::<R, L>(co, x[0], x[1], i)]
}

/// The field of one RK4 step: the model with the coil current at the step's three stage times.
#[derive(Clone, Copy, Debug)]
pub struct Forced<'a, R, L> {
    co: &'a Coeffs<R>,
    current: [R; 3],
    law: std::marker::PhantomData<L>,
}

impl<'a, R: Real, L: TorqueLaw> Forced<'a, R, L> {
    /// The field with currents `[start, middle, end]` of the step.
    #[inline(always)]
    pub fn new(co: &'a Coeffs<R>, current: [R; 3]) -> Self {
        Forced {
            co,
            current,
            law: std::marker::PhantomData,
        }
    }

    #[inline(always)]
    fn current(&self, stage: Stage) -> R {
        match stage {
            Stage::Start => self.current[0],
            Stage::Mid => self.current[1],
            Stage::End => self.current[2],
        }
    }
}

impl<R: Real, L: TorqueLaw> Field<R, 2> for Forced<'_, R, L> {
    #[inline(always)]
    fn eval(&self, stage: Stage, x: &[R; 2]) -> [R; 2] {
        rhs::<R, L>(self.co, x, self.current(stage))
    }
}

impl<R: Real, L: TorqueLaw> Field<R, 4> for Forced<'_, R, L> {
    #[inline(always)]
    fn eval(&self, stage: Stage, x: &[R; 4]) -> [R; 4] {
        rhs_with_tangent::<R, L>(self.co, x, self.current(stage))
    }
}

/// θ'' and its first derivatives at one state: what the variational equations need.
#[derive(Clone, Copy, Debug)]
pub struct Linearised<R> {
    /// θ''.
    pub acc: R,
    /// ∂θ''/∂θ.
    pub d_theta: R,
    /// ∂θ''/∂ω.
    pub d_omega: R,
    /// g(θ)/J: ∂θ''/∂i, the acceleration per ampere of coil current.
    pub per_amp: R,
}

/// θ'' at (θ, ω) with coil current `i`, and its derivatives in θ, ω and i.
#[inline(always)]
pub fn linearised<R: Real, L: TorqueLaw>(
    co: &Coeffs<R>,
    theta: R,
    omega: R,
    i: R,
) -> Linearised<R> {
    let (sin, cos) = theta.sin_cos();
    let (g, g_slope) = L::per_amp_and_slope(co, theta, sin, cos);
    let e = exp_decay(-(omega * omega) * co.inv_vs);
    let th = (co.chi * omega).tanh();
    let level = co.mc + co.ms_minus_mc * e;
    let friction = level * th;
    let friction_slope = co.ms_minus_mc * e * (R::from_f64(-2.0) * omega * co.inv_vs) * th
        + level * co.chi * (R::from_f64(1.0) - th * th);
    Linearised {
        acc: (i * g - co.beta * omega - co.c * theta - co.gamma * sin - friction) * co.inv_j,
        d_theta: (i * g_slope - co.c - co.gamma * cos) * co.inv_j,
        d_omega: -(co.beta + friction_slope) * co.inv_j,
        per_amp: g * co.inv_j,
    }
}

/// The field extended by the variational equation: x = (θ, ω, δθ, δω) with
/// δθ' = δω, δω' = ∂θ'' /∂θ · δθ + ∂θ''/∂ω · δω (for the largest Lyapunov exponent).
#[inline(always)]
pub fn rhs_with_tangent<R: Real, L: TorqueLaw>(co: &Coeffs<R>, x: &[R; 4], i: R) -> [R; 4] {
    let l = linearised::<R, L>(co, x[0], x[1], i);
    [x[1], l.acc, x[3], l.d_theta * x[2] + l.d_omega * x[3]]
}

/// Mechanical energy E = ½Jω² + ½Cθ² − γ cos θ (J·s⁰ in N·m), conserved without friction or current.
pub fn energy(p: &Params, theta: f64, omega: f64) -> f64 {
    0.5 * p.j * omega * omega + 0.5 * p.c * theta * theta - p.gamma * theta.cos()
}
