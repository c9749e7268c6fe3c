//! The library call behind `magpend curves`: a request (where the seeds come from, the kinds, the
//! box, N's step rule, the continuation settings) and its result (the curves, the seeds merged
//! into them, what was skipped and why).

use super::super::branch::BranchSettings;
use super::super::error::OrbitError;
use super::super::BifurcationKind;
use super::inputs::{BifurcationsFile, MapCells};
use super::seeds::{boundary_pairs, crosses_pair, locate_pair, on_curve, seeds_of_file};
use super::trace::{trace, Curve, CurveSettings, ParamBox, Seed, SeedRecord};
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::integrate::StepsPerPeriod;
use crate::observe::{Event, Observer};
use std::collections::BTreeMap;

/// Where the seeds come from.
#[derive(Clone, Debug, PartialEq)]
pub enum CurvesStart {
    /// The bifurcation points of a `magpend continue` run.
    Bifurcations(Box<BifurcationsFile>),
    /// The label boundaries of a map.
    Map(Box<MapCells>),
}

/// A `curves` request.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvesRequest {
    /// The seeds' source.
    pub start: CurvesStart,
    /// The kinds of curve to trace.
    pub kinds: Vec<BifurcationKind>,
    /// The box (`None`: [`default_box`]).
    pub bx: Option<ParamBox>,
    /// Largest RK4 step, s (`None`: the source's, else the default).
    pub dt_max: Option<f64>,
    /// Least steps per period (`None`: the source's, else the default).
    pub min_steps: Option<u32>,
    /// The continuation's settings.
    pub settings: CurveSettings,
    /// Most curves traced.
    pub max_curves: usize,
}

/// What became of a map's boundary cell pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairCounts {
    /// Boundary pairs (p | 2p, p | chaotic).
    pub total: usize,
    /// Pairs a curve traced before crosses (not located again).
    pub crossed: usize,
    /// Pairs whose located point lay on a curve already traced (merged into it).
    pub merged: usize,
    /// Pairs that started a curve.
    pub traced: usize,
    /// Pairs without a seed, counted by reason.
    pub failed: BTreeMap<String, usize>,
}

/// The result of a `curves` request.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvesResult {
    /// The box the curves stay in.
    pub bx: ParamBox,
    /// Steps per period along every curve (the step rule at the box's lowest f).
    pub n: StepsPerPeriod,
    /// The largest RK4 step used for N, s.
    pub dt_max: f64,
    /// The least steps per period used for N.
    pub min_steps: u32,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Seeds not traced, with why.
    pub skipped: Vec<String>,
    /// A map's boundary pairs (map seeds only).
    pub pairs: Option<PairCounts>,
}

/// The paper plane's f range, Hz (the default of `magpend map`).
pub const PLANE_F: (f64, f64) = (0.2, 10.0);
/// The paper plane's I_m range, A.
pub const PLANE_IM: (f64, f64) = (0.0, 5.0);

/// The default box: a map's extent; for a `bifurcations.json`, f from half its lowest point's
/// frequency to twice its highest (within the paper plane 0.2–10 Hz) and I_m over 0–5 A.
pub fn default_box(start: &CurvesStart) -> ParamBox {
    match start {
        CurvesStart::Map(m) => ParamBox {
            f: (m.f.min, m.f.max),
            im: (m.im.min, m.im.max),
        },
        CurvesStart::Bifurcations(b) => {
            let fs = b.entries.iter().map(|e| e.f);
            let lo = fs.clone().fold(f64::INFINITY, f64::min);
            let hi = fs.fold(f64::NEG_INFINITY, f64::max);
            let f = if lo.is_finite() {
                (
                    (0.5 * lo).clamp(PLANE_F.0, PLANE_F.1).min(lo),
                    (2.0 * hi).clamp(PLANE_F.0, PLANE_F.1).max(hi),
                )
            } else {
                PLANE_F
            };
            ParamBox { f, im: PLANE_IM }
        }
    }
}

/// The curves traced so far and what has been merged into them.
struct Traced<'a> {
    curves: Vec<Curve>,
    skipped: Vec<String>,
    bx: ParamBox,
    settings: &'a CurveSettings,
    max_curves: usize,
    observer: &'a dyn Observer,
}

/// What became of one seed.
enum Outcome {
    Merged,
    Traced,
    Failed(String),
}

