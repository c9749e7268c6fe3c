//! Attractor identity: which attractor each instance's record reached, in time and memory linear
//! in the number of records.
//!
//! - **Periodic** records (label p in 1..=10) are keyed by p and their canonical Poincaré point
//!   quantised on a grid of `tol.theta × tol.omega` bins, in a `HashMap` (no pairwise matrix). A
//!   record whose bin is new joins a group found in one of the 8 neighbouring bins when that group's
//!   representative point lies within the tolerance (so a quantisation boundary does not split an
//!   attractor), else it starts a group of its own.
//! - Two groups can still be one attractor: seen through two different canonical points (the
//!   smallest-θ point of the cycle flips when two points of the cycle have nearly equal θ), or
//!   with different labels (an orbit spiralling into a 1-cycle passes the period test at a lag of
//!   4, 5 or 9 periods, where the spiral nearly returns, before it passes at lag 1). A [`Record`]
//!   holds one canonical point only, so the cycle is **recovered** by re-integrating p periods from
//!   the record's final state (a stroboscopic point at the end of a period) on the CPU f64
//!   reference path ([`strobe_points`]): once per group, never per record, and only when there is
//!   more than one periodic group (or always when all cycles are wanted). The recovered cycle is
//!   reduced to its least period ([`least_cycle`]), which becomes the attractor's period. Groups
//!   whose cycles coincide as sets (every point of each within the tolerance of a point of the
//!   other, so the phase at which a cycle was sampled does not matter) are merged, again through a
//!   hash of quantised cycle points.
//! - **Chaotic** records are grouped by side: mean θ below `−tol.side` (left), above `+tol.side`
//!   (right), else both-sided.
//! - **Diverged** records form one group.
//!
//! Attractors are sorted by (period, then chaotic left/both/right, then diverged; mean θ; canonical
//! point), so the index of an attractor is stable between runs and independent of instance order.

use super::period::{CHAOTIC, DIVERGED, MAX_PERIOD};
use crate::job::{Instance, Job, Plan, Record};
use crate::model::{Coeffs, Current, Driven};
use crate::with_torque_law;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::HashMap;

/// Tolerances of attractor identity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentityTolerance {
    /// Bin size and matching tolerance on Poincaré θ, rad.
    pub theta: f64,
    /// Bin size and matching tolerance on Poincaré ω, rad/s.
    pub omega: f64,
    /// A chaotic record with |mean θ| at most this (rad) is both-sided.
    pub side: f64,
}

/// Default bin on θ, rad: converged records of one cycle scatter by the period test's tolerance
/// (1e-4 rad) divided by the per-period contraction `1 − ρ^p`, up to a few 1e-3 rad at 10 Hz;
/// distinct attractors of this system are tenths of a radian apart.
pub const DEFAULT_THETA: f64 = 1e-2;
/// Default bin on ω, rad/s (ten times the θ bin, like the period test's tolerances).
pub const DEFAULT_OMEGA: f64 = 1e-1;
/// Default side threshold of chaotic records, rad (one-sided orbits here have |mean θ| ≈ 0.2 rad).
pub const DEFAULT_SIDE: f64 = 0.05;

impl Default for IdentityTolerance {
    fn default() -> Self {
        IdentityTolerance {
            theta: DEFAULT_THETA,
            omega: DEFAULT_OMEGA,
            side: DEFAULT_SIDE,
        }
    }
}

/// Where a chaotic attractor lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Mean θ below −side.
    Left,
    /// |mean θ| at most side.
    Both,
    /// Mean θ above +side.
    Right,
}

/// What kind of attractor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum AttractorKind {
    /// A p-cycle of the stroboscopic map.
    Periodic {
        /// The period p, 1..=10.
        period: u8,
    },
    /// No period ≤ 10, on one side or both.
    Chaotic {
        /// The side.
        side: Side,
    },
    /// Non-finite or runaway states.
    Diverged,
}

