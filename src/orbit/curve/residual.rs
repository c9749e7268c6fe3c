//! The extended residual of a codimension-one curve for the generic driver: unknowns
//! u = (θ, ω, f, I_m), equations G(u) = (P^p(x) − x, φ(M)) with φ the kind's test function
//! (det(M − I) for a fold, det(M + I) for a period doubling, det M − 1 for a Neimark–Sacker
//! point), N steps per period fixed.
//!
//! The last equation is φ(M) itself: its size is |μ_c ∓ 1| times |μ_other ∓ 1|, so a small residual
//! means a critical multiplier close to ±1 however large M's entries are.
//! The first two Jacobian rows are [M − I | ∂P^p/∂f | ∂P^p/∂I_m] from the variational equations.
//! The last, ∂φ/∂u_j = ∓tr ∂M/∂u_j + ∂det M/∂u_j, needs ∂M/∂u: the same RK4 run on dual numbers
//! gives it exactly for the discrete map ([`flow_with_derivatives`]), so Newton converges
//! quadratically. (Central differences of M, whose entries reach 10^3–10^5 and curve strongly, had a
//! 2 % error in this row: the corrector went linear and the curve crawled.) The same ∂M/∂x gives the
//! fold's quadratic normal-form coefficient (the cusp test, [`super::codim2`]).

use super::super::continuation::{Evaluation, Point, Residual};
use super::super::error::OrbitError;
use super::super::monodromy::flow_with_derivatives;
use super::super::shooting::least_period_of;
use super::super::strobe::{Parameter, Strobe};
use super::super::BifurcationKind;
use super::codim2;
use nalgebra::{DMatrix, DVector, Matrix2};
use std::sync::atomic::{AtomicU64, Ordering};

/// Index of the unknown f in u.
pub const U_F: usize = 2;
/// Index of the unknown I_m in u.
pub const U_IM: usize = 3;

/// What the driver keeps of a point of a curve.
#[derive(Clone, Debug)]
pub struct CurveAux {
    /// The monodromy matrix M = ∂P^p/∂x.
    pub m: Matrix2<f64>,
    /// det M, accurate where M's entries are large ([`super::super::monodromy::Flow::det`]).
    pub det: f64,
    /// ∂M/∂θ, ∂M/∂ω, ∂M/∂f, ∂M/∂I_m (exact for the discrete map).
    pub dm: [Matrix2<f64>; 4],
    /// The p Poincaré points (filled for accepted and located points).
    pub cycle: Vec<[f64; 2]>,
}

/// The start a closed loop returns to: scaled unknowns and unit tangent there.
#[derive(Clone, Debug)]
pub struct Closing {
    /// The start, scaled.
    pub v0: DVector<f64>,
    /// Its unit tangent, scaled.
    pub t0: DVector<f64>,
}

/// Why a closed curve ends.
pub const CLOSED: &str = "closed loop: the curve returns to its start";
/// Scaled distance from the start's normal line inside which the closing test changes sign.
pub const CLOSING_RADIUS: f64 = 0.1;
/// A located return to the start's hyperplane closer than this (scaled) closes the loop.
pub const CLOSING_TOL: f64 = 1e-5;

/// The curve of codimension-one points of `kind` of period-`period` orbits of `map` (its f and
/// I_m are replaced by the unknowns; its N stays).
#[derive(Debug)]
pub struct CodimOne {
    /// The map (model, current kind and duty, parameter set, N).
    pub map: Strobe,
    /// Fold, period doubling or Neimark–Sacker.
    pub kind: BifurcationKind,
    /// The period p.
    pub period: usize,
    /// Scales of the unknowns (θ, ω, f, I_m), as the driver's.
    pub scale: [f64; 4],
    /// Points closer than this are the same (least-period check), rad and rad/s.
    pub same_point: f64,
    /// The start, for the closed-loop test (none: the test is idle).
    pub closing: Option<Closing>,
    /// RK4 steps integrated so far (state and tangents: one per step of the extended system).
    pub steps: AtomicU64,
}

impl CodimOne {
    /// The residual of `kind` (fold, period doubling, Neimark–Sacker) for period-`period` orbits of
    /// `map`; refuses a branch point (no generic curve of its own).
    pub fn new(
        map: Strobe,
        kind: BifurcationKind,
        period: usize,
        same_point: f64,
    ) -> Result<Self, OrbitError> {
        if kind == BifurcationKind::BranchPoint {
            return Err(OrbitError::Invalid(
                "a branch point has no generic two-parameter curve: expected a fold, a period doubling or a Neimark-Sacker point".into(),
            ));
        }
        if period == 0 {
            return Err(OrbitError::Invalid(
                "period 0 is invalid: expected a whole number of forcing periods >= 1".into(),
            ));
        }
        let scale = [1.0, 2.0 * std::f64::consts::PI * map.f, 1.0, 1.0];
        Ok(CodimOne {
            map,
            kind,
            period,
            scale,
            same_point,
            closing: None,
            steps: AtomicU64::new(0),
        })
    }

    /// The map at unknowns u.
    pub fn map_at(&self, u: &DVector<f64>) -> Strobe {
        self.map
            .with(Parameter::F, u[U_F])
            .with(Parameter::Im, u[U_IM])
    }