impl Traced<'_> {
    /// Merges `seed` into the curve it lies on, or traces its curve.
    fn take(&mut self, seed: &Seed) -> Outcome {
        for c in &mut self.curves {
            if let Some(mirror) = on_curve(c, seed) {
                c.seeds.push(SeedRecord {
                    origin: seed.origin.clone(),
                    f: seed.map.f,
                    im: seed.map.current.amplitude,
                    theta: seed.state[0],
                    omega: seed.state[1],
                    mirror,
                    traced: false,
                });
                return Outcome::Merged;
            }
        }
        if self.curves.len() >= self.max_curves {
            let why = format!(
                "{}: the most curves ({}) are traced",
                seed.origin, self.max_curves
            );
            self.skipped.push(why.clone());
            return Outcome::Failed("the most curves are traced".into());
        }
        match trace(seed, &self.bx, self.settings) {
            Ok(mut c) => {
                c.id = self.curves.len();
                let line = format!(
                    "curve {}: {} P{}, {} points, f {:.6}..{:.6} Hz; ends: {}; {}",
                    c.id,
                    c.kind.name(),
                    c.period,
                    c.points.len(),
                    c.points.iter().map(|p| p.f).fold(f64::INFINITY, f64::min),
                    c.points
                        .iter()
                        .map(|p| p.f)
                        .fold(f64::NEG_INFINITY, f64::max),
                    c.ends[0],
                    c.ends[1]
                );
                self.observer.event(&Event::Note { text: &line });
                self.curves.push(c);
                Outcome::Traced
            }
            Err(e) => {
                self.skipped.push(format!("{}: {e}", seed.origin));
                Outcome::Failed(e.kind().to_string())
            }
        }
    }

    fn steps(&self) -> u64 {
        self.curves.iter().map(|c| c.steps).sum()
    }
}

/// Runs a `curves` request; progress is one unit per seed (a file's point or a map's boundary
/// pair), the curves traced are reported as events.
pub fn run_curves(
    req: &CurvesRequest,
    observer: &dyn Observer,
) -> Result<CurvesResult, OrbitError> {
    if req.kinds.is_empty() {
        return Err(OrbitError::Invalid(
            "no kind of curve asked for: expected fold, pd, ns or all".into(),
        ));
    }
    let bx = req.bx.unwrap_or_else(|| default_box(&req.start));
    bx.validate()?;
    let (src_dt, src_min) = match &req.start {
        CurvesStart::Bifurcations(b) => (b.dt_max, b.min_steps),
        CurvesStart::Map(m) => (Some(m.dt_max), Some(m.min_steps)),
    };
    let dt_max = req.dt_max.or(src_dt).unwrap_or(DEFAULT_DT_MAX);
    let min_steps = req.min_steps.or(src_min).unwrap_or(DEFAULT_MIN_STEPS);
    if !(dt_max.is_finite() && dt_max > 0.0) {
        return Err(OrbitError::Invalid(format!(
            "dt_max {dt_max} s is invalid: expected a step > 0"
        )));
    }
    let n = StepsPerPeriod::for_frequency(bx.f.0, dt_max, min_steps);
    let mut t = Traced {
        curves: Vec::new(),
        skipped: Vec::new(),
        bx,
        settings: &req.settings,
        max_curves: req.max_curves,
        observer,
    };
    let mut pairs = None;
    match &req.start {
        CurvesStart::Bifurcations(file) => {
            let (seeds, skipped) = seeds_of_file(file, &req.kinds, &bx, n);
            t.skipped.extend(skipped);
            for seed in &seeds {
                let before = t.steps();
                t.take(seed);
                observer.done(1, t.steps() - before);
            }
        }
        CurvesStart::Map(cells) => {
            let list = boundary_pairs(&cells.label, cells.im.n, cells.f.n);
            let mut counts = PairCounts {
                total: list.len(),
                ..PairCounts::default()
            };
            let branch = BranchSettings {
                newton: req.settings.newton,
                max_points: 200,
                ..BranchSettings::default()
            };
            for pair in &list {
                let before = t.steps();
                let crossed = t.curves.iter_mut().find(|c| {
                    c.period == pair.labels[0] as usize
                        && req.kinds.contains(&c.kind)
                        && crosses_pair(c, cells, pair)
                });
                if let Some(c) = crossed {
                    c.cell_pairs += 1;
                    counts.crossed += 1;
                    observer.done(1, 0);
                    continue;
                }
                match locate_pair(cells, pair, n, &req.kinds, &branch) {
                    Ok(seed) => match t.take(&seed) {
                        Outcome::Merged => counts.merged += 1,
                        Outcome::Traced => counts.traced += 1,
                        Outcome::Failed(why) => {
                            *counts
                                .failed
                                .entry(format!("curve not traced: {why}"))
                                .or_default() += 1
                        }
                    },
                    Err(e) => {
                        let why = match &e {
                            OrbitError::Invalid(m) => m.clone(),
                            other => format!("the cell's orbit: {}", other.kind()),
                        };
                        *counts.failed.entry(why).or_default() += 1;
                    }
                }
                observer.done(1, t.steps() - before);
            }
            for c in &mut t.curves {
                c.cell_pairs += c.seeds.len();
            }
            pairs = Some(counts);
        }
    }
    Ok(CurvesResult {
        bx,
        n,
        dt_max,
        min_steps,
        curves: t.curves,
        skipped: t.skipped,
        pairs,
    })
}
