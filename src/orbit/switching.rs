//! Branch switching at a period doubling onto the period-2p branch (and at a branch point onto the
//! other branch), and period-doubling cascades.
//!
//! At a period doubling of a period-p orbit x* (multiplier −1, eigenvector v), the period-2p
//! branch leaves (x*, λ*) along (v, 0): for P^{2p} the point is a branch point, where the p-branch
//! (now seen as period 2p) crosses the 2p-branch; at a branch point of the p-branch itself (e.g. a
//! symmetric orbit's symmetry-breaking pitchfork) the other branch has the same period. Either
//! way the Jacobian J = [M − I | ∂P/∂λ] of the new period has rank 1 there, its null space holds
//! the parent's tangent t and the new branch's direction w = r × t (r: J's dominant row, in scaled
//! coordinates). The switch starts the driver at u* + a w, corrected in the hyperplane normal to
//! w, which the new branch crosses at O(a²) from the start but the parent (orthogonal to w) only
//! far away; the run then leaves along w. A start that lands back on the parent is retried with a
//! larger a.

use super::branch::{
    branch_of_run, continue_orbit, driver_settings, scale_of, Bifurcation, BifurcationKind, Branch,
    Direction, PeriodicOrbits,
};
use super::continuation::{self, Residual};
use super::error::OrbitError;
use super::jumps::contains;
use super::settings::ContinuationSettings;
use super::shooting::Orbit;
use super::strobe::Parameter;
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

/// Offsets a along the new branch's direction tried for the switch (scaled arclength).
pub const SWITCH_OFFSETS: [f64; 4] = [1e-5, 1e-4, 1e-3, 1e-2];

/// The branch born at bifurcation `at` of `parent`, continued away from it within `range` (one
/// direction): at a period doubling the period-2p branch, at a branch point the other branch of the
/// same period (at a symmetry-breaking pitchfork of a symmetric orbit, one of the two asymmetric
/// mirror-image branches).
pub fn switch_at(
    parent: &Branch,
    at: &Bifurcation,
    range: (f64, f64),
    s: &ContinuationSettings,
) -> Result<Branch, OrbitError> {
    let period = match at.kind {
        BifurcationKind::PeriodDoubling => 2 * parent.period,
        BifurcationKind::BranchPoint => parent.period,
        k => {
            return Err(OrbitError::Invalid(format!(
                "branch switching needs a period doubling or a branch point, not a {}",
                k.name()
            )))
        }
    };
    let v = at
        .eigenvector
        .ok_or_else(|| OrbitError::Invalid("the bifurcation point has no eigenvector".into()))?;
    let map = parent.map.with(parent.axis, at.parameter);
    let problem = PeriodicOrbits {
        map: map.clone(),
        axis: parent.axis,
        period,
        same_point: s.newton.same_point,
    };
    let settings = driver_settings(&map, range, s);
    let sc = scale_of(&map);
    let x = at.points[0];
    let u_star = DVector::from_column_slice(&[x[0], x[1], at.parameter]);
    // The new branch's direction: the null vector of J (rank 1 at the point) orthogonal to the
    // parent's tangent, r × t in scaled coordinates (r: J's dominant row), along the eigenvector.
    let e = problem.eval(&u_star)?;
    let row = |i: usize| {
        Vector3::new(
            e.jacobian[(i, 0)] * sc[0],
            e.jacobian[(i, 1)] * sc[1],
            e.jacobian[(i, 2)] * sc[2],
        )
    };
    let r = if row(0).norm() >= row(1).norm() {
        row(0)
    } else {
        row(1)
    };
    let t = Vector3::new(
        at.tangent[0] / sc[0],
        at.tangent[1] / sc[1],
        at.tangent[2] / sc[2],
    );
    let mut w = r.cross(&t);
    if w.norm().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(OrbitError::Invalid(format!(
            "no direction for the new branch at {}: the parent's tangent lies along J's row",
            at.parameter
        )));
    }
    w /= w.norm();
    if w.dot(&Vector3::new(v[0] / sc[0], v[1] / sc[1], 0.0)) < 0.0 {
        w = -w;
    }
    let direction = DVector::from_column_slice(&[w[0] * sc[0], w[1] * sc[1], w[2] * sc[2]]);
    let mut last_err = OrbitError::Invalid("no offset tried".into());
    for a in SWITCH_OFFSETS {
        let start = &u_star + &direction * a;
        match continuation::run(&problem, &start, &direction, None, &settings) {
            // A start so near the point that the first step turns back (the tangent's λ part is
            // at round-off there) is retried further out.
            Ok(run)
                if run.points.len() <= 2 && matches!(run.end, continuation::End::Stopped(_)) =>
            {
                last_err = OrbitError::Invalid(format!(
                    "the switch at {} turned back at once",
                    at.parameter
                ));
            }
            Ok(run) if run.points[0].aux.least == period => {
                let b = branch_of_run(run, period, &map, parent.axis, &s.newton);
                let first = orbit_at_start(&b);
                if at.kind == BifurcationKind::BranchPoint && contains(parent, &first, &s.newton) {
                    last_err = OrbitError::Invalid(format!(
                        "the switch at the branch point {} fell back onto the parent branch",
                        at.parameter
                    ));
                    continue;
                }
                return Ok(b);
            }
            Ok(_) => {
                last_err = OrbitError::WrongPeriod {
                    requested: period,
                    least: parent.period,
                    point: x,
                }
            }
            Err(e) => last_err = e,
        }
    }
    if at.kind == BifurcationKind::PeriodDoubling {
        if let Ok(b) = switch_at_fixed_parameter(parent, at, range, s) {
            return Ok(b);
        }
    }
    Err(last_err)
}

