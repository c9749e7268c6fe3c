//! Pseudo-arclength continuation of a solution curve of G(u) = 0, G: R^{n+1} → R^n, knowing nothing
//! of the physics (BifurcationKit/AUTO style).
//!
//! The problem is a [`Residual`]: G with its Jacobian, test functions whose sign changes are events,
//! and a hook that may end the curve. A periodic-orbit branch in one parameter is u = (θ, ω, λ);
//! a curve of fold or period-doubling points in two parameters is an extended residual
//! (P^p(x) − x, det(M ∓ I)) in u = (θ, ω, f, I_m), run by the same driver.
//!
//! - Unknowns are scaled by `Settings::scale` (u_i = scale_i v_i); tangents, arclength and step sizes
//!   live in the scaled coordinates v.
//! - Tangent: the solution τ of [J_v; t_prevᵀ] τ = e_{n+1}, normalised (so its orientation follows
//!   the previous tangent); at the start the initial direction borders J_v instead.
//! - Predictor v + ds·t; corrector: Newton on (G(v) = 0, t·(v − v_pred) = 0) (Keller), converged
//!   at ‖G‖ < `tol`, or after an update below 1e-10 (1 + ‖v‖) with ‖G‖ < 1e-6 (the error left is
//!   the update's square; strongly unstable orbits cannot get ‖G‖ below their round-off floor).
//! - Step control: ds grows ×1.5 (to `ds_max`) after a corrector of at most `target_newton`
//!   iterations, shrinks ×0.5 after more than one more; a failed corrector or a tangent turning by more than
//!   `max_turn` halves ds and retries; below `ds_min` the curve ends.
//! - A step whose new point the problem refuses ([`Residual::accept`] gives a reason) is halved
//!   and retried; the curve ends there only below `ds_min`.
//! - A curve leaving the box `bounds` ends exactly on it (the last corrector fixes the unknown that
//!   left at its bound).
//! - Events: every sign change of a test function between two points is located by
//!   `locate` (in `orbit/locate.rs`) to `locate_tol` in every unknown.

use super::error::OrbitError;
use super::locate::{locate, Located};
use nalgebra::{DMatrix, DVector};

/// G(u) with its Jacobian and what the problem keeps of the evaluation.
#[derive(Clone, Debug)]
pub struct Evaluation<A> {
    /// G(u), n values.
    pub value: DVector<f64>,
    /// ∂G/∂u, n × (n + 1).
    pub jacobian: DMatrix<f64>,
    /// Problem data of this evaluation (e.g. the monodromy matrix).
    pub aux: A,
}

/// A problem G(u) = 0 with one more unknown than equations.
pub trait Residual {
    /// What a problem keeps of an evaluation and of an accepted point.
    type Aux: Clone;
    /// The number of unknowns n + 1.
    fn unknowns(&self) -> usize;
    /// G and its Jacobian at u (unscaled).
    fn eval(&self, u: &DVector<f64>) -> Result<Evaluation<Self::Aux>, OrbitError>;
    /// Test functions at a converged point with unit tangent `tangent` (scaled coordinates): an
    /// event is a strict sign change of one of them between consecutive points.
    fn tests(&self, u: &DVector<f64>, tangent: &DVector<f64>, aux: &Self::Aux) -> Vec<f64>;
    /// Called once on every accepted or located point: may complete `aux` (e.g. with Poincaré
    /// points), and ends the curve there when it returns a reason.
    fn accept(&self, u: &DVector<f64>, aux: &mut Self::Aux) -> Option<String>;
    /// Whether the curve ends at the located sign change of test `test` between points `a` and
    /// `b` (located at `at`), and why.
    fn stop_at_event(
        &self,
        test: usize,
        a: &Point<Self::Aux>,
        b: &Point<Self::Aux>,
        at: &Point<Self::Aux>,
    ) -> Option<String>;
}

/// Settings of the driver.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// First step, scaled arclength.
    pub ds: f64,
    /// Smallest step: below it the curve ends.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Most points on the curve (the start included).
    pub max_points: usize,
    /// Corrector converged when ‖G‖ is below this.
    pub tol: f64,
    /// Most corrector iterations.
    pub max_newton: usize,
    /// Corrector iterations the step control aims at.
    pub target_newton: usize,
    /// Largest angle between consecutive tangents, rad.
    pub max_turn: f64,
    /// Characteristic size of each unknown (u = scale · v).
    pub scale: Vec<f64>,
    /// The box the curve stays in, per unknown (infinite for a free unknown).
    pub bounds: Vec<(f64, f64)>,
    /// Event location stops when the bracket is below this in every unknown (unscaled units).
    pub locate_tol: Vec<f64>,
    /// Most corrector solves per located event.
    pub max_locate: usize,
}

