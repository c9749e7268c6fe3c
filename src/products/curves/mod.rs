//! The `curves` product: curves of folds, period doublings and Neimark–Sacker points in the
//! (f, I_m) plane, continued in two parameters from the points of a `continue` run or from a
//! map's label boundaries ([`run`]).
//!
//! Module map: the spec here; `compute.rs` traces the curves of a request ([`run_curves`]);
//! `outputs.rs` writes `curves.json`, `curves.csv`, `curves.png` and `meta.json`; `read.rs`
//! reads a map folder's cells ([`read_map_cells`]; a `bifurcations.json` is read by
//! [`super::continuation::read_bifurcations`], beside its writer).

mod compute;
mod outputs;
mod read;

pub use compute::{
    default_box, locate_settings, run_curves, steps_of, BoxSteps, CurvesRequest, CurvesResult,
    CurvesStart, PairCounts, LOCATE_POINTS, PLANE_F, PLANE_IM,
};
pub use outputs::{
    kind_mark, settings_of, write_csv, write_curves, write_figure, BoxRecord, CurvesSettings,
    STEPS_RULE,
};
pub use read::read_map_cells;

use super::continuation::read_bifurcations;
use super::driver::{self, Dest, ProductError};
use super::orbit::{cost, with_params};
use crate::observe::{Event, Observer};
use crate::orbit::curve::seeds::boundary_pairs;
use crate::orbit::curve::ParamBox;
use crate::orbit::{BifurcationKind, ContinuationSettings};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Parses a box `FMIN:FMAX:IMIN:IMAX` (Hz, A; 0 < FMIN < FMAX, 0 ≤ IMIN < IMAX).
pub fn parse_box(s: &str) -> Result<ParamBox, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 4 {
        return Err(format!(
            "'{s}' is not FMIN:FMAX:IMIN:IMAX (Hz, A; e.g. 2:4:0:2)"
        ));
    }
    let v = parts
        .iter()
        .map(|p| crate::job::parse::finite(p))
        .collect::<Result<Vec<f64>, String>>()?;
    let bx = ParamBox {
        f: (v[0], v[1]),
        im: (v[2], v[3]),
    };
    bx.validate().map_err(|e| format!("'{s}': {e}"))?;
    Ok(bx)
}

/// Where the seeds of the curves come from.
#[derive(Clone, Debug, PartialEq)]
pub enum CurvesFrom {
    /// The bifurcations.json of `magpend continue` (or its folder): its points; the model,
    /// current, parameter set and step settings are the file's.
    Bifurcations(PathBuf),
    /// A `magpend map` folder: its label boundaries, located by continuation; the model,
    /// current, parameter set and step settings are the map's.
    Map(PathBuf),
}

/// What `magpend curves` computes.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvesSpec {
    /// The seeds' source.
    pub from: CurvesFrom,
    /// The kinds of curve to trace.
    pub kinds: Vec<BifurcationKind>,
    /// The box the curves stay in (`None`: [`default_box`]).
    pub bx: Option<ParamBox>,
    /// Largest RK4 step, s (`None`: the source's).
    pub dt_max: Option<f64>,
    /// Least steps per period (`None`: the source's).
    pub min_steps: Option<u32>,
    /// The continuation's settings ([`ContinuationSettings::curves`] are `magpend curves`').
    pub settings: ContinuationSettings,
    /// Most curves traced (further seeds are listed as skipped).
    pub max_curves: usize,
    /// Most RK4 steps of one curve, and of one map boundary pair's location (estimated before
    /// the run; see [`super::orbit::cost`]); the caller's `Dest::max_steps` holds too.
    pub max_steps: u64,
}

impl CurvesSpec {
    /// `magpend curves`' defaults from `from`: all three kinds, the source's box and steps.
    pub fn new(from: CurvesFrom) -> Self {
        CurvesSpec {
            from,
            kinds: vec![
                BifurcationKind::Fold,
                BifurcationKind::PeriodDoubling,
                BifurcationKind::NeimarkSacker,
            ],
            bx: None,
            dt_max: None,
            min_steps: None,
            settings: ContinuationSettings::curves(),
            max_curves: 64,
            max_steps: cost::DEFAULT_MAX_STEPS,
        }
    }
}

/// What `curves` delivers.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvesReport {
    /// The curves, the seeds merged into them and what was skipped.
    pub result: CurvesResult,
    /// Every setting, as recorded in `curves.json`.
    pub settings: CurvesSettings,
    /// The seeds' source.
    pub source: PathBuf,
    /// Wall time of the tracing, s.
    pub wall_s: f64,
}

