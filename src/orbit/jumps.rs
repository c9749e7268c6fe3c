//! Which bifurcation, or which basin escape, explains each jump of a brute-force sweep.
//!
//! A sweep is not a continuation: each step starts from the previous step's final state, so it
//! stays on an attractor until that attractor ceases to exist or loses stability (a fold, a period
//! doubling, ...) — or until the step moves the attractor so far that the old state lies outside
//! its basin (a *basin escape*: the continued orbit is still stable past the jump).
//!
//! For every step where the sweep's attractor changes (another least period, or a state no longer
//! on the orbit continued from the previous step), the orbit of the step before is found by Newton
//! from its final state and continued in the sweep's direction to one step past the jump. The jump
//! is then explained by the first point where that branch loses stability (or folds), when it lies
//! within one sweep step of the jump; otherwise it is a basin escape if the continued orbit is
//! stable at the step after the jump. A sweep that sat on an orbit already unstable (a state within
//! round-off of an unstable rest state stays there) is explained by the loss of stability behind it.

use super::branch::{continue_orbit, BifurcationKind, Branch, Direction};
use super::error::OrbitError;
use super::settings::ContinuationSettings;
use super::shooting::{shoot, shoot_least, Orbit};
use super::strobe::{Parameter, Strobe};
use serde::{Deserialize, Serialize};

/// One branch of a brute-force sweep, in the order it ran (`products::sweep::read` makes one
/// from a computed sweep or a sweep folder).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepTrace {
    /// Its name (`up`, `down`).
    pub name: String,
    /// The parameter of each step, in run order.
    pub values: Vec<f64>,
    /// The least period of each step (0 chaotic, −1 diverged).
    pub period: Vec<i8>,
    /// θm of each step, rad.
    pub theta_m: Vec<f64>,
    /// The final state of each step (a stroboscopic point).
    pub final_state: Vec<[f64; 2]>,
}

/// How a jump is explained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JumpKind {
    /// The orbit the sweep was on folds within one sweep step.
    Fold,
    /// It period-doubles (loses stability at μ = −1) within one sweep step.
    PeriodDoubling,
    /// It loses stability at μ = +1 without a fold within one sweep step.
    BranchPoint,
    /// It loses stability at a complex pair within one sweep step.
    NeimarkSacker,
    /// It is still stable past the jump, and no loss of stability lies within one step.
    BasinEscape,
    /// None of the above (the reason is in `note`).
    Unexplained,
}

impl JumpKind {
    /// The name in words.
    pub fn name(self) -> &'static str {
        match self {
            JumpKind::Fold => "fold",
            JumpKind::PeriodDoubling => "period doubling",
            JumpKind::BranchPoint => "branch point",
            JumpKind::NeimarkSacker => "Neimark-Sacker",
            JumpKind::BasinEscape => "basin escape",
            JumpKind::Unexplained => "unexplained",
        }
    }
}

impl From<BifurcationKind> for JumpKind {
    fn from(k: BifurcationKind) -> Self {
        match k {
            BifurcationKind::Fold => JumpKind::Fold,
            BifurcationKind::PeriodDoubling => JumpKind::PeriodDoubling,
            BifurcationKind::BranchPoint => JumpKind::BranchPoint,
            BifurcationKind::NeimarkSacker => JumpKind::NeimarkSacker,
        }
    }
}

/// A change of attractor between two consecutive steps of a sweep, explained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    /// The sweep branch.
    pub sweep: String,
    /// The parameter of the last step on the old attractor.
    pub from: f64,
    /// The parameter of the first step off it.
    pub to: f64,
    /// The sweep's periods before and after.
    pub periods: [i8; 2],
    /// The explanation.
    pub kind: JumpKind,
    /// The parameter where the orbit the sweep left loses stability or folds, if found.
    pub bifurcation: Option<f64>,
    /// Distance of that point from the interval [from, to], in sweep steps (0 inside it).
    pub steps_away: Option<f64>,
    /// Whether the orbit the sweep left is still stable at `to`.
    pub stable_at_to: bool,
    /// Its |μ|max at `to` (NaN where it does not exist there).
    pub max_abs_at_to: f64,
    /// A remark in words.
    pub note: String,
}

/// Tolerance for "the sweep's state lies on the continued orbit", (rad, rad/s): well above the
/// sweep's settling tolerance (1e-4, 1e-3).
pub const ON_ORBIT_TOL: [f64; 2] = [2e-3, 2e-2];

fn on_orbit(o: &Orbit, x: [f64; 2]) -> bool {
    o.points
        .iter()
        .any(|p| (p[0] - x[0]).abs() < ON_ORBIT_TOL[0] && (p[1] - x[1]).abs() < ON_ORBIT_TOL[1])
}

