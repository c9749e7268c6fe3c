//! Tracing one curve from a seed: the seed is corrected onto the curve with its fixed parameter
//! held (so it reproduces the one-parameter point), then the generic driver follows the curve
//! both ways from there (N fixed) until the box, a closed loop (it comes back to its start; then
//! it is traced one way only), the least-period check, or an orbit that stops converging; the two
//! runs are joined into one list of points ordered along the curve, with the located
//! codimension-two points inserted.

use super::super::continuation::{self, correct, Constraint, End, Run, Settings};
use super::super::error::OrbitError;
use super::super::floquet::{eigenvalues_of, Multiplier};
use super::super::settings::ContinuationSettings;
use super::super::strobe::{Parameter, Strobe};
use super::super::BifurcationKind;
use super::codim2::{self, Codim2Kind};
use super::residual::{Closing, CodimOne, CurveAux, CLOSED, U_F, U_IM};
use crate::io::text::num;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::sync::atomic::Ordering;

/// The rectangle of the (f, I_m) plane a curve stays in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamBox {
    /// f range, Hz.
    pub f: (f64, f64),
    /// I_m range, A.
    pub im: (f64, f64),
}

impl ParamBox {
    /// Checks that the box is finite, ordered and physical (f > 0, I_m ≥ 0).
    pub fn validate(&self) -> Result<(), OrbitError> {
        let ok = |(lo, hi): (f64, f64)| lo.is_finite() && hi.is_finite() && lo < hi;
        if !(ok(self.f) && ok(self.im) && self.f.0 > 0.0 && self.im.0 >= 0.0) {
            return Err(OrbitError::Invalid(format!(
                "box f {}..{} Hz, I_m {}..{} A is invalid: expected finite ranges MIN < MAX with f > 0 and I_m >= 0",
                self.f.0, self.f.1, self.im.0, self.im.1
            )));
        }
        Ok(())
    }

    /// Whether (f, I_m) lies in the box (edges included).
    pub fn contains(&self, f: f64, im: f64) -> bool {
        (self.f.0..=self.f.1).contains(&f) && (self.im.0..=self.im.1).contains(&im)
    }
}

/// Where a curve starts: a codimension-one point found in one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Seed {
    /// Fold, period doubling or Neimark–Sacker.
    pub kind: BifurcationKind,
    /// The period of the orbit with the critical multiplier.
    pub period: usize,
    /// The map at the seed's (f, I_m), with the run's N.
    pub map: Strobe,
    /// A Poincaré point (θ, ω) of the orbit there, rad and rad/s.
    pub state: [f64; 2],
    /// The parameter held fixed while the point was found (held again to put it on the curve).
    pub fixed: Parameter,
    /// Where it comes from (for curves.json).
    pub origin: String,
}

/// One point of a curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// f, Hz.
    pub f: f64,
    /// I_m, A.
    pub im: f64,
    /// θ of the Poincaré point continued, rad.
    pub theta: f64,
    /// ω of it, rad/s.
    pub omega: f64,
    /// Both multipliers, largest modulus first.
    pub multipliers: [Multiplier; 2],
    /// The p Poincaré points x_k = P^k(x_0).
    pub cycle: Vec<[f64; 2]>,
    /// Scaled arclength from the seed (negative on the part traced first backwards).
    pub s: f64,
}

/// A codimension-two point on a curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Codim2Point {
    /// What it is.
    pub kind: Codim2Kind,
    /// f, Hz.
    pub f: f64,
    /// I_m, A.
    pub im: f64,
    /// Its index in the curve's points.
    pub point: usize,
}

/// A seed of a curve: where it came from and whether it was the one traced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedRecord {
    /// Where the seed comes from.
    pub origin: String,
    /// f, Hz.
    pub f: f64,
    /// I_m, A.
    pub im: f64,
    /// θ, rad.
    pub theta: f64,
    /// ω, rad/s.
    pub omega: f64,
    /// The seed's orbit is the mirror image (θ, ω) → (−θ, −ω) of the curve's (the same curve in
    /// the plane).
    pub mirror: bool,
    /// The curve was traced from this seed (the others were merged into it).
    pub traced: bool,
}