/// The seeds' source of `spec`, read (a file's error is one line naming it).
fn read_start(from: &CurvesFrom) -> Result<(CurvesStart, &Path), ProductError> {
    let line = |e: anyhow::Error| ProductError::invalid(format!("{e:#}"));
    Ok(match from {
        CurvesFrom::Bifurcations(path) => (
            CurvesStart::Bifurcations(Box::new(read_bifurcations(path).map_err(line)?)),
            path,
        ),
        CurvesFrom::Map(dir) => (
            CurvesStart::Map(Box::new(read_map_cells(dir).map_err(line)?)),
            dir,
        ),
    })
}

/// Traces the curves of `spec` and writes `curves.json`, `curves.csv`, `curves.png` and
/// `meta.json` into `dest.dir`.
///
/// The shape of every product (see [`super::driver`]) without a `Plan` or an engine: the
/// continuation's settings are in the spec, the step rule is the source's (or the spec's), and
/// the integration is the CPU f64 reference path. In order: the spec is checked (kinds, the step
/// control, the source read and checked, the box physical and N within the step counter); the
/// cost of one curve (and of one boundary pair's location, for a map) is checked against
/// `spec.max_steps` and `dest.max_steps` (see [`super::orbit::cost`]); the folder is claimed as `curves`; the seeds are
/// traced (one unit of progress each, announced by [`Event::Units`], a stop asked between them)
/// and the curves written.
pub fn run(
    spec: &CurvesSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<CurvesReport, ProductError> {
    spec.settings.validate()?;
    if spec.max_curves == 0 {
        return Err(ProductError::invalid(
            "--max-curves 0 traces nothing: expected at least 1",
        ));
    }
    let (start, source) = read_start(&spec.from)?;
    let (params, title) = match &start {
        CurvesStart::Bifurcations(b) => (
            b.params.clone(),
            format!("{} {}", b.model.name(), b.current.name()),
        ),
        CurvesStart::Map(m) => (
            m.params.clone(),
            format!("{} {}", m.model.name(), m.current.name()),
        ),
    };
    let req = CurvesRequest {
        start,
        kinds: spec.kinds.clone(),
        bx: spec.bx,
        dt_max: spec.dt_max,
        min_steps: spec.min_steps,
        settings: spec.settings,
        max_curves: spec.max_curves,
    };
    let limit = spec.max_steps.min(dest.max_steps);
    let steps = steps_of(&req)?;
    let n = steps.n;
    // The units of progress, and the largest period of a seed.
    let (units, period) = match &req.start {
        CurvesStart::Bifurcations(b) => {
            let seeds = b.entries.iter().filter(|e| req.kinds.contains(&e.kind));
            (
                seeds.clone().count(),
                seeds.map(|e| e.period).max().unwrap_or(1),
            )
        }
        CurvesStart::Map(m) => {
            let pairs = boundary_pairs(&m.label, m.im.n, m.f.n);
            let p = pairs
                .iter()
                .map(|p| p.labels[0] as usize)
                .max()
                .unwrap_or(1);
            let (periods, terms) =
                cost::continuation_periods(1, &locate_settings(&req.settings), p);
            cost::check("the location of a boundary pair", n, periods, &terms, limit)?;
            (pairs.len(), p)
        }
    };
    let (periods, terms) = cost::continuation_periods(2, &req.settings, period);
    cost::check("a curve", n, periods, &terms, limit)?;
    let (from, seed_from) = match &spec.from {
        CurvesFrom::Bifurcations(p) => (Some(p.clone()), None),
        CurvesFrom::Map(d) => (None, Some(d.clone())),
    };
    let settings = settings_of(&req, steps, from, seed_from);
    let out = driver::claim(dest, "curves", &with_params(&json!(settings), &params))?;
    let what = match &req.start {
        CurvesStart::Bifurcations(_) => "seeds",
        CurvesStart::Map(_) => "cell pairs",
    };
    observer.event(&Event::Units {
        total: units as u64,
        what,
    });
    let started = Instant::now();
    let result = run_curves(&req, observer)?;
    let wall_s = started.elapsed().as_secs_f64();
    write_curves(dest.dir, &params, &result, &title, &settings, wall_s)?;
    out.finish()?;
    Ok(CurvesReport {
        result,
        settings,
        source: source.to_path_buf(),
        wall_s,
    })
}
