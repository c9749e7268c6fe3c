//! The bifurcation points of a branch from the events of its run (see [`super`] for the
//! classification).

use super::super::continuation::{self, Run};
use super::super::floquet::{eigenvector, Floquet, MultiplierKind};
use super::super::shooting::NewtonSettings;
use super::super::strobe::{Parameter, Strobe};
use super::residual::{scale_of, OrbitAux, TEST_FOLD, TEST_NS, TEST_PD, TEST_TURN};
use super::{Bifurcation, BifurcationKind};

/// Largest distance of the parent's critical multiplier from −1 for a turn to count as a period-2p
/// branch meeting its period-p parent (the turn is located to ~1e-4 in λ at worst, where the
/// corrector is singular).
const PARENT_MU_TOL: f64 = 2e-2;

/// Whether the period-p cycle `points` (at a turn without a fold) lies next to a period-q orbit
/// (q = p/r, r prime) at its period doubling: Newton for period q from x_0 converges to a point
/// between x_0 and x_q with a multiplier near −1. Returns q.
fn parent_at_doubling(map: &Strobe, points: &[[f64; 2]], s: &NewtonSettings) -> Option<usize> {
    let p = points.len();
    (1..p)
        .rev()
        .filter(|q| p.is_multiple_of(*q) && is_prime(p / q))
        .find(|&q| {
            let Ok(o) = super::super::shooting::shoot(map, points[0], q, s) else {
                return false;
            };
            let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
            let near = d(o.points[0], points[0]) < d(points[q], points[0]);
            let critical = o
                .floquet
                .multipliers
                .iter()
                .any(|m| m.im == 0.0 && (m.re + 1.0).abs() < PARENT_MU_TOL);
            near && critical
        })
}

fn is_prime(n: usize) -> bool {
    n >= 2
        && (2..n)
            .take_while(|k| k * k <= n)
            .all(|k| !n.is_multiple_of(k))
}

/// The bifurcation points of one run, from its events (see the module documentation).
pub(super) fn classify(
    run: &Run<OrbitAux>,
    period: usize,
    map: &Strobe,
    axis: Parameter,
    newton: &NewtonSettings,
) -> Vec<Bifurcation> {
    let mut used = vec![false; run.events.len()];
    let mut out = Vec::new();
    for (i, e) in run.events.iter().enumerate() {
        if used[i] {
            continue;
        }
        let fold_partner = |test| {
            run.events
                .iter()
                .enumerate()
                .find(|(j, o)| *j != i && !used[*j] && o.test == test && o.after == e.after)
                .map(|(j, _)| j)
        };
        let (kind, note) = match e.test {
            TEST_TURN => match fold_partner(TEST_FOLD) {
                Some(j) => {
                    used[j] = true;
                    (BifurcationKind::Fold, None)
                }
                None if e.point.aux.least < period
                    || parent_at_doubling(
                        &map.with(axis, e.point.u[2]),
                        &e.point.aux.points,
                        newton,
                    )
                    .is_some() =>
                {
                    let q = parent_at_doubling(
                        &map.with(axis, e.point.u[2]),
                        &e.point.aux.points,
                        newton,
                    )
                    .unwrap_or(e.point.aux.least);
                    (
                        BifurcationKind::PeriodDoubling,
                        Some(format!(
                            "the period-{period} branch meets its period-{q} parent at the parent's period doubling"
                        )),
                    )
                }
                None => (
                    BifurcationKind::BranchPoint,
                    Some(
                        "the branch turns at a branch point (a side branch of a pitchfork)".into(),
                    ),
                ),
            },
            TEST_FOLD => match fold_partner(TEST_TURN) {
                Some(j) => {
                    used[j] = true;
                    (BifurcationKind::Fold, None)
                }
                None => (BifurcationKind::BranchPoint, None),
            },
            TEST_PD => (BifurcationKind::PeriodDoubling, None),
            TEST_NS => {
                let f = Floquet::of(&e.point.aux.m, period, map.period_s());
                if f.kind != MultiplierKind::ComplexPair {
                    continue;
                }
                (BifurcationKind::NeimarkSacker, None)
            }
            _ => continue,
        };
        used[i] = true;
        let at = map.with(axis, e.point.u[2]);
        let m = e.point.aux.m;
        let floquet = Floquet::of(&m, period, at.period_s());
        let eigenvector = match kind {
            BifurcationKind::PeriodDoubling => Some(eigenvector(&m, -1.0)),
            BifurcationKind::Fold | BifurcationKind::BranchPoint => Some(eigenvector(&m, 1.0)),
            BifurcationKind::NeimarkSacker => None,
        };
        // Stability just before and just after, at the ends of the final bracket (the points
        // of the run may straddle several events).
        let [before, after] = &e.ends;
        let stable = |p: &continuation::Point<OrbitAux>| {
            Floquet::of(&p.aux.m, period, map.with(axis, p.u[2]).period_s()).stable
        };
        out.push(Bifurcation {
            kind,
            parameter: e.point.u[2],
            period,
            points: e.point.aux.points.clone(),
            monodromy: [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]],
            floquet,
            eigenvector,
            tangent: {
                let sc = scale_of(map);
                [0, 1, 2].map(|i| e.point.tangent[i] * sc[i])
            },
            bracket: e.bracket[2],
            located: e.converged,
            stable_before: stable(before),
            stable_after: stable(after),
            s: e.point.s,
            note,
        });
    }
    out.sort_by(|a, b| a.s.total_cmp(&b.s));
    out
}