/// A traced curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Index in the result.
    pub id: usize,
    /// Fold, period doubling or Neimark–Sacker.
    pub kind: BifurcationKind,
    /// The period of the orbit with the critical multiplier.
    pub period: usize,
    /// The map it was traced with (model, current, parameter set, N; f and I_m of the seed).
    pub map: Strobe,
    /// Its points, in order along it.
    pub points: Vec<CurvePoint>,
    /// It returns to its start (traced one way, the last point next to the first).
    pub closed: bool,
    /// Why it ends at its first and at its last point.
    pub ends: [String; 2],
    /// Codimension-two points on it.
    pub codim2: Vec<Codim2Point>,
    /// Its seeds.
    pub seeds: Vec<SeedRecord>,
    /// Map boundary cell pairs it explains (its seeds and the pairs it crosses; map seeds only).
    pub cell_pairs: usize,
    /// RK4 steps its continuation integrated.
    pub steps: u64,
}

fn driver_settings(problem: &CodimOne, bx: &ParamBox, s: &ContinuationSettings) -> Settings {
    let free = (f64::NEG_INFINITY, f64::INFINITY);
    s.driver(
        problem.scale.to_vec(),
        vec![free, free, bx.f, bx.im],
        &[false, false, true, true],
    )
}

fn to_point(p: &continuation::Point<CurveAux>, s: f64) -> CurvePoint {
    CurvePoint {
        f: p.u[U_F],
        im: p.u[U_IM],
        theta: p.u[0],
        omega: p.u[1],
        multipliers: eigenvalues_of(p.aux.m.trace(), p.aux.det),
        cycle: p.aux.cycle.clone(),
        s,
    }
}

/// The points of a run with its codimension-two points inserted by arclength (`sign` −1 negates
/// the arclength of a backward run).
fn points_of(
    run: &Run<CurveAux>,
    problem: &CodimOne,
    sign: f64,
) -> Vec<(CurvePoint, Option<Codim2Kind>)> {
    let kind = problem.kind;
    let mut out: Vec<(CurvePoint, Option<Codim2Kind>)> = run
        .points
        .iter()
        .map(|p| (to_point(p, sign * p.s), None))
        .collect();
    for e in run.events.iter().filter(|e| e.test > 0) {
        let x = problem.state_tangent(&e.point.tangent);
        let Some(k) = codim2::confirm(kind, e.test - 1, &e.point.aux, x) else {
            continue;
        };
        if e.stop.is_some() {
            // The run ends at it: its point is the run's last.
            if let Some(last) = out.last_mut() {
                last.1 = Some(k);
            }
        } else {
            out.push((to_point(&e.point, sign * e.point.s), Some(k)));
        }
    }
    out.sort_by(|a, b| (sign * a.0.s).total_cmp(&(sign * b.0.s)));
    out
}

/// Why a run ends; where the orbit stops converging, with ‖M‖ at its last point (single shooting's
/// round-off grows with it: past ~10^5 det(M ∓ I) is known to ~1e-6 only).
fn end_text(run: &Run<CurveAux>) -> String {
    match &run.end {
        End::StepTooSmall(m) => {
            let norm = run.points.last().map_or(0.0, |p| p.aux.m.norm());
            format!("the orbit stops converging ({m}; ‖M‖ = {norm:.1e} at the last point)")
        }
        End::Bound { unknown, value } if *unknown == U_F => format!("box: f = {value} Hz"),
        End::Bound { value, .. } => format!("box: I_m = {value} A"),
        End::MaxPoints => "the most points per direction".into(),
        End::Stopped(m) => m.clone(),
    }
}

/// The unknowns of a seed.
fn start_of(seed: &Seed) -> DVector<f64> {
    DVector::from_column_slice(&[
        seed.state[0],
        seed.state[1],
        seed.map.f,
        seed.map.current.amplitude,
    ])
}