    /// The kind's test function of M given tr M and det M: det(M ∓ I) = 1 ∓ tr M + det M, or
    /// det M − 1 (from the accurate det, not from M's entries).
    pub fn phi(&self, tr: f64, det: f64) -> f64 {
        match self.kind {
            BifurcationKind::PeriodDoubling => 1.0 + tr + det,
            BifurcationKind::NeimarkSacker => det - 1.0,
            _ => 1.0 - tr + det,
        }
    }

    /// ∂φ/∂u_j given ∂M/∂u_j and ∂det M/∂u_j.
    fn dphi(&self, dm: &Matrix2<f64>, ddet: f64) -> f64 {
        match self.kind {
            BifurcationKind::PeriodDoubling => dm.trace() + ddet,
            BifurcationKind::NeimarkSacker => ddet,
            _ => -dm.trace() + ddet,
        }
    }

    fn count(&self, flows: u64) {
        let per = self.period as u64 * self.map.n.get() as u64;
        self.steps.fetch_add(flows * per, Ordering::Relaxed);
    }

    /// The state part (rad, rad/s) of a tangent in scaled coordinates.
    pub fn state_tangent(&self, tangent: &DVector<f64>) -> [f64; 2] {
        [tangent[0] * self.scale[0], tangent[1] * self.scale[1]]
    }

    /// The closed-loop test: the signed distance from the start's hyperplane near the start's
    /// normal line, its absolute value elsewhere (so only a return near the start changes sign).
    fn closing_test(&self, u: &DVector<f64>) -> f64 {
        let Some(c) = &self.closing else {
            return 0.0;
        };
        let v = DVector::from_iterator(4, (0..4).map(|i| u[i] / self.scale[i]));
        let d = v - &c.v0;
        if d.norm() < 1e-9 {
            // The start itself (round-off would give it a random sign).
            return 0.0;
        }
        let along = d.dot(&c.t0);
        let across = (&d - &c.t0 * along).norm();
        if across < CLOSING_RADIUS {
            along
        } else {
            along.abs()
        }
    }
}

impl Residual for CodimOne {
    type Aux = CurveAux;

    fn unknowns(&self) -> usize {
        4
    }

    fn eval(&self, u: &DVector<f64>) -> Result<Evaluation<CurveAux>, OrbitError> {
        let map = self.map_at(u);
        map.validate()?;
        let (fl, dm, ddet) = flow_with_derivatives(&map, [u[0], u[1]], self.period)
            .ok_or(OrbitError::Diverged { iteration: 0 })?;
        self.count(1);
        let m = fl.m;
        // φ itself, not rescaled: it is (μ_c ∓ 1)(μ_other ∓ 1), so |φ| < tol pins the critical
        // multiplier to about tol (divided by 1 + ‖M‖², a strongly non-normal M with entries of
        // 10^4 let points 0.07 off the curve pass). From tr M and the product-of-steps det M,
        // its round-off is ε‖M‖, not the ε‖M‖² of (m00 ∓ 1)(m11 ∓ 1) − m01 m10.
        let phi = self.phi(m.trace(), fl.det);
        let g = [0, 1, 2, 3].map(|j| self.dphi(&dm[j], ddet[j]));
        Ok(Evaluation {
            value: DVector::from_column_slice(&[fl.x[0] - u[0], fl.x[1] - u[1], phi]),
            jacobian: DMatrix::from_row_slice(
                3,
                4,
                &[
                    m[(0, 0)] - 1.0,
                    m[(0, 1)],
                    fl.d_f[0],
                    fl.d_im[0],
                    m[(1, 0)],
                    m[(1, 1)] - 1.0,
                    fl.d_f[1],
                    fl.d_im[1],
                    g[0],
                    g[1],
                    g[2],
                    g[3],
                ],
            ),
            aux: CurveAux {
                m,
                det: fl.det,
                dm,
                cycle: Vec::new(),
            },
        })
    }

    fn tests(&self, u: &DVector<f64>, tangent: &DVector<f64>, aux: &CurveAux) -> Vec<f64> {
        let mut t = vec![self.closing_test(u)];
        t.extend(codim2::tests(self.kind, aux, self.state_tangent(tangent)));
        t
    }

    fn accept(&self, u: &DVector<f64>, aux: &mut CurveAux) -> Option<String> {
        let map = self.map_at(u);
        let Some(cycle) = map.points([u[0], u[1]], self.period) else {
            return Some("the orbit diverged".into());
        };
        self.count(self.period as u64);
        let least = least_period_of(&cycle, self.same_point);
        aux.cycle = cycle;
        (least < self.period).then(|| {
            format!(
                "the orbit's least period drops to {least}: beyond lies a curve of period-{least} orbits"
            )
        })
    }

    fn stop_at_event(
        &self,
        test: usize,
        _a: &Point<CurveAux>,
        _b: &Point<CurveAux>,
        at: &Point<CurveAux>,
    ) -> Option<String> {
        if test == 0 {
            let c = self.closing.as_ref()?;
            let v = DVector::from_iterator(4, (0..4).map(|i| at.u[i] / self.scale[i]));
            return ((v - &c.v0).norm() < CLOSING_TOL && at.s > CLOSING_RADIUS)
                .then(|| CLOSED.to_string());
        }
        codim2::ends_curve(self.kind, test - 1)
    }
}
