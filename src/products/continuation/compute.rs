//! The computation of a continuation: the starts' branches, branch switching at their period
//! doublings and branch points (breadth first), a sweep's jumps explained, and the cascade of
//! doublings from the first branch; progress one unit per branch, the stop asked between them.

use super::super::driver::ProductError;
use super::super::orbit::{find_orbit, OrbitStart};
use crate::observe::Observer;
use crate::orbit::jumps::{contains, explain_all, sweep_seeds, Jump, SweepTrace};
use crate::orbit::shooting::{shoot, Orbit};
use crate::orbit::switching::{orbit_at_start, switch_at, Doubling};
use crate::orbit::{
    continue_orbit, BifurcationKind, Branch, ContinuationSettings, Direction, Parameter, Strobe,
};
use serde::{Deserialize, Serialize};

/// Where a continuation starts.
#[derive(Clone, Debug, PartialEq)]
pub enum ContinueStart {
    /// A computed orbit (re-converged with the run's N when it differs).
    Orbit(Box<Orbit>),
    /// An orbit search at the parameter value `at`.
    Search {
        /// The value of the continued parameter.
        at: f64,
        /// The search's start.
        start: OrbitStart,
        /// The period, if known.
        period: Option<usize>,
    },
    /// The orbits a sweep's stable segments lie on (one seed per segment).
    Sweep(Vec<SweepTrace>),
}

/// A continuation request.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinueRequest {
    /// The map with the fixed parameter and the run's N (its continued parameter is replaced).
    pub map: Strobe,
    /// The continued parameter.
    pub axis: Parameter,
    /// Its range.
    pub range: (f64, f64),
    /// Where to start.
    pub start: ContinueStart,
    /// Which way.
    pub direction: Direction,
    /// Switch onto the period-2p branch at every period doubling up to this period, and onto the
    /// other branch at every branch point (0: never switch).
    pub switch_up_to: usize,
    /// A sweep whose jumps are to be explained.
    pub jumps_of: Vec<SweepTrace>,
    /// Driver settings.
    pub settings: ContinuationSettings,
}

impl ContinueRequest {
    /// The RK4 step at the two ends of the range, s (N fixed along the run).
    pub fn dt_range(&self) -> (f64, f64) {
        let n = self.map.n;
        let dt = |v: f64| match self.axis {
            Parameter::F => n.step(v),
            Parameter::Im => n.step(self.map.f),
        };
        (dt(self.range.0), dt(self.range.1))
    }
}

/// A branch of a continuation run and where it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchRecord {
    /// Index of the branch it was switched from at a period doubling, if any.
    pub parent: Option<usize>,
    /// The parameter of that period doubling.
    pub born_at: Option<f64>,
    /// The branch.
    pub branch: Branch,
}

/// The result of a continuation request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinueResult {
    /// The branches: the starts' first, then those switched to.
    pub branches: Vec<BranchRecord>,
    /// Branch starts that failed, with why.
    pub failed: Vec<String>,
    /// The sweep's jumps explained.
    pub jumps: Vec<Jump>,
    /// The cascade from branch 0: each doubling where a branch loses stability, followed onto its
    /// child.
    pub doublings: Vec<Doubling>,
    /// Successive ratios of the doublings' parameter intervals.
    pub ratios: Vec<f64>,
    /// The RK4 step at the two ends of the range, s (N fixed).
    pub dt_range: (f64, f64),
}

/// Most branches one run switches to.
pub const MAX_SWITCHED: usize = 64;

