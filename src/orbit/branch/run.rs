//! Running the driver along a branch: from an orbit in one or both directions, joined into one
//! branch ordered by arclength.

use super::super::continuation::{self, End, Run};
use super::super::error::OrbitError;
use super::super::floquet::Floquet;
use super::super::settings::ContinuationSettings;
use super::super::shooting::{NewtonSettings, Orbit};
use super::super::strobe::{Parameter, Strobe};
use super::classify::classify;
use super::residual::{driver_settings, OrbitAux, PeriodicOrbits};
use super::{Bifurcation, Branch, BranchEnd, BranchPoint, Direction, EndReason};
use nalgebra::DVector;

fn check_range(orbit: &Orbit, axis: Parameter, range: (f64, f64)) -> Result<f64, OrbitError> {
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(OrbitError::Invalid(format!(
            "parameter range {lo}..{hi} is invalid: expected finite MIN < MAX"
        )));
    }
    if axis == Parameter::F && lo <= 0.0 {
        return Err(OrbitError::Invalid(format!(
            "frequency range {lo}..{hi} Hz leaves the physical domain: expected f > 0"
        )));
    }
    let v = orbit.map.get(axis);
    if v < lo || v > hi {
        return Err(OrbitError::Invalid(format!(
            "the start orbit is at {} = {}, outside the range {}..{}",
            axis.name(),
            crate::io::text::num(v),
            crate::io::text::num(lo),
            crate::io::text::num(hi)
        )));
    }
    Ok(v)
}

/// One run of the driver from `orbit` in direction `sign` (+1 up, −1 down) of λ, or along
/// `first_tangent` (θ, ω, λ) when given.
pub fn run_from(
    orbit: &Orbit,
    axis: Parameter,
    range: (f64, f64),
    sign: f64,
    first_tangent: Option<[f64; 3]>,
    s: &ContinuationSettings,
) -> Result<Run<OrbitAux>, OrbitError> {
    let v = check_range(orbit, axis, range)?;
    let problem = PeriodicOrbits {
        map: orbit.map.clone(),
        axis,
        period: orbit.period,
        same_point: s.newton.same_point,
    };
    let settings = driver_settings(&orbit.map, range, s);
    let start = DVector::from_column_slice(&[orbit.points[0][0], orbit.points[0][1], v]);
    let ft = first_tangent.map(|t| DVector::from_column_slice(&t));
    let dir = match &ft {
        Some(t) => t.clone(),
        None => DVector::from_column_slice(&[0.0, 0.0, sign]),
    };
    continuation::run(&problem, &start, &dir, ft.as_ref(), &settings)
}

fn to_point(
    p: &continuation::Point<OrbitAux>,
    period: usize,
    map: &Strobe,
    axis: Parameter,
) -> BranchPoint {
    let at = map.with(axis, p.u[2]);
    BranchPoint {
        parameter: p.u[2],
        points: p.aux.points.clone(),
        floquet: Floquet::of(&p.aux.m, period, at.period_s()),
        theta_m: p.aux.theta_m,
        mean_theta: p.aux.mean_theta,
        s: p.s,
        newton: p.newton,
    }
}

/// The branch of one run (its arclength as run).
pub fn branch_of_run(
    run: Run<OrbitAux>,
    period: usize,
    map: &Strobe,
    axis: Parameter,
    newton: &NewtonSettings,
) -> Branch {
    let bifurcations = classify(&run, period, map, axis, newton);
    let points: Vec<BranchPoint> = run
        .points
        .iter()
        .map(|p| to_point(p, period, map, axis))
        .collect();
    let first = points[0].parameter;
    let last = points.last().map_or(first, |p| p.parameter);
    Branch {
        period,
        axis,
        map: map.clone(),
        points,
        bifurcations,
        ends: [
            BranchEnd {
                parameter: first,
                reason: EndReason::Stopped("the start".into()),
            },
            BranchEnd {
                parameter: last,
                reason: run.end.into(),
            },
        ],
    }
}

/// Continues `orbit` in `axis` over `range` (`orbit.map.n` is kept: for f, use
/// [`super::steps_for_range`]) in `direction`; both directions are joined into one branch ordered by
/// arclength, the downward part first.
pub fn continue_orbit(
    orbit: &Orbit,
    axis: Parameter,
    range: (f64, f64),
    direction: Direction,
    s: &ContinuationSettings,
) -> Result<Branch, OrbitError> {
    let v = check_range(orbit, axis, range)?;
    let single = |sign: f64| -> Result<Branch, OrbitError> {
        let at_end = (sign > 0.0 && v >= range.1) || (sign < 0.0 && v <= range.0);
        if at_end {
            let run = run_from(orbit, axis, (range.0.min(v), range.1.max(v)), sign, None, s)?;
            let mut b = branch_of_run(
                Run {
                    points: run.points[..1].to_vec(),
                    events: Vec::new(),
                    end: End::Bound {
                        unknown: 2,
                        value: v,
                    },
                },
                orbit.period,
                &orbit.map,
                axis,
                &s.newton,
            );
            b.ends[0].reason = EndReason::Stopped("the start".into());
            return Ok(b);
        }
        let run = run_from(orbit, axis, range, sign, None, s)?;
        Ok(branch_of_run(
            run,
            orbit.period,
            &orbit.map,
            axis,
            &s.newton,
        ))
    };
    match direction {
        Direction::Up => single(1.0),
        Direction::Down => single(-1.0),
        Direction::Both => {
            let down = single(-1.0)?;
            let up = single(1.0)?;
            Ok(join(down, up))
        }
    }
}

/// Joins a downward run (reversed, arclength negated) and an upward run from the same start.
fn join(down: Branch, up: Branch) -> Branch {
    let mut points: Vec<BranchPoint> = down
        .points
        .iter()
        .rev()
        .map(|p| BranchPoint {
            s: -p.s,
            ..p.clone()
        })
        .collect();
    points.extend(up.points.iter().skip(1).cloned());
    let mut bifurcations: Vec<Bifurcation> = down
        .bifurcations
        .iter()
        .rev()
        .map(|b| Bifurcation {
            s: -b.s,
            stable_before: b.stable_after,
            stable_after: b.stable_before,
            ..b.clone()
        })
        .collect();
    bifurcations.extend(up.bifurcations.iter().cloned());
    Branch {
        period: up.period,
        axis: up.axis,
        map: up.map.clone(),
        points,
        bifurcations,
        ends: [down.ends[1].clone(), up.ends[1].clone()],
    }
}
