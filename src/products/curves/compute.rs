//! The computation of `curves`: a request (where the seeds come from, the kinds, the box, N's
//! step rule, the continuation settings) and its result (the curves, the seeds merged into them,
//! what was skipped and why); one unit of progress per seed (a file's point or a map's boundary
//! pair), the stop asked between them.

use super::super::driver::ProductError;
use super::super::orbit::cost;
use crate::integrate::StepsPerPeriod;
use crate::observe::{Event, Observer};
use crate::orbit::curve::seeds::{
    boundary_pairs, crosses_pair, locate_pair, on_curve, seeds_of_file,
};
use crate::orbit::curve::trace::SeedRecord;
use crate::orbit::curve::{trace, BifurcationsFile, Curve, MapCells, ParamBox, Seed};
use crate::orbit::{BifurcationKind, ContinuationSettings, OrbitError};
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
    /// Largest RK4 step, s (`None`: the source's).
    pub dt_max: Option<f64>,
    /// Least steps per period (`None`: the source's).
    pub min_steps: Option<u32>,
    /// The continuation's settings.
    pub settings: ContinuationSettings,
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
    settings: &'a ContinuationSettings,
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

/// Most points a map's boundary pair is located with (one direction, towards the other cell).
pub const LOCATE_POINTS: usize = 200;

/// The box a run's curves stay in, and N (fixed along every curve) with the step rule it
/// came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxSteps {
    /// The box.
    pub bx: ParamBox,
    /// Steps per period: the step rule at the box's lowest f.
    pub n: StepsPerPeriod,
    /// The largest RK4 step of the rule, s.
    pub dt_max: f64,
    /// The least steps per period of the rule.
    pub min_steps: u32,
}

/// The box, N and its step rule of a request: the box given or [`default_box`], the step rule
/// of the request, else of the source, at the box's lowest f; refused when
/// no kind is asked for, the box is not physical or N does not fit the step counter.
pub fn steps_of(req: &CurvesRequest) -> Result<BoxSteps, ProductError> {
    if req.kinds.is_empty() {
        return Err(ProductError::invalid(
            "no kind of curve asked for: expected fold, pd, ns or all",
        ));
    }
    let bx = req.bx.unwrap_or_else(|| default_box(&req.start));
    bx.validate()?;
    let (src_dt, src_min) = match &req.start {
        CurvesStart::Bifurcations(b) => (b.dt_max, b.min_steps),
        CurvesStart::Map(m) => (m.dt_max, m.min_steps),
    };
    let dt_max = req.dt_max.unwrap_or(src_dt);
    let min_steps = req.min_steps.unwrap_or(src_min);
    if !(dt_max.is_finite() && dt_max > 0.0) {
        return Err(ProductError::invalid(format!(
            "dt_max {dt_max} s is invalid: expected a step > 0"
        )));
    }
    let n = cost::steps_per_period(bx.f.0, dt_max, min_steps)?;
    Ok(BoxSteps {
        bx,
        n,
        dt_max,
        min_steps,
    })
}

/// The settings of a map's boundary pair's location: the request's Newton settings, at most
/// [`LOCATE_POINTS`] points.
pub fn locate_settings(settings: &ContinuationSettings) -> ContinuationSettings {
    ContinuationSettings {
        newton: settings.newton,
        max_points: LOCATE_POINTS,
        ..ContinuationSettings::default()
    }
}

/// Runs a `curves` request; progress is one unit per seed (a file's point or a map's boundary
/// pair), the curves traced are reported as events; `observer.stop_requested()` is asked before
/// each seed (a stop is [`ProductError::Interrupted`]: nothing is kept, a run is computed in
/// memory).
pub fn run_curves(
    req: &CurvesRequest,
    observer: &dyn Observer,
) -> Result<CurvesResult, ProductError> {
    let BoxSteps {
        bx,
        n,
        dt_max,
        min_steps,
    } = steps_of(req)?;
    let mut t = Traced {
        curves: Vec::new(),
        skipped: Vec::new(),
        bx,
        settings: &req.settings,
        max_curves: req.max_curves,
        observer,
    };
    let mut pairs = None;
    let stop = |done: usize, total: usize| -> Result<(), ProductError> {
        if observer.stop_requested() {
            return Err(ProductError::Interrupted {
                done,
                total,
                unit: "seeds",
            });
        }
        Ok(())
    };
    match &req.start {
        CurvesStart::Bifurcations(file) => {
            let (seeds, skipped) = seeds_of_file(file, &req.kinds, &bx, n);
            t.skipped.extend(skipped);
            for (k, seed) in seeds.iter().enumerate() {
                stop(k, seeds.len())?;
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
            let branch = locate_settings(&req.settings);
            for (k, pair) in list.iter().enumerate() {
                stop(k, list.len())?;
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