/// A converged point of the curve.
#[derive(Clone, Debug)]
pub struct Point<A> {
    /// The unknowns (unscaled).
    pub u: DVector<f64>,
    /// Unit tangent in scaled coordinates, oriented along the run.
    pub tangent: DVector<f64>,
    /// Scaled arclength from the start (along the predictors).
    pub s: f64,
    /// Test function values.
    pub tests: Vec<f64>,
    /// Corrector iterations it took.
    pub newton: usize,
    /// The problem's data.
    pub aux: A,
}

/// A located sign change of a test function.
#[derive(Clone, Debug)]
pub struct Event<A> {
    /// Which test function.
    pub test: usize,
    /// Index of the point of the run just before it.
    pub after: usize,
    /// The located point (the bracket end with the smaller |test|).
    pub point: Point<A>,
    /// Width of the final bracket in every unknown (unscaled).
    pub bracket: Vec<f64>,
    /// Whether the bracket reached `locate_tol` (false: the corrector failed inside it, or
    /// `max_locate` was reached).
    pub converged: bool,
    /// Corrector solves spent locating it.
    pub solves: usize,
    /// The problem's reason to end the curve at the located point, if any (the run then ends
    /// there).
    pub stop: Option<String>,
    /// The final bracket's ends, just before and just after the sign change along the run.
    pub ends: [Point<A>; 2],
}

/// Why a curve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// It reached a bound of the box: unknown `unknown` at `value`.
    Bound {
        /// The unknown's index.
        unknown: usize,
        /// The bound.
        value: f64,
    },
    /// It has `max_points` points.
    MaxPoints,
    /// The step fell below `ds_min` (the last corrector error).
    StepTooSmall(String),
    /// The problem ended it (the reason).
    Stopped(String),
}

/// A computed curve.
#[derive(Clone, Debug)]
pub struct Run<A> {
    /// Its points in order.
    pub points: Vec<Point<A>>,
    /// Its events in order.
    pub events: Vec<Event<A>>,
    /// Why it ended.
    pub end: End,
}

/// A Newton update below this times (1 + ‖v‖) leaves an error of its square: converged whatever
/// the residual's round-off floor.
pub const ROUNDOFF_STEP: f64 = 1e-10;
/// The largest residual accepted after such an update (an orbit with |μ| ~ 1e6 cannot reach
/// 1e-11: a point one ulp off it is mapped |μ| ulps away).
pub const ROUNDOFF_RESIDUAL: f64 = 1e-6;

/// A linear constraint c·v = γ closing the corrector's system.
pub(crate) struct Constraint {
    pub c: DVector<f64>,
    pub gamma: f64,
}

/// The scaled Jacobian J·diag(scale).
fn scaled_jacobian(j: &DMatrix<f64>, scale: &[f64]) -> DMatrix<f64> {
    let mut js = j.clone();
    for (k, mut col) in js.column_iter_mut().enumerate() {
        col *= scale[k];
    }
    js
}

/// The unit tangent of the curve at a point: [J_v; borderᵀ] τ = e_{n+1}, normalised.
pub(crate) fn tangent(
    j: &DMatrix<f64>,
    scale: &[f64],
    border: &DVector<f64>,
) -> Option<DVector<f64>> {
    let js = scaled_jacobian(j, scale);
    let n = js.nrows();
    let mut a = js.insert_row(n, 0.0);
    a.set_row(n, &border.transpose());
    let mut rhs = DVector::zeros(n + 1);
    rhs[n] = 1.0;
    let tau = a.lu().solve(&rhs)?;
    let norm = tau.norm();
    (norm.is_finite() && norm > 0.0).then(|| tau / norm)
}

/// A corrected point (scaled), its evaluation and the corrector iterations it took.
pub(crate) type Corrected<A> = (DVector<f64>, Evaluation<A>, usize);