impl AttractorKind {
    /// The record label of this kind (p, 0 chaotic, −1 diverged).
    pub fn label(self) -> i8 {
        match self {
            AttractorKind::Periodic { period } => period as i8,
            AttractorKind::Chaotic { .. } => CHAOTIC,
            AttractorKind::Diverged => DIVERGED,
        }
    }

    /// Sort rank: periods first, then chaotic left, both, right, then diverged.
    fn rank(self) -> u32 {
        match self {
            AttractorKind::Periodic { period } => period as u32,
            AttractorKind::Chaotic { side } => MAX_PERIOD as u32 + 1 + side as u32,
            AttractorKind::Diverged => MAX_PERIOD as u32 + 4,
        }
    }

    /// A short name: `period-4`, `chaotic-left`, `diverged`.
    pub fn name(self) -> String {
        match self {
            AttractorKind::Periodic { period } => format!("period-{period}"),
            AttractorKind::Chaotic { side } => {
                format!("chaotic-{}", format!("{side:?}").to_lowercase())
            }
            AttractorKind::Diverged => "diverged".into(),
        }
    }
}

/// One attractor found among the records.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Attractor {
    /// Its kind.
    pub kind: AttractorKind,
    /// Number of records that reached it.
    pub count: usize,
    /// Mean over its records of their mean θ, rad.
    pub mean_theta: f64,
    /// Mean over its records of their amplitude θm, rad.
    pub amplitude: f64,
    /// The representative record's canonical Poincaré point (NaN for chaotic and diverged).
    pub canonical: [f64; 2],
    /// The Poincaré cycle recovered from the representative, starting at its smallest-θ point
    /// (empty for chaotic and diverged, and when it was not recovered).
    pub cycle: Vec<[f64; 2]>,
    /// Index of the representative record (the first record of the attractor's first group).
    pub representative: usize,
}

/// The attractors of a set of records and the attractor of each record.
#[derive(Clone, Debug)]
pub struct Clustering {
    /// The attractors, in their stable order.
    pub attractors: Vec<Attractor>,
    /// For each record, the index of its attractor in `attractors`.
    pub index: Vec<u32>,
    /// Entries of the bin hash (a measure of memory; at most a few per attractor).
    pub bins: usize,
}

/// Which groups get their cycle recovered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cycles {
    /// Every periodic group when there are several (enough to decide identity), none otherwise.
    WhenAmbiguous,
    /// Every periodic attractor (for reports listing the Poincaré points).
    All,
}

type Bin = (i8, i64, i64);

fn bin_of(tol: &IdentityTolerance, label: i8, p: [f64; 2]) -> Bin {
    (
        label,
        (p[0] / tol.theta).floor() as i64,
        (p[1] / tol.omega).floor() as i64,
    )
}

fn close(tol: &IdentityTolerance, a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() <= tol.theta && (a[1] - b[1]).abs() <= tol.omega
}

/// Whether two cycles coincide as sets: every point of each is within `tol` of a point of the other.
pub fn cycles_match(tol: &IdentityTolerance, a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    let covers =
        |x: &[[f64; 2]], y: &[[f64; 2]]| x.iter().all(|&p| y.iter().any(|&q| close(tol, p, q)));
    !a.is_empty() && a.len() == b.len() && covers(a, b) && covers(b, a)
}

/// The cycle reduced to its least period: the first q points, for the smallest q dividing p with
/// every `x_k` within `tol` of `x_{k+q}`.
///
/// A record's label p can exceed the true period q of its attractor: an orbit spiralling into a
/// q-cycle (complex Floquet multipliers) passes the period test at the lag p where the spiral
/// nearly returns, before it passes at q. The recovered cycle, integrated from a state closer to
/// the attractor, shows the true period.
pub fn least_cycle(tol: &IdentityTolerance, mut cycle: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let p = cycle.len();
    if let Some(q) = (1..p)
        .find(|&q| p.is_multiple_of(q) && (0..p - q).all(|k| close(tol, cycle[k], cycle[k + q])))
    {
        cycle.truncate(q);
    }
    cycle
}

