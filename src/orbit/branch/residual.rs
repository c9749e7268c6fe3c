//! The periodic-orbit residual of a branch for the generic driver: unknowns u = (θ, ω, λ),
//! G(u) = P^p(x; λ) − x with Jacobian [M − I | ∂P^p/∂λ] from the variational equations, and the
//! test functions whose sign changes are the branch's events.

use super::super::continuation::{Evaluation, Point, Residual, Settings};
use super::super::error::OrbitError;
use super::super::floquet::test_functions;
use super::super::monodromy::flow;
use super::super::settings::ContinuationSettings;
use super::super::shooting::least_period_of;
use super::super::strobe::{Parameter, Strobe};
use nalgebra::{DMatrix, DVector, Matrix2};

/// Index of the turning-point test (the tangent's λ component).
pub const TEST_TURN: usize = 0;
/// Index of det(M − I).
pub const TEST_FOLD: usize = 1;
/// Index of det(M + I).
pub const TEST_PD: usize = 2;
/// Index of det M − 1.
pub const TEST_NS: usize = 3;

/// What the driver keeps of a point on a periodic-orbit branch.
#[derive(Clone, Debug)]
pub struct OrbitAux {
    /// The monodromy matrix.
    pub m: Matrix2<f64>,
    /// The Poincaré points (filled for accepted and located points).
    pub points: Vec<[f64; 2]>,
    /// θm, rad.
    pub theta_m: f64,
    /// Mean θ, rad.
    pub mean_theta: f64,
    /// The least period of the points.
    pub least: usize,
}

/// The periodic-orbit residual of period `period` in parameter `axis`, the rest of `map` fixed.
#[derive(Clone, Debug)]
pub struct PeriodicOrbits {
    /// The map (its `axis` value is replaced by the unknown λ).
    pub map: Strobe,
    /// The continuation parameter.
    pub axis: Parameter,
    /// The period p.
    pub period: usize,
    /// Points closer than this are the same (least-period check), rad and rad/s.
    pub same_point: f64,
}

impl PeriodicOrbits {
    /// The map at unknowns u.
    pub fn map_at(&self, u: &DVector<f64>) -> Strobe {
        self.map.with(self.axis, u[2])
    }
}

impl Residual for PeriodicOrbits {
    type Aux = OrbitAux;

    fn unknowns(&self) -> usize {
        3
    }

    fn eval(&self, u: &DVector<f64>) -> Result<Evaluation<OrbitAux>, OrbitError> {
        let map = self.map_at(u);
        map.validate()?;
        let fl =
            flow(&map, [u[0], u[1]], self.period).ok_or(OrbitError::Diverged { iteration: 0 })?;
        let d = match self.axis {
            Parameter::Im => fl.d_im,
            Parameter::F => fl.d_f,
        };
        let m = fl.m;
        Ok(Evaluation {
            value: DVector::from_column_slice(&[fl.x[0] - u[0], fl.x[1] - u[1]]),
            jacobian: DMatrix::from_row_slice(
                2,
                3,
                &[
                    m[(0, 0)] - 1.0,
                    m[(0, 1)],
                    d[0],
                    m[(1, 0)],
                    m[(1, 1)] - 1.0,
                    d[1],
                ],
            ),
            aux: OrbitAux {
                m,
                points: Vec::new(),
                theta_m: f64::NAN,
                mean_theta: f64::NAN,
                least: self.period,
            },
        })
    }

    fn stop_at_event(
        &self,
        test: usize,
        a: &Point<OrbitAux>,
        b: &Point<OrbitAux>,
        _at: &Point<OrbitAux>,
    ) -> Option<String> {
        // A turn without a fold: the branch reaches a branch point along a side branch (a
        // pitchfork's, or a period-2p branch coming back to its period-p parent); beyond it lies
        // the mirror image or the same orbit shifted by p, so the branch ends here.
        (test == TEST_TURN && a.tests[TEST_FOLD] * b.tests[TEST_FOLD] > 0.0)
            .then(|| "the branch turns at a branch point (no fold)".to_string())
    }

    fn tests(&self, _u: &DVector<f64>, tangent: &DVector<f64>, aux: &OrbitAux) -> Vec<f64> {
        let [fold, pd, ns] = test_functions(&aux.m);
        vec![tangent[2], fold, pd, ns]
    }

    fn accept(&self, u: &DVector<f64>, aux: &mut OrbitAux) -> Option<String> {
        let map = self.map_at(u);
        let Some(points) = map.points([u[0], u[1]], self.period) else {
            return Some("the orbit diverged".into());
        };
        aux.least = least_period_of(&points, self.same_point);
        let (theta_m, mean) = map.amplitude_and_mean([u[0], u[1]], self.period);
        aux.points = points;
        aux.theta_m = theta_m;
        aux.mean_theta = mean;
        (aux.least < self.period).then(|| {
            format!(
                "the orbit's least period drops to {}: the branch meets the period-{} branch at its period doubling",
                aux.least, aux.least
            )
        })
    }
}

/// The scales of the unknowns (θ, ω, λ) of a branch from `map`: 1 rad, 2πf rad/s, 1 A or Hz.
pub fn scale_of(map: &Strobe) -> [f64; 3] {
    [1.0, 2.0 * std::f64::consts::PI * map.f, 1.0]
}

/// The driver settings for a periodic-orbit branch over the parameter range `range` from `map`.
pub fn driver_settings(map: &Strobe, range: (f64, f64), s: &ContinuationSettings) -> Settings {
    let free = (f64::NEG_INFINITY, f64::INFINITY);
    s.driver(
        scale_of(map).to_vec(),
        vec![free, free, range],
        &[false, false, true],
    )
}