/// Parameter offsets ε (relative to the parameter's unit) of the fixed-parameter fallback.
const FALLBACK_EPS: [f64; 3] = [1e-8, 1e-7, 1e-6];
/// Offsets b along the eigenvector (scaled) of the fixed-parameter fallback.
const FALLBACK_OFFSETS: [f64; 5] = [1e-5, 3e-5, 1e-4, 3e-4, 1e-3];

/// The fallback at a period doubling whose pseudo-arclength start fails (high periods, where the
/// corrector's basin near the branch point is tiny): Newton for period 2p at a fixed parameter
/// just past the doubling on the side where the parent is unstable, from x* + b v, then a
/// continuation away from the doubling.
fn switch_at_fixed_parameter(
    parent: &Branch,
    at: &Bifurcation,
    range: (f64, f64),
    s: &ContinuationSettings,
) -> Result<Branch, OrbitError> {
    let period = 2 * parent.period;
    let v = at
        .eigenvector
        .expect("a period doubling has an eigenvector");
    let sc = scale_of(&parent.map.with(parent.axis, at.parameter));
    let vs = [v[0] / sc[0], v[1] / sc[1]];
    let norm = vs[0].hypot(vs[1]);
    let dv = [vs[0] / norm * sc[0], vs[1] / norm * sc[1]];
    // The parent is unstable on the side its tangent leads to after a loss of stability, and
    // before a gain; the period-2p orbit of a supercritical doubling lives there.
    let ahead = at.tangent[2].signum() * if at.stable_before { 1.0 } else { -1.0 };
    let x = at.points[0];
    let mut last = OrbitError::Invalid("no fallback start tried".into());
    for eps in FALLBACK_EPS {
        let lam = at.parameter + ahead * eps;
        let map = parent.map.with(parent.axis, lam);
        for b in FALLBACK_OFFSETS {
            let guess = [x[0] + b * dv[0], x[1] + b * dv[1]];
            match super::shooting::shoot(&map, guess, period, &s.newton) {
                Ok(o) => {
                    let dir = if ahead > 0.0 {
                        Direction::Up
                    } else {
                        Direction::Down
                    };
                    return continue_orbit(&o, parent.axis, range, dir, s);
                }
                Err(e) => last = e,
            }
        }
    }
    Err(last)
}

/// The orbit at the first point of a branch (its multipliers; no Newton history).
pub fn orbit_at_start(b: &Branch) -> Orbit {
    let p = &b.points[0];
    Orbit {
        map: b.map.with(b.axis, p.parameter),
        period: b.period,
        points: p.points.clone(),
        monodromy: [[f64::NAN; 2]; 2],
        floquet: p.floquet,
        residual: f64::NAN,
        history: Vec::new(),
        theta_m: p.theta_m,
        mean_theta: p.mean_theta,
    }
}

/// One period doubling of a cascade.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Doubling {
    /// The period of the orbit that doubles.
    pub period: usize,
    /// The parameter of the doubling.
    pub parameter: f64,
}

/// A followed period-doubling cascade.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cascade {
    /// The branches: the start's, then each period-2p branch switched to.
    pub branches: Vec<Branch>,
    /// The doublings where each branch loses stability, in order.
    pub doublings: Vec<Doubling>,
    /// (λ_{k+1} − λ_k)/(λ_{k+2} − λ_{k+1}) of successive doublings (Feigenbaum's δ ≈ 4.669 in the limit).
    pub ratios: Vec<f64>,
    /// Why the cascade stops.
    pub end: String,
}

/// Follows the cascade from orbit `start` in direction `sign` of `axis` within `range`: on each
/// branch, the first point where the orbit loses stability; at a period doubling the switch onto
/// the doubled branch, at a branch point (symmetry breaking) onto the other branch of the same
/// period; until the period would exceed `max_period` (that doubling is still located).
pub fn cascade(
    start: &super::shooting::Orbit,
    axis: Parameter,
    range: (f64, f64),
    sign: f64,
    max_period: usize,
    s: &ContinuationSettings,
) -> Result<Cascade, OrbitError> {
    let direction = if sign >= 0.0 {
        Direction::Up
    } else {
        Direction::Down
    };
    let mut branch = continue_orbit(start, axis, range, direction, s)?;
    let mut branches = Vec::new();
    let mut doublings = Vec::new();
    let end = loop {
        let loss = branch
            .bifurcations
            .iter()
            .find(|b| b.stable_before && !b.stable_after && b.note.is_none())
            .cloned();
        let pd = match loss {
            Some(b)
                if matches!(
                    b.kind,
                    BifurcationKind::PeriodDoubling | BifurcationKind::BranchPoint
                ) =>
            {
                b
            }
            other => {
                let end = match other {
                    Some(b) => format!(
                        "the period-{} branch loses stability at a {} at {}",
                        branch.period,
                        b.kind.name(),
                        b.parameter
                    ),
                    None => format!(
                        "the period-{} branch does not lose stability in the range (it ends: {:?})",
                        branch.period, branch.ends[1].reason
                    ),
                };
                branches.push(branch);
                break end;
            }
        };
        if pd.kind == BifurcationKind::PeriodDoubling {
            doublings.push(Doubling {
                period: branch.period,
                parameter: pd.parameter,
            });
            if 2 * branch.period > max_period {
                branches.push(branch);
                break format!("period {} reached", max_period);
            }
        }
        let child = switch_at(&branch, &pd, range, s);
        branches.push(branch);
        match child {
            Ok(c) => branch = c,
            Err(e) => break format!("the switch at {} failed: {e}", pd.parameter),
        }
    };
    let ratios = doublings
        .windows(3)
        .map(|w| (w[1].parameter - w[0].parameter) / (w[2].parameter - w[1].parameter))
        .collect();
    Ok(Cascade {
        branches,
        doublings,
        ratios,
        end,
    })
}