/// Rotates a cycle so that it starts at its smallest-θ point (ties by ω).
pub fn canonical_rotation(cycle: &mut [[f64; 2]]) {
    let start = (0..cycle.len())
        .min_by(|&i, &j| {
            cycle[i][0]
                .total_cmp(&cycle[j][0])
                .then(cycle[i][1].total_cmp(&cycle[j][1]))
        })
        .unwrap_or(0);
    cycle.rotate_left(start);
}

struct Group {
    kind: AttractorKind,
    rep: usize,
    point: [f64; 2],
    count: usize,
    sum_mean: f64,
    sum_amp: f64,
}

fn find(parent: &mut [u32], mut g: u32) -> u32 {
    while parent[g as usize] != g {
        parent[g as usize] = parent[parent[g as usize] as usize];
        g = parent[g as usize];
    }
    g
}

const NEIGHBOURS: [(i64, i64); 8] = [
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
];

/// Clusters `records` into attractors.
///
/// `cycle_of(i)` must return the Poincaré cycle (p points) of record `i`, a periodic record; it is
/// called once per group that needs it (see [`Cycles`]), in parallel. [`record_cycle`] builds it
/// from a job by re-integration.
pub fn cluster(
    records: &[Record],
    tol: &IdentityTolerance,
    cycles: Cycles,
    cycle_of: &(dyn Fn(usize) -> Vec<[f64; 2]> + Sync),
) -> Clustering {
    let mut groups: Vec<Group> = Vec::new();
    let mut bins: HashMap<Bin, u32> = HashMap::new();
    let mut special: HashMap<AttractorKind, u32> = HashMap::new();
    let mut index = Vec::with_capacity(records.len());
    let new_group = |groups: &mut Vec<Group>, kind, rep, point| {
        groups.push(Group {
            kind,
            rep,
            point,
            count: 0,
            sum_mean: 0.0,
            sum_amp: 0.0,
        });
        (groups.len() - 1) as u32
    };
    for (i, r) in records.iter().enumerate() {
        let periodic =
            (1..=MAX_PERIOD as i8).contains(&r.label) && r.poincare.iter().all(|v| v.is_finite());
        let g = if periodic {
            let b = bin_of(tol, r.label, r.poincare);
            match bins.get(&b) {
                Some(&g) => g,
                None => {
                    let near = NEIGHBOURS.iter().find_map(|&(di, dj)| {
                        let g = *bins.get(&(b.0, b.1 + di, b.2 + dj))?;
                        close(tol, groups[g as usize].point, r.poincare).then_some(g)
                    });
                    let g = near.unwrap_or_else(|| {
                        new_group(
                            &mut groups,
                            AttractorKind::Periodic {
                                period: r.label as u8,
                            },
                            i,
                            r.poincare,
                        )
                    });
                    bins.insert(b, g);
                    g
                }
            }
        } else {
            let kind = if r.label == CHAOTIC && r.mean_theta.is_finite() {
                let side = if r.mean_theta < -tol.side {
                    Side::Left
                } else if r.mean_theta > tol.side {
                    Side::Right
                } else {
                    Side::Both
                };
                AttractorKind::Chaotic { side }
            } else {
                AttractorKind::Diverged
            };
            *special
                .entry(kind)
                .or_insert_with(|| new_group(&mut groups, kind, i, [f64::NAN; 2]))
        };
        let grp = &mut groups[g as usize];
        grp.count += 1;
        if r.label != DIVERGED {
            grp.sum_mean += r.mean_theta;
            grp.sum_amp += r.amplitude;
        }
        index.push(g);
    }

    // Recover cycles where needed, reduced to their least period.
    let periodic = |g: &Group| matches!(g.kind, AttractorKind::Periodic { .. });
    let several = groups.iter().filter(|g| periodic(g)).count() > 1;
    let wanted: Vec<usize> = (0..groups.len())
        .filter(|&g| periodic(&groups[g]) && (cycles == Cycles::All || several))
        .collect();
    let recovered: Vec<Vec<[f64; 2]>> = wanted
        .par_iter()
        .map(|&g| {
            let mut c = least_cycle(tol, cycle_of(groups[g].rep));
            canonical_rotation(&mut c);
            c
        })
        .collect();
    let mut cycle: Vec<Vec<[f64; 2]>> = vec![Vec::new(); groups.len()];
    for (g, c) in wanted.into_iter().zip(recovered) {
        if !c.is_empty() {
            groups[g].kind = AttractorKind::Periodic {
                period: c.len() as u8,
            };
        }
        cycle[g] = c;
    }

    // Merge groups whose cycles coincide as sets, through a hash of quantised cycle points.
    let mut parent: Vec<u32> = (0..groups.len() as u32).collect();
    let mut points: HashMap<Bin, Vec<u32>> = HashMap::new();
    for g in 0..groups.len() {
        if cycle[g].is_empty() {
            continue;
        }
        let label = groups[g].kind.label();
        let mut candidates: Vec<u32> = Vec::new();
        for &p in &cycle[g] {
            let b = bin_of(tol, label, p);
            for (di, dj) in NEIGHBOURS.iter().copied().chain([(0, 0)]) {
                if let Some(list) = points.get(&(b.0, b.1 + di, b.2 + dj)) {
                    candidates.extend(list);
                }
            }
        }
        candidates.sort_unstable();
        candidates.dedup();
        for h in candidates {
            if cycles_match(tol, &cycle[g], &cycle[h as usize]) {
                let (a, b) = (find(&mut parent, g as u32), find(&mut parent, h));
                parent[a.max(b) as usize] = a.min(b);
            }
        }
        for &p in &cycle[g] {
            let list = points.entry(bin_of(tol, label, p)).or_default();
            if !list.contains(&(g as u32)) {
                list.push(g as u32);
            }
        }
    }

    // One attractor per root, sorted stably.
    let mut root_of: Vec<u32> = (0..groups.len() as u32)
        .map(|g| find(&mut parent, g))
        .collect();
    let mut attractors: Vec<(u32, Attractor)> = Vec::new();
    let mut slot: HashMap<u32, usize> = HashMap::new();
    for g in 0..groups.len() {
        let root = root_of[g];
        let k = *slot.entry(root).or_insert_with(|| {
            let r = &groups[root as usize];
            attractors.push((
                root,
                Attractor {
                    kind: r.kind,
                    count: 0,
                    mean_theta: 0.0,
                    amplitude: 0.0,
                    canonical: r.point,
                    cycle: cycle[root as usize].clone(),
                    representative: r.rep,
                },
            ));
            attractors.len() - 1
        });
        let a = &mut attractors[k].1;
        a.count += groups[g].count;
        a.mean_theta += groups[g].sum_mean;
        a.amplitude += groups[g].sum_amp;
    }
    for (_, a) in attractors.iter_mut() {
        let n = a.count.max(1) as f64;
        if a.kind == AttractorKind::Diverged {
            a.mean_theta = f64::NAN;
            a.amplitude = f64::NAN;
        } else {
            a.mean_theta /= n;
            a.amplitude /= n;
        }
    }
    attractors.sort_by(|(_, a), (_, b)| order(a, b));
    let mut final_index = vec![0u32; groups.len()];
    for (k, (root, _)) in attractors.iter().enumerate() {
        final_index[*root as usize] = k as u32;
    }
    for r in root_of.iter_mut() {
        *r = final_index[*r as usize];
    }
    for g in index.iter_mut() {
        *g = root_of[*g as usize];
    }
    Clustering {
        attractors: attractors.into_iter().map(|(_, a)| a).collect(),
        index,
        bins: bins.len(),
    }
}