/// Newton on (G(v) = 0, c·v = γ) from v (scaled).
pub(crate) fn correct<R: Residual>(
    problem: &R,
    v0: &DVector<f64>,
    con: &Constraint,
    s: &Settings,
) -> Result<Corrected<R::Aux>, OrbitError> {
    let unscale = |v: &DVector<f64>| v.component_mul(&DVector::from_column_slice(&s.scale));
    let mut v = v0.clone();
    let mut last = f64::INFINITY;
    let mut last_step = f64::INFINITY;
    for it in 0..=s.max_newton {
        let e = problem.eval(&unscale(&v))?;
        let r = e.value.norm();
        let along = con.c.dot(&v) - con.gamma;
        // Converged, or at the round-off floor of a strongly unstable point (the last update was
        // at the level of round-off in v while the residual stays small).
        let floor = last_step < ROUNDOFF_STEP * (1.0 + v.norm()) && r < ROUNDOFF_RESIDUAL;
        if (r < s.tol || floor) && along.abs() < 1e-12 {
            return Ok((v, e, it));
        }
        if it == s.max_newton || !r.is_finite() || (it > 1 && r > 2.0 * last) {
            return Err(OrbitError::Corrector {
                iterations: it,
                residual: r,
            });
        }
        last = r;
        let js = scaled_jacobian(&e.jacobian, &s.scale);
        let n = js.nrows();
        let mut a = js.insert_row(n, 0.0);
        a.set_row(n, &con.c.transpose());
        let mut rhs = e.value.clone().insert_row(n, along);
        rhs.neg_mut();
        let det = a.determinant();
        let delta = a
            .lu()
            .solve(&rhs)
            .ok_or(OrbitError::Singular { iteration: it, det })?;
        last_step = delta.norm();
        v += delta;
    }
    unreachable!("the loop returns")
}

/// A converged point at v (scaled) with tangent bordered by `border`.
pub(crate) fn make_point<R: Residual>(
    problem: &R,
    v: DVector<f64>,
    e: Evaluation<R::Aux>,
    border: &DVector<f64>,
    s_arc: f64,
    newton: usize,
    s: &Settings,
) -> Option<(Point<R::Aux>, Option<String>)> {
    let t = tangent(&e.jacobian, &s.scale, border)?;
    let u = v.component_mul(&DVector::from_column_slice(&s.scale));
    let mut aux = e.aux;
    let stop = problem.accept(&u, &mut aux);
    let tests = problem.tests(&u, &t, &aux);
    Some((
        Point {
            u,
            tangent: t,
            s: s_arc,
            tests,
            newton,
            aux,
        },
        stop,
    ))
}

fn scaled(u: &DVector<f64>, s: &Settings) -> DVector<f64> {
    u.component_div(&DVector::from_column_slice(&s.scale))
}