/// The orbit of step k of `trace` (Newton from its final state), if it is periodic and converges.
fn orbit_at(
    base: &Strobe,
    axis: Parameter,
    trace: &SweepTrace,
    k: usize,
    s: &ContinuationSettings,
) -> Option<Orbit> {
    let p = trace.period[k];
    if p < 1 {
        return None;
    }
    let map = base.with(axis, trace.values[k]);
    shoot_least(&map, trace.final_state[k], p as usize, &s.newton).ok()
}

/// The indices k (≥ 1) where the sweep's attractor changes between steps k − 1 and k.
pub fn changes(
    base: &Strobe,
    axis: Parameter,
    trace: &SweepTrace,
    s: &ContinuationSettings,
) -> Vec<usize> {
    (1..trace.values.len())
        .filter(|&k| {
            if trace.period[k] != trace.period[k - 1] {
                return true;
            }
            let Some(prev) = orbit_at(base, axis, trace, k - 1, s) else {
                return trace.period[k] > 0;
            };
            let map = base.with(axis, trace.values[k]);
            match shoot(&map, prev.points[0], prev.period, &s.newton) {
                Ok(o) => !on_orbit(&o, trace.final_state[k]),
                Err(_) => true,
            }
        })
        .collect()
}

/// The first point of `branch` (in its run order) where it loses stability or folds.
fn first_loss(branch: &Branch) -> Option<(BifurcationKind, f64)> {
    branch
        .bifurcations
        .iter()
        .find(|b| b.stable_before && (!b.stable_after || b.kind == BifurcationKind::Fold))
        .map(|b| (b.kind, b.parameter))
}

/// The last point of a backward run where the orbit, seen forward, loses stability.
fn loss_behind(branch: &Branch) -> Option<(BifurcationKind, f64)> {
    branch
        .bifurcations
        .iter()
        .find(|b| !b.stable_before && b.stable_after)
        .map(|b| (b.kind, b.parameter))
}

/// Explains the change of attractor between steps k − 1 and k of `trace` (`range`: the sweep's
/// parameter range).
pub fn explain(
    base: &Strobe,
    axis: Parameter,
    trace: &SweepTrace,
    k: usize,
    range: (f64, f64),
    s: &ContinuationSettings,
) -> Result<Jump, OrbitError> {
    let (from, to) = (trace.values[k - 1], trace.values[k]);
    let step = (to - from).abs();
    let up = to > from;
    let mut jump = Jump {
        sweep: trace.name.clone(),
        from,
        to,
        periods: [trace.period[k - 1], trace.period[k]],
        kind: JumpKind::Unexplained,
        bifurcation: None,
        steps_away: None,
        stable_at_to: false,
        max_abs_at_to: f64::NAN,
        note: String::new(),
    };
    let Some(orbit) = orbit_at(base, axis, trace, k - 1, s) else {
        jump.note =
            format!("the sweep's step at {from} is not a periodic orbit Newton converges to");
        return Ok(jump);
    };
    // Continue in the sweep's direction to one step past the jump.
    let ahead = if up {
        (from.max(range.0), (to + step).min(range.1))
    } else {
        ((to - step).max(range.0), from.min(range.1))
    };
    let dir = if up { Direction::Up } else { Direction::Down };
    let forward = continue_orbit(&orbit, axis, ahead, dir, s)?;
    let at_to = forward
        .points
        .iter()
        .min_by(|a, b| {
            (a.parameter - to)
                .abs()
                .total_cmp(&(b.parameter - to).abs())
        })
        .and_then(|p| shoot(&base.with(axis, to), p.points[0], orbit.period, &s.newton).ok());
    if let Some(o) = &at_to {
        jump.stable_at_to = o.floquet.stable;
        jump.max_abs_at_to = o.floquet.max_abs;
    }
    let distance = |lam: f64| {
        let (lo, hi) = (from.min(to), from.max(to));
        ((lo - lam).max(lam - hi)).max(0.0) / step
    };
    let (event, behind) = if orbit.floquet.stable {
        (first_loss(&forward), false)
    } else {
        let back_range = if up {
            ((from - 2.0 * step).max(range.0), from)
        } else {
            (from, (from + 2.0 * step).min(range.1))
        };
        let back_dir = if up { Direction::Down } else { Direction::Up };
        let back = continue_orbit(&orbit, axis, back_range, back_dir, s)?;
        (loss_behind(&back), true)
    };
    match event {
        Some((kind, lam)) if distance(lam) <= 1.0 => {
            jump.kind = kind.into();
            jump.bifurcation = Some(lam);
            jump.steps_away = Some(distance(lam));
            jump.note = if behind {
                format!(
                    "the sweep sat on the period-{} orbit past its {} at {lam:.8} (unstable there: its state was too close to leave within the step)",
                    orbit.period,
                    kind.name()
                )
            } else if jump.stable_at_to {
                format!(
                    "{} of the period-{} orbit at {lam:.8}, just past the step: the orbit is still stable at {to} (|mu| {:.4}), its basin shrinking to nothing at the {}",
                    kind.name(),
                    orbit.period,
                    jump.max_abs_at_to,
                    kind.short()
                )
            } else {
                format!(
                    "{} of the period-{} orbit at {lam:.8}",
                    kind.name(),
                    orbit.period
                )
            };
        }
        other => {
            if let Some((kind, lam)) = other {
                jump.bifurcation = Some(lam);
                jump.steps_away = Some(distance(lam));
                jump.note = format!(
                    "the nearest loss of stability is a {} at {lam:.8}",
                    kind.short()
                );
            }
            if jump.stable_at_to {
                jump.kind = JumpKind::BasinEscape;
                jump.note = format!(
                    "the period-{} orbit is still stable at {to} (|mu| {:.4}): the step left its basin. {}",
                    orbit.period, jump.max_abs_at_to, jump.note
                );
            } else {
                jump.note = format!(
                    "the period-{} orbit is unstable or gone at {to} without a detected bifurcation within one step. {}",
                    orbit.period, jump.note
                );
            }
        }
    }
    Ok(jump)
}