/// Traces the curve through `seed` in `bx` (see the module documentation); the curve's id is 0.
pub fn trace(seed: &Seed, bx: &ParamBox, s: &ContinuationSettings) -> Result<Curve, OrbitError> {
    bx.validate()?;
    if !bx.contains(seed.map.f, seed.map.current.amplitude) {
        return Err(OrbitError::Invalid(format!(
            "the seed at f = {} Hz, I_m = {} A lies outside the box f {}..{} Hz, I_m {}..{} A",
            num(seed.map.f),
            num(seed.map.current.amplitude),
            num(bx.f.0),
            num(bx.f.1),
            num(bx.im.0),
            num(bx.im.1)
        )));
    }
    let mut problem = CodimOne::new(
        seed.map.clone(),
        seed.kind,
        seed.period,
        s.newton.same_point,
    )?;
    let settings = driver_settings(&problem, bx, s);
    let u0 = start_of(seed);
    // Hold the seed's fixed parameter; where the curve is tangent to that line, hold the other.
    let held = [seed.fixed, seed.fixed.other()];
    let mut first = Err(OrbitError::Invalid("no start".into()));
    let mut dir = DVector::zeros(4);
    for p in held {
        dir = DVector::zeros(4);
        dir[if p == Parameter::F { U_F } else { U_IM }] = 1.0;
        let one = Settings {
            max_points: 1,
            ..settings.clone()
        };
        first = continuation::run(&problem, &u0, &dir, None, &one);
        if first.is_ok() {
            break;
        }
    }
    let first = first?;
    let start = &first.points[0];
    if let End::Stopped(reason) = &first.end {
        return Err(OrbitError::Invalid(format!(
            "the seed's orbit cannot be followed: {reason}"
        )));
    }
    let u = start.u.clone();
    problem.closing = Some(Closing {
        v0: DVector::from_iterator(4, (0..4).map(|i| u[i] / problem.scale[i])),
        t0: start.tangent.clone(),
    });
    let up = continuation::run(&problem, &u, &dir, None, &settings)?;
    let closed = matches!(&up.end, End::Stopped(r) if r == CLOSED);
    let (points, ends) = if closed {
        (
            points_of(&up, &problem, 1.0),
            [CLOSED.to_string(), CLOSED.to_string()],
        )
    } else {
        let down = continuation::run(&problem, &u, &-&dir, None, &settings)?;
        let mut all: Vec<_> = points_of(&down, &problem, -1.0).into_iter().rev().collect();
        all.pop();
        all.extend(points_of(&up, &problem, 1.0));
        (all, [end_text(&down), end_text(&up)])
    };
    let codim2 = points
        .iter()
        .enumerate()
        .filter_map(|(i, (p, k))| {
            k.map(|kind| Codim2Point {
                kind,
                f: p.f,
                im: p.im,
                point: i,
            })
        })
        .collect();
    Ok(Curve {
        id: 0,
        kind: seed.kind,
        period: seed.period,
        map: seed.map.clone(),
        points: points.into_iter().map(|(p, _)| p).collect(),
        closed,
        ends,
        codim2,
        seeds: vec![SeedRecord {
            origin: seed.origin.clone(),
            f: seed.map.f,
            im: seed.map.current.amplitude,
            theta: seed.state[0],
            omega: seed.state[1],
            mirror: false,
            traced: true,
        }],
        cell_pairs: 0,
        steps: problem.steps.load(Ordering::Relaxed),
    })
}

/// The points where `curve` crosses the line `axis` = `value`, each corrected onto the curve
/// exactly there (Newton on the curve's residual with that parameter held), in order along it.
pub fn crossings(
    curve: &Curve,
    axis: Parameter,
    value: f64,
    s: &ContinuationSettings,
) -> Vec<Result<CurvePoint, OrbitError>> {
    let problem = match CodimOne::new(
        curve.map.clone(),
        curve.kind,
        curve.period,
        s.newton.same_point,
    ) {
        Ok(p) => p,
        Err(e) => return vec![Err(e)],
    };
    let bx = ParamBox {
        f: (f64::MIN_POSITIVE, f64::MAX),
        im: (0.0, f64::MAX),
    };
    let settings = driver_settings(&problem, &bx, s);
    let (k, get): (usize, fn(&CurvePoint) -> f64) = match axis {
        Parameter::F => (U_F, |p| p.f),
        Parameter::Im => (U_IM, |p| p.im),
    };
    let mut c = DVector::zeros(4);
    c[k] = 1.0;
    let con = Constraint {
        c,
        gamma: value / problem.scale[k],
    };
    curve
        .points
        .windows(2)
        .filter(|w| (get(&w[0]) - value) * (get(&w[1]) - value) <= 0.0 && get(&w[1]) != value)
        .map(|w| {
            let near = if (get(&w[0]) - value).abs() <= (get(&w[1]) - value).abs() {
                &w[0]
            } else {
                &w[1]
            };
            let guess = DVector::from_iterator(
                4,
                [near.theta, near.omega, near.f, near.im]
                    .iter()
                    .zip(&problem.scale)
                    .map(|(u, sc)| u / sc),
            );
            let (v, e, _) = correct(&problem, &guess, &con, &settings)?;
            let u = v.component_mul(&DVector::from_column_slice(&problem.scale));
            let mut aux = e.aux;
            if let Some(reason) = continuation::Residual::accept(&problem, &u, &mut aux) {
                return Err(OrbitError::Invalid(reason));
            }
            let p = continuation::Point {
                u,
                tangent: DVector::zeros(4),
                s: near.s,
                tests: Vec::new(),
                newton: 0,
                aux,
            };
            Ok(to_point(&p, near.s))
        })
        .collect()
}
