//! Levenberg–Marquardt on the normal equations, knowing nothing of the pendulum: a problem gives
//! the cost ½‖r‖², JᵀJ and Jᵀr at a point (or `None` where it cannot be evaluated: a trial is then
//! refused like one that raises the cost); the driver damps with Marquardt's scaling (the largest
//! diagonal of JᵀJ met so far, as MINPACK), updates the damping by Nielsen's rule, and says why
//! it stopped.

use nalgebra::{DMatrix, DVector};

/// The linearised problem at one point.
#[derive(Clone, Debug)]
pub struct Linear {
    /// ½‖r‖².
    pub cost: f64,
    /// JᵀJ.
    pub jtj: DMatrix<f64>,
    /// Jᵀr.
    pub jtr: DVector<f64>,
}

/// A nonlinear least-squares problem.
pub trait Problem {
    /// The linearisation at `z`, `None` where the residuals cannot be computed.
    fn linearise(&self, z: &DVector<f64>) -> Option<Linear>;
}

/// When to stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Most iterations (linear solves).
    pub max_iterations: u32,
    /// Stop when every column of J is within this cosine of orthogonal to r.
    pub gradient: f64,
    /// Stop when an accepted step lowers the cost by less than this fraction of it.
    pub cost: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iterations: 60,
            gradient: 1e-10,
            cost: 1e-12,
        }
    }
}

/// Why the iteration stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The gradient test passed (converged).
    Gradient,
    /// The cost stopped falling (converged).
    Cost,
    /// No step the damping allows lowers the cost (converged to round-off, or stuck).
    Damping,
    /// The iteration limit was reached (not converged).
    MaxIterations,
    /// The caller asked to stop (not converged).
    Interrupted,
}

impl Stop {
    /// Its name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Stop::Gradient => "gradient",
            Stop::Cost => "cost",
            Stop::Damping => "damping",
            Stop::MaxIterations => "max_iterations",
            Stop::Interrupted => "interrupted",
        }
    }

    /// Whether the stop is a convergence.
    pub fn converged(self) -> bool {
        matches!(self, Stop::Gradient | Stop::Cost | Stop::Damping)
    }
}

/// Where the iteration ended.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The last accepted point.
    pub z: DVector<f64>,
    /// The linearisation there.
    pub at: Linear,
    /// Iterations (linear solves) done.
    pub iterations: u32,
    /// Evaluations of the problem, the start included.
    pub evaluations: u32,
    /// Why it stopped.
    pub stop: Stop,
    /// The cost after each accepted step, the start first.
    pub history: Vec<f64>,
}

/// Minimises from `z0`; `proceed(iteration, cost)` is asked after each iteration and stops the
/// run when it says `false`. `None` when the start cannot be evaluated.
pub fn minimise(
    problem: &dyn Problem,
    z0: DVector<f64>,
    settings: &Settings,
    mut proceed: impl FnMut(u32, f64) -> bool,
) -> Option<Outcome> {
    let mut at = problem.linearise(&z0)?;
    let mut z = z0;
    let n = z.len();
    let mut scale = DVector::from_fn(n, |i, _| at.jtj[(i, i)]);
    let max_diag = scale.max().max(f64::MIN_POSITIVE);
    let mut lambda = 1e-3;
    let mut nu = 2.0;
    let mut history = vec![at.cost];
    let mut evaluations = 1;
    for iteration in 1..=settings.max_iterations {
        if gradient_cosine(&at) <= settings.gradient {
            return Some(done(
                z,
                at,
                iteration - 1,
                evaluations,
                Stop::Gradient,
                history,
            ));
        }
        for i in 0..n {
            scale[i] = scale[i].max(at.jtj[(i, i)]).max(1e-14 * max_diag);
        }
        let mut accepted = false;
        while !accepted {
            let mut m = at.jtj.clone();
            for i in 0..n {
                m[(i, i)] += lambda * scale[i];
            }
            let Some(chol) = m.cholesky() else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > 1e16 {
                    return Some(done(z, at, iteration, evaluations, Stop::Damping, history));
                }
                continue;
            };
            let step = -chol.solve(&at.jtr);
            let predicted = 0.5 * step.dot(&(scale.component_mul(&step) * lambda - &at.jtr));
            if predicted.is_nan() || predicted <= 1e-15 * at.cost {
                return Some(done(z, at, iteration, evaluations, Stop::Damping, history));
            }
            let trial_z = &z + &step;
            evaluations += 1;
            let trial = problem.linearise(&trial_z).filter(|t| t.cost.is_finite());
            let rho = trial
                .as_ref()
                .map_or(f64::NEG_INFINITY, |t| (at.cost - t.cost) / predicted);
            if rho > 0.0 {
                let trial = trial.expect("rho > 0 only with a trial");
                let fall = at.cost - trial.cost;
                let old = at.cost;
                z = trial_z;
                at = trial;
                history.push(at.cost);
                lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                accepted = true;
                if fall <= settings.cost * old {
                    return Some(done(z, at, iteration, evaluations, Stop::Cost, history));
                }
            } else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > 1e16 {
                    return Some(done(z, at, iteration, evaluations, Stop::Damping, history));
                }
            }
        }
        if !proceed(iteration, at.cost) {
            return Some(done(
                z,
                at,
                iteration,
                evaluations,
                Stop::Interrupted,
                history,
            ));
        }
    }
    let it = settings.max_iterations;
    Some(done(z, at, it, evaluations, Stop::MaxIterations, history))
}

fn done(
    z: DVector<f64>,
    at: Linear,
    iterations: u32,
    evaluations: u32,
    stop: Stop,
    history: Vec<f64>,
) -> Outcome {
    Outcome {
        z,
        at,
        iterations,
        evaluations,
        stop,
        history,
    }
}

/// The largest |cos| between a column of J and r: |Jᵢᵀr| / (‖Jᵢ‖ ‖r‖).
fn gradient_cosine(at: &Linear) -> f64 {
    let r = (2.0 * at.cost).sqrt();
    (0..at.jtr.len())
        .map(|i| {
            let c = at.jtj[(i, i)].sqrt() * r;
            if c > 0.0 {
                at.jtr[i].abs() / c
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10 (y − x²), 1 − x).
    struct Rosenbrock;

    impl Problem for Rosenbrock {
        fn linearise(&self, z: &DVector<f64>) -> Option<Linear> {
            let (x, y) = (z[0], z[1]);
            let r = DVector::from_vec(vec![10.0 * (y - x * x), 1.0 - x]);
            let j = DMatrix::from_row_slice(2, 2, &[-20.0 * x, 10.0, -1.0, 0.0]);
            Some(Linear {
                cost: 0.5 * r.norm_squared(),
                jtj: j.transpose() * &j,
                jtr: j.transpose() * r,
            })
        }
    }

    #[test]
    fn finds_the_rosenbrock_minimum_and_says_it_converged() {
        let out = minimise(
            &Rosenbrock,
            DVector::from_vec(vec![-1.2, 1.0]),
            &Settings::default(),
            |_, _| true,
        )
        .unwrap();
        assert!(out.stop.converged(), "{:?}", out.stop);
        assert!(
            (out.z[0] - 1.0).abs() < 1e-8 && (out.z[1] - 1.0).abs() < 1e-8,
            "{}",
            out.z
        );
        assert!(out.history.windows(2).all(|w| w[1] <= w[0]));
        let stopped = minimise(
            &Rosenbrock,
            DVector::from_vec(vec![-1.2, 1.0]),
            &Settings::default(),
            |_, _| false,
        )
        .unwrap();
        assert_eq!(stopped.stop, Stop::Interrupted);
    }
}