/// Explains every change of attractor of `trace`.
pub fn explain_all(
    base: &Strobe,
    axis: Parameter,
    trace: &SweepTrace,
    range: (f64, f64),
    s: &ContinuationSettings,
) -> Result<Vec<Jump>, OrbitError> {
    changes(base, axis, trace, s)
        .into_iter()
        .map(|k| explain(base, axis, trace, k, range, s))
        .collect()
}

/// One orbit per run of steps between the changes of each trace (Newton from its middle step's
/// final state; runs whose middle step is not periodic or does not converge give none), in order.
pub fn sweep_seeds(
    base: &Strobe,
    axis: Parameter,
    traces: &[SweepTrace],
    s: &ContinuationSettings,
) -> Vec<Orbit> {
    let mut out = Vec::new();
    for trace in traces {
        let mut cuts = vec![0];
        cuts.extend(changes(base, axis, trace, s));
        cuts.push(trace.values.len());
        for w in cuts.windows(2) {
            if w[1] <= w[0] {
                continue;
            }
            let mid = (w[0] + w[1] - 1) / 2;
            out.extend(orbit_at(base, axis, trace, mid, s));
        }
    }
    out
}

/// The distinct branches the sweep's stable segments lie on, each continued over `range` both
/// ways: one seed per run of steps between changes ([`sweep_seeds`]), skipping a seed whose orbit
/// lies on a branch already computed.
pub fn sweep_branches(
    base: &Strobe,
    axis: Parameter,
    traces: &[SweepTrace],
    range: (f64, f64),
    s: &ContinuationSettings,
) -> Vec<Result<Branch, OrbitError>> {
    let mut out: Vec<Result<Branch, OrbitError>> = Vec::new();
    for orbit in sweep_seeds(base, axis, traces, s) {
        let known = out.iter().flatten().any(|b| contains(b, &orbit, &s.newton));
        if !known {
            out.push(continue_orbit(&orbit, axis, range, Direction::Both, s));
        }
    }
    out
}

/// Two converged orbits are the same when every point of one is within this of a point of the
/// other, (rad, rad/s).
pub const SAME_ORBIT_TOL: f64 = 1e-6;

/// Whether converged orbits `a` and `b` have the same cycle (as sets of points).
pub fn same_cycle(a: &Orbit, b: &Orbit) -> bool {
    a.period == b.period
        && a.points.iter().all(|p| {
            b.points
                .iter()
                .any(|q| (p[0] - q[0]).hypot(p[1] - q[1]) < SAME_ORBIT_TOL)
        })
}

/// Whether `orbit` lies on `branch`: Newton at its parameter from a branch point next to it
/// converges to its cycle.
pub fn contains(branch: &Branch, orbit: &Orbit, s: &super::shooting::NewtonSettings) -> bool {
    if branch.period != orbit.period {
        return false;
    }
    let lam = orbit.map.get(branch.axis);
    branch
        .points
        .windows(2)
        .filter(|w| (w[0].parameter - lam) * (w[1].parameter - lam) <= 0.0)
        .any(|w| {
            [&w[0], &w[1]].iter().any(|p| {
                shoot(&orbit.map, p.points[0], orbit.period, s).is_ok_and(|o| same_cycle(&o, orbit))
            })
        })
}