/// Follows the curve through `start` (corrected first in the hyperplane through it normal to
/// `direction`) in the direction `direction` (unscaled; the first tangent points along it), or
/// along `first_tangent` (unscaled) where the curve's tangent at the start is not unique (a branch
/// point being switched at).
pub fn run<R: Residual>(
    problem: &R,
    start: &DVector<f64>,
    direction: &DVector<f64>,
    first_tangent: Option<&DVector<f64>>,
    s: &Settings,
) -> Result<Run<R::Aux>, OrbitError> {
    let dim = problem.unknowns();
    if start.len() != dim || s.scale.len() != dim || s.bounds.len() != dim {
        return Err(OrbitError::Invalid(format!(
            "continuation of {dim} unknowns given a start of {}, {} scales and {} bounds",
            start.len(),
            s.scale.len(),
            s.bounds.len()
        )));
    }
    let dir = scaled(direction, s).normalize();
    let v0 = scaled(start, s);
    let con = Constraint {
        gamma: dir.dot(&v0),
        c: dir.clone(),
    };
    let (v, e, its) = correct(problem, &v0, &con, s)?;
    let (mut first, stop) = make_point(problem, v, e, &dir, 0.0, its, s).ok_or_else(|| {
        OrbitError::Invalid("the start is a singular point of the curve: no unique tangent".into())
    })?;
    if let Some(t) = first_tangent {
        first.tangent = scaled(t, s).normalize();
        first.tests = problem.tests(&first.u, &first.tangent, &first.aux);
    }
    let mut points = vec![first];
    let mut events = Vec::new();
    if let Some(reason) = stop {
        return Ok(Run {
            points,
            events,
            end: End::Stopped(reason),
        });
    }
    let mut ds = s.ds;
    let cos_turn = s.max_turn.cos();
    let end = loop {
        if points.len() >= s.max_points {
            break End::MaxPoints;
        }
        let prev = points.last().expect("the start is a point");
        let vp = scaled(&prev.u, s);
        let t = prev.tangent.clone();
        let pred = &vp + &t * ds;
        let con = Constraint {
            gamma: t.dot(&pred),
            c: t.clone(),
        };
        let attempt = correct(problem, &pred, &con, s).and_then(|(v, e, its)| {
            make_point(problem, v, e, &t, prev.s + ds, its, s)
                .ok_or(OrbitError::Invalid("no unique tangent".into()))
        });
        let (mut point, mut stop) = match attempt {
            Ok(ok) if ok.0.tangent.dot(&t) >= cos_turn => ok,
            Ok(_) => {
                ds *= 0.5;
                if ds < s.ds_min {
                    break End::StepTooSmall(format!(
                        "the tangent turns by more than {} rad per step",
                        s.max_turn
                    ));
                }
                continue;
            }
            Err(err) => {
                ds *= 0.5;
                if ds < s.ds_min {
                    break End::StepTooSmall(err.to_string());
                }
                continue;
            }
        };
        // A regular step onto a point the problem refuses (e.g. a period-2p branch jumping onto
        // its period-p parent) is too long: shorten it. A branch that really ends there arrives
        // through an event (located below), not in one step.
        if let Some(reason) = &stop {
            ds *= 0.5;
            if ds < s.ds_min {
                points.push(point);
                break End::Stopped(reason.clone());
            }
            continue;
        }
        // Leaving the box: land on the bound that was crossed first.
        let mut bound_hit = None;
        let mut frac = 1.0;
        for i in 0..dim {
            let (lo, hi) = s.bounds[i];
            let (a, b) = (prev.u[i], point.u[i]);
            // Crossed, or reached exactly, from inside (a start on the bound counts as inside).
            let crossed = [
                (lo, a >= lo && (b < lo || (b == lo && a > lo))),
                (hi, a <= hi && (b > hi || (b == hi && a < hi))),
            ];
            for (bound, hit) in crossed {
                if bound.is_finite() && hit {
                    let fr = if b == a { 0.0 } else { (bound - a) / (b - a) };
                    if fr <= frac {
                        frac = fr;
                        bound_hit = Some((i, bound));
                    }
                }
            }
        }
        if let Some((i, bound)) = bound_hit {
            let guess = &vp + (scaled(&point.u, s) - &vp) * frac;
            let mut c = DVector::zeros(dim);
            c[i] = 1.0;
            let con = Constraint {
                c,
                gamma: bound / s.scale[i],
            };
            match correct(problem, &guess, &con, s) {
                Ok((v, e, its)) => {
                    let arc = prev.s + t.dot(&(&v - &vp));
                    match make_point(problem, v, e, &t, arc, its, s) {
                        Some((p, st)) => {
                            point = p;
                            point.u[i] = bound;
                            stop = st;
                        }
                        None => bound_hit = None,
                    }
                }
                Err(_) => bound_hit = None,
            }
            if bound_hit.is_none() {
                // The landing failed: retry with a shorter step that stays inside.
                ds *= 0.5;
                if ds < s.ds_min {
                    break End::StepTooSmall("cannot land on the bound".into());
                }
                continue;
            }
        }
        let after = points.len() - 1;
        let prev = &points[after];
        let mut found: Vec<Event<R::Aux>> = (0..prev.tests.len().min(point.tests.len()))
            .filter(|&k| prev.tests[k] * point.tests[k] < 0.0)
            .map(|k| {
                let l: Located<R::Aux> = locate(problem, prev, &point, k, s);
                let stop = l
                    .stop
                    .or_else(|| problem.stop_at_event(k, prev, &point, &l.point));
                Event {
                    test: k,
                    after,
                    point: l.point,
                    bracket: l.bracket,
                    converged: l.converged,
                    solves: l.solves,
                    stop,
                    ends: l.ends,
                }
            })
            .collect();
        found.sort_by(|a, b| a.point.s.total_cmp(&b.point.s));
        // An event point the problem ends the curve at ends the run there.
        if let Some(k) = found.iter().position(|e| e.stop.is_some()) {
            found.truncate(k + 1);
            let last = found[k].clone();
            events.extend(found);
            let reason = last.stop.clone().expect("a stop reason");
            points.push(last.point);
            break End::Stopped(reason);
        }
        events.extend(found);
        let its = point.newton;
        points.push(point);
        if let Some((i, bound)) = bound_hit {
            break End::Bound {
                unknown: i,
                value: bound,
            };
        }
        if let Some(reason) = stop {
            break End::Stopped(reason);
        }
        if its <= s.target_newton {
            ds = (ds * 1.5).min(s.ds_max);
        } else if its > s.target_newton + 1 {
            ds = (ds * 0.5).max(s.ds_min);
        }
    };
    Ok(Run {
        points,
        events,
        end,
    })
}
