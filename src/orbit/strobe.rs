//! The stroboscopic map P of the forced pendulum at one parameter point: x_{n+1} = P(x_n), the
//! state at t = (n + 1)T from the state at t = nT, integrated by the RK4 of every other product with
//! N steps per period (the square current switching on step boundaries).

use super::error::OrbitError;
use crate::integrate::StepsPerPeriod;
use crate::job::plan::{OMEGA_BOUND, THETA_BOUND};
use crate::model::{Coeffs, Current, CurrentKind, Driven, Params, TorqueLaw, TorqueModel};
use crate::with_torque_law;
use serde::{Deserialize, Serialize};

/// A continuation parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Parameter {
    /// The current amplitude I_m, A.
    Im,
    /// The forcing frequency f, Hz (with N fixed, so the step T/N varies smoothly with f).
    F,
}

impl Parameter {
    /// The other one of the two (the fixed parameter of a continuation along `self`).
    pub fn other(self) -> Parameter {
        match self {
            Parameter::Im => Parameter::F,
            Parameter::F => Parameter::Im,
        }
    }

    /// The unit of its values (`A`, `Hz`).
    pub fn unit(self) -> &'static str {
        match self {
            Parameter::Im => "A",
            Parameter::F => "Hz",
        }
    }

    /// The name used in files (`im`, `f`).
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Im => "im",
            Parameter::F => "f",
        }
    }

    /// The axis label with unit.
    pub fn label(self) -> &'static str {
        match self {
            Parameter::Im => "I_m (A)",
            Parameter::F => "f (Hz)",
        }
    }
}

/// The stroboscopic map at one point of the parameter plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Strobe {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// The coil current (kind, amplitude I_m, duty).
    pub current: Current,
    /// Forcing frequency f, Hz.
    pub f: f64,
    /// Steps per period.
    pub n: StepsPerPeriod,
}

/// Whether a state is finite and within the runaway bounds the engines use.
pub fn is_sane(x: &[f64; 2]) -> bool {
    x[0].abs() <= THETA_BOUND && x[1].abs() <= OMEGA_BOUND
}

impl Strobe {
    /// The map for `current` at frequency `f` with `n` steps per period; refuses what has no
    /// forcing period (f not finite and positive, a constant current, a bad duty or amplitude).
    pub fn new(
        params: Params,
        model: TorqueModel,
        current: Current,
        f: f64,
        n: StepsPerPeriod,
    ) -> Result<Self, OrbitError> {
        let s = Strobe {
            params,
            model,
            current,
            f,
            n,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks that the map is a periodically forced problem.
    pub fn validate(&self) -> Result<(), OrbitError> {
        if !(self.f.is_finite() && self.f > 0.0) {
            return Err(OrbitError::Invalid(format!(
                "frequency f = {} Hz is invalid: expected a finite f > 0",
                crate::io::text::num(self.f)
            )));
        }
        if self.current.kind == CurrentKind::Dc {
            return Err(OrbitError::Invalid(
                "a constant (dc) current has no forcing period: expected sine or square".into(),
            ));
        }
        if !self.current.amplitude.is_finite() {
            return Err(OrbitError::Invalid(format!(
                "current amplitude I_m = {} A is invalid: expected a finite number",
                crate::io::text::num(self.current.amplitude)
            )));
        }
        if !(self.current.duty > 0.0 && self.current.duty < 1.0) {
            return Err(OrbitError::Invalid(format!(
                "duty {} is invalid: expected a fraction in (0, 1)",
                self.current.duty
            )));
        }
        Ok(())
    }

    /// The value of parameter `p` here.
    pub fn get(&self, p: Parameter) -> f64 {
        match p {
            Parameter::Im => self.current.amplitude,
            Parameter::F => self.f,
        }
    }

    /// The same map with parameter `p` set to `value` (N unchanged).
    pub fn with(&self, p: Parameter, value: f64) -> Strobe {
        let mut s = self.clone();
        match p {
            Parameter::Im => s.current.amplitude = value,
            Parameter::F => s.f = value,
        }
        s
    }

    /// The forcing period T = 1/f, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.f
    }

    /// The RK4 step T/N, s.
    pub fn step_s(&self) -> f64 {
        self.n.step(self.f)
    }

    /// P^periods(x), or `None` when the state diverges on the way.
    pub fn iterate(&self, x: [f64; 2], periods: usize) -> Option<[f64; 2]> {
        with_torque_law!(self.model, L => {
            let sys = self.driven::<L>();
            let mut x = x;
            for _ in 0..periods {
                x = sys.periods(x, 1);
                if !is_sane(&x) {
                    return None;
                }
            }
            Some(x)
        })
    }

    /// The p Poincaré points x_0 = x, x_k = P^k(x), k < p (`None` when the state diverges).
    pub fn points(&self, x: [f64; 2], p: usize) -> Option<Vec<[f64; 2]>> {
        let mut out = Vec::with_capacity(p);
        let mut y = x;
        for k in 0..p {
            if k > 0 {
                y = self.iterate(y, 1)?;
            }
            out.push(y);
        }
        Some(out)
    }

    /// The states every `stride` steps over `periods` periods from x (for phase portraits),
    /// ending with the state after the last period.
    pub fn trajectory(&self, x: [f64; 2], periods: usize, stride: u32) -> Vec<[f64; 2]> {
        with_torque_law!(self.model, L => {
            let sys = self.driven::<L>();
            let stride = stride.max(1);
            let mut out = vec![x];
            let mut y = x;
            for _ in 0..periods {
                for k in 0..self.n.get() {
                    y = sys.step(&y, k);
                    if (k + 1) % stride == 0 {
                        out.push(y);
                    }
                }
            }
            out
        })
    }

    /// θm = (max θ − min θ)/2 and mean θ over `periods` periods from x, over the states at the start
    /// of every step (the engines' record convention).
    pub fn amplitude_and_mean(&self, x: [f64; 2], periods: usize) -> (f64, f64) {
        with_torque_law!(self.model, L => {
            let sys = self.driven::<L>();
            let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            let mut y = x;
            for _ in 0..periods {
                let mut period_sum = 0.0;
                for k in 0..self.n.get() {
                    lo = lo.min(y[0]);
                    hi = hi.max(y[0]);
                    period_sum += y[0];
                    y = sys.step(&y, k);
                }
                sum += period_sum / self.n.get() as f64;
            }
            (0.5 * (hi - lo), sum / periods.max(1) as f64)
        })
    }

    fn driven<L: TorqueLaw>(&self) -> Driven<f64, L> {
        Driven::new(Coeffs::new(&self.params), self.current, self.f, self.n)
    }
}