/// Runs a continuation request: one unit of progress per branch start (and per sweep traced for
/// its jumps), with `observer.stop_requested()` asked before each; a stop is
/// [`ProductError::Interrupted`] (nothing is kept: a continuation is computed in memory).
pub fn run_continue(
    req: &ContinueRequest,
    observer: &dyn Observer,
) -> Result<ContinueResult, ProductError> {
    let s = &req.settings;
    let (lo, hi) = req.range;
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less)
        || (req.axis == Parameter::F && lo <= 0.0)
    {
        return Err(ProductError::invalid(format!(
            "{} range {lo}..{hi} is invalid: expected MIN < MAX{}",
            req.axis.name(),
            if req.axis == Parameter::F {
                " and f > 0 Hz"
            } else {
                ""
            }
        )));
    }
    let mut failed = Vec::new();
    let mut branches: Vec<BranchRecord> = Vec::new();
    let stop = |done: usize, total: usize| -> Result<(), ProductError> {
        if observer.stop_requested() {
            return Err(ProductError::Interrupted {
                done,
                total,
                unit: "branches",
            });
        }
        Ok(())
    };
    let record = |branch| BranchRecord {
        parent: None,
        born_at: None,
        branch,
    };
    match &req.start {
        ContinueStart::Orbit(o) => {
            stop(0, 1)?;
            let v = o.map.get(req.axis);
            let at = req.map.with(req.axis, v);
            let orbit = if at.n == o.map.n && at == o.map {
                (**o).clone()
            } else {
                shoot(&at, o.points[0], o.period, &s.newton)?
            };
            match continue_orbit(&orbit, req.axis, req.range, req.direction, s) {
                Ok(b) => branches.push(record(b)),
                Err(e) => failed.push(e.to_string()),
            }
            observer.done(1, 0);
        }
        ContinueStart::Search { at, start, period } => {
            stop(0, 1)?;
            let map = req.map.with(req.axis, *at);
            let orbit = find_orbit(&map, start, *period, &s.newton)?;
            match continue_orbit(&orbit, req.axis, req.range, req.direction, s) {
                Ok(b) => branches.push(record(b)),
                Err(e) => failed.push(e.to_string()),
            }
            observer.done(1, 0);
        }
        ContinueStart::Sweep(traces) => {
            let seeds = sweep_seeds(&req.map, req.axis, traces, s);
            for (k, orbit) in seeds.iter().enumerate() {
                stop(k, seeds.len())?;
                let known = branches
                    .iter()
                    .any(|r| contains(&r.branch, orbit, &s.newton));
                if !known {
                    match continue_orbit(orbit, req.axis, req.range, Direction::Both, s) {
                        Ok(b) => branches.push(record(b)),
                        Err(e) => failed.push(e.to_string()),
                    }
                }
                observer.done(1, 0);
            }
        }
    }
    if branches.is_empty() {
        return Err(ProductError::invalid(format!(
            "no branch could be continued: {}",
            failed.join("; ")
        )));
    }
    // Branch switching at period doublings, breadth first.
    let mut next = 0;
    while req.switch_up_to > 0 && next < branches.len() && branches.len() < MAX_SWITCHED {
        stop(next, branches.len())?;
        let parent = branches[next].branch.clone();
        for pd in parent.bifurcations.iter().filter(|b| {
            b.note.is_none()
                && match b.kind {
                    BifurcationKind::PeriodDoubling => 2 * parent.period <= req.switch_up_to,
                    BifurcationKind::BranchPoint => true,
                    _ => false,
                }
        }) {
            match switch_at(&parent, pd, req.range, s) {
                Ok(child) => {
                    let start = orbit_at_start(&child);
                    let known = branches
                        .iter()
                        .any(|r| contains(&r.branch, &start, &s.newton));
                    if !known && branches.len() < MAX_SWITCHED {
                        branches.push(BranchRecord {
                            parent: Some(next),
                            born_at: Some(pd.parameter),
                            branch: child,
                        });
                        observer.done(1, 0);
                    }
                }
                Err(e) => failed.push(format!(
                    "switch at the period doubling {} of branch {next}: {e}",
                    pd.parameter
                )),
            }
        }
        next += 1;
    }
    let mut jumps = Vec::new();
    for (k, t) in req.jumps_of.iter().enumerate() {
        stop(k, req.jumps_of.len())?;
        jumps.extend(explain_all(&req.map, req.axis, t, req.range, s)?);
    }
    let doublings = cascade_of(&branches);
    let ratios = doublings
        .windows(3)
        .map(|w| (w[1].parameter - w[0].parameter) / (w[2].parameter - w[1].parameter))
        .collect();
    Ok(ContinueResult {
        branches,
        failed,
        jumps,
        doublings,
        ratios,
        dt_range: req.dt_range(),
    })
}

/// The chain of doublings from branch 0: on each branch the first point (along its arclength)
/// where it loses stability at a period doubling or a branch point, then the branch switched to
/// there; the doublings are the chain's period doublings.
fn cascade_of(branches: &[BranchRecord]) -> Vec<Doubling> {
    let mut out = Vec::new();
    let mut b = 0;
    for _ in 0..branches.len() {
        let br = &branches[b].branch;
        let Some(loss) = br.bifurcations.iter().find(|x| {
            x.stable_before
                && !x.stable_after
                && x.note.is_none()
                && matches!(
                    x.kind,
                    BifurcationKind::PeriodDoubling | BifurcationKind::BranchPoint
                )
        }) else {
            break;
        };
        if loss.kind == BifurcationKind::PeriodDoubling {
            out.push(Doubling {
                period: br.period,
                parameter: loss.parameter,
            });
        }
        match branches
            .iter()
            .position(|r| r.parent == Some(b) && r.born_at == Some(loss.parameter))
        {
            Some(c) => b = c,
            None => break,
        }
    }
    out
}