/// The stable order of attractors: kind rank, mean θ, canonical point.
fn order(a: &Attractor, b: &Attractor) -> Ordering {
    a.kind
        .rank()
        .cmp(&b.kind.rank())
        .then(a.mean_theta.total_cmp(&b.mean_theta))
        .then(a.canonical[0].total_cmp(&b.canonical[0]))
        .then(a.canonical[1].total_cmp(&b.canonical[1]))
}

/// `count` stroboscopic points `x_0 = start, x_1 = P(start), …` of `instance` under `job` and the
/// plan's steps per period, integrated on the CPU f64 reference path from the start of a period.
pub fn strobe_points(
    job: &Job,
    plan: &Plan,
    instance: &Instance,
    start: [f64; 2],
    count: usize,
) -> Vec<[f64; 2]> {
    let current = Current {
        kind: job.current,
        amplitude: instance.amplitude,
        duty: job.duty,
    };
    let n = plan.steps(instance.f);
    with_torque_law!(job.model, L => {
        let sys = Driven::<f64, L>::new(Coeffs::new(&job.params), current, instance.f, n);
        let mut x = start;
        (0..count)
            .map(|k| {
                if k > 0 {
                    x = sys.periods(x, 1);
                }
                x
            })
            .collect()
    })
}

/// The cycle of record `i` of `job` (its p stroboscopic points from its final state), recovered
/// with [`strobe_points`]; empty for a record that is not periodic.
pub fn record_cycle(job: &Job, plan: &Plan, records: &[Record], i: usize) -> Vec<[f64; 2]> {
    let r = &records[i];
    if !(1..=MAX_PERIOD as i8).contains(&r.label) {
        return Vec::new();
    }
    strobe_points(
        job,
        plan,
        &job.instances[i],
        r.final_state,
        r.label as usize,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(label: i8, p: [f64; 2], mean: f64) -> Record {
        Record {
            label,
            mean_theta: mean,
            amplitude: 0.1,
            lyapunov: f64::NAN,
            periods: 100,
            final_state: p,
            poincare: p,
        }
    }

    #[test]
    fn bin_boundary_does_not_split() {
        let tol = IdentityTolerance::default();
        let a = rec(1, [0.1 - 1e-9, 0.0], 0.1);
        let b = rec(1, [0.1 + 1e-9, 0.0], 0.1);
        let c = cluster(&[a, b], &tol, Cycles::WhenAmbiguous, &|_| unreachable!());
        assert_eq!(c.attractors.len(), 1);
        assert_eq!(c.index, vec![0, 0]);
    }

    #[test]
    fn least_cycle_reduces_spiral_labels() {
        let tol = IdentityTolerance::default();
        let p1 = vec![[0.2, 1.0], [0.2001, 1.001], [0.1999, 0.999], [0.2, 1.0]];
        assert_eq!(least_cycle(&tol, p1).len(), 1);
        let p2 = vec![
            [0.2, 1.0],
            [-0.2, -1.0],
            [0.2, 1.0],
            [-0.2, -1.0],
            [0.2, 1.0],
            [-0.2, -1.0],
        ];
        assert_eq!(least_cycle(&tol, p2), vec![[0.2, 1.0], [-0.2, -1.0]]);
        let p3 = vec![[0.0, 0.0], [0.1, 0.0], [0.3, 0.0]];
        assert_eq!(least_cycle(&tol, p3).len(), 3);
    }

    #[test]
    fn chaotic_sides_and_diverged() {
        let tol = IdentityTolerance::default();
        let rs = [
            rec(0, [0.0; 2], 0.2),
            rec(0, [0.0; 2], -0.2),
            rec(0, [0.0; 2], 0.01),
            rec(-1, [f64::NAN; 2], f64::NAN),
        ];
        let c = cluster(&rs, &tol, Cycles::All, &|_| unreachable!());
        let kinds: Vec<String> = c.attractors.iter().map(|a| a.kind.name()).collect();
        assert_eq!(
            kinds,
            ["chaotic-left", "chaotic-both", "chaotic-right", "diverged"]
        );
        assert_eq!(c.index, vec![2, 0, 1, 3]);
    }
}
