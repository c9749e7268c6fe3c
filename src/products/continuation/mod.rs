//! The `continue` product: pseudo-arclength continuation of periodic orbits along I_m or f, with
//! their folds, period doublings, Neimark–Sacker and branch points, branch switching at period
//! doublings, and the explanation of a sweep's jumps ([`run`]).
//!
//! Module map: the spec here; `start.rs` checks it and builds the request (reading an orbit.json
//! or a sweep folder); `compute.rs` runs the branches ([`run_continue`]); `outputs.rs` and
//! `figure.rs` write `branch.csv`, `bifurcations.json` and `branch.png`; `read.rs` reads a
//! `bifurcations.json` back ([`read_bifurcations`], the seeds of `curves`).

mod compute;
mod figure;
mod outputs;
mod read;
mod start;

pub use compute::{
    run_continue, BranchRecord, ContinueRequest, ContinueResult, ContinueStart, MAX_SWITCHED,
};
pub use figure::{kind_color, write_branch_png};
pub use outputs::{
    bifurcations_json, settings_of, write_branch_csv, write_continue, ContinueSettings, FixedValue,
    STEPS_RULE,
};
pub use read::read_bifurcations;

use super::driver::{self, Dest, ProductError};
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::integrate::StepsPerPeriod;
use crate::model::{CurrentKind, Params, TorqueModel};
use crate::observe::Observer;
use crate::orbit::{ContinuationSettings, Direction, Parameter};
use std::path::PathBuf;
use std::time::Instant;

/// A continued parameter and its range `im:MIN:MAX` or `f:MIN:MAX`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisRange {
    /// The parameter.
    pub axis: Parameter,
    /// MIN.
    pub min: f64,
    /// MAX.
    pub max: f64,
}

impl AxisRange {
    /// Parses `im:MIN:MAX` (A, 0 ≤ MIN < MAX) or `f:MIN:MAX` (Hz, 0 < MIN < MAX).
    pub fn parse(s: &str) -> Result<AxisRange, String> {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(format!(
                "'{s}' is not im:MIN:MAX or f:MIN:MAX (e.g. im:0:2)"
            ));
        }
        let axis = match parts[0].trim() {
            "im" => Parameter::Im,
            "f" => Parameter::F,
            other => {
                return Err(format!(
                    "axis '{other}' in '{s}' is unknown: expected im or f"
                ))
            }
        };
        let finite = crate::job::parse::finite;
        let (min, max) = (finite(parts[1])?, finite(parts[2])?);
        AxisRange::new(axis, min, max).map_err(|e| format!("'{s}': {e}"))
    }

    /// The range MIN..MAX of `axis`, checked: finite, MIN < MAX, f > 0 Hz or I_m >= 0 A.
    pub fn new(axis: Parameter, min: f64, max: f64) -> Result<AxisRange, String> {
        if !(min.is_finite() && max.is_finite()) {
            return Err(format!(
                "range {min}:{max} is not finite: expected finite MIN < MAX"
            ));
        }
        if min >= max {
            return Err(format!(
                "MIN = {} is not below MAX = {}",
                crate::io::text::num(min),
                crate::io::text::num(max)
            ));
        }
        match axis {
            Parameter::F if min <= 0.0 => Err(format!(
                "f minimum {min} leaves the physical domain: expected frequencies > 0 Hz"
            )),
            Parameter::Im if min < 0.0 => Err(format!(
                "I_m minimum {min} leaves the physical domain: expected amplitudes >= 0 A"
            )),
            _ => Ok(AxisRange { axis, min, max }),
        }
    }
}

/// Where a continuation starts.
#[derive(Clone, Debug, PartialEq)]
pub enum ContinueFrom {
    /// The orbit of an `orbit.json` of `magpend orbit`.
    Orbit(PathBuf),
    /// An initial condition (θ0, ω0), rad and rad/s, run for the transient at the start value.
    Ic([f64; 2]),
    /// A `magpend sweep` folder: one orbit per stable segment of its branches.
    Sweep(PathBuf),
}

impl ContinueFrom {
    /// Parses a start: an existing file is an orbit.json, an existing folder a sweep, anything
    /// else `THETA0,OMEGA0`.
    pub fn parse(s: &str) -> Result<ContinueFrom, String> {
        let path = std::path::Path::new(s);
        if path.is_file() {
            return Ok(ContinueFrom::Orbit(path.to_path_buf()));
        }
        if path.is_dir() {
            return Ok(ContinueFrom::Sweep(path.to_path_buf()));
        }
        crate::job::parse::ic(s).map(ContinueFrom::Ic).map_err(|e| {
            format!("--from {s}: not an orbit.json, a sweep directory or THETA0,OMEGA0 ({e})")
        })
    }

    /// The start as text (`THETA0,OMEGA0`, or the path), as recorded.
    pub fn text(&self) -> String {
        match self {
            ContinueFrom::Orbit(p) | ContinueFrom::Sweep(p) => p.display().to_string(),
            ContinueFrom::Ic([t, w]) => format!("{t},{w}"),
        }
    }
}

/// What `magpend continue` computes.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinueSpec {
    /// The parameter set (`None`: the start's — an orbit.json's or a sweep's — else Table 1);
    /// one that differs from the start's is refused.
    pub params: Option<Params>,
    /// Torque model (must be the start file's).
    pub model: TorqueModel,
    /// Current shape (must be the start file's).
    pub current: CurrentKind,
    /// Duty of the square current (must be the start file's; 0.5 with the other currents).
    pub duty: f64,
    /// Largest RK4 step, s: N is the step rule at the lowest f of the run, fixed along it.
    pub dt_max: f64,
    /// Least steps per period.
    pub min_steps: u32,
    /// The continued parameter and its range.
    pub axis: AxisRange,
    /// The fixed frequency of an I_m continuation, Hz (default: the start's, else 3.2).
    pub f: Option<f64>,
    /// The fixed amplitude of an f continuation, A (default: the start's, else 0.2).
    pub im: Option<f64>,
    /// The start.
    pub from: ContinueFrom,
    /// The continued parameter's value where an initial condition starts (default: MIN).
    pub start: Option<f64>,
    /// The period of an initial condition's orbit (detected after the transient when absent).
    pub period: Option<usize>,
    /// Transient periods of an initial condition (default: 100 s of simulated time, at least 100).
    pub transient: Option<u64>,
    /// Which way from the start.
    pub direction: Direction,
    /// Switch onto the period-2p branch at every period doubling up to this period, and onto the
    /// other branch at every branch point (0: never switch).
    pub switch_pd: usize,
    /// The continuation's settings.
    pub settings: ContinuationSettings,
    /// A sweep folder of the same physics, axis and fixed value: drawn over `branch.png`, its
    /// jumps explained.
    pub overlay_sweep: Option<PathBuf>,
    /// Most RK4 steps of the start's search and of one branch (estimated before the run; see
    /// [`super::orbit::cost`]); the caller's `Dest::max_steps` holds too.
    pub max_steps: u64,
}

impl ContinueSpec {
    /// `magpend continue`'s defaults along `axis` from `from`.
    pub fn new(axis: AxisRange, from: ContinueFrom) -> Self {
        ContinueSpec {
            params: None,
            model: TorqueModel::Charges,
            current: CurrentKind::Sine,
            duty: 0.5,
            dt_max: DEFAULT_DT_MAX,
            min_steps: DEFAULT_MIN_STEPS,
            axis,
            f: None,
            im: None,
            from,
            start: None,
            period: None,
            transient: None,
            direction: Direction::Both,
            switch_pd: 0,
            settings: ContinuationSettings::default(),
            overlay_sweep: None,
            max_steps: super::orbit::cost::DEFAULT_MAX_STEPS,
        }
    }
}

/// What `continue` delivers.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinueReport {
    /// The branches, failed starts, jumps and cascade.
    pub result: ContinueResult,
    /// Every setting, as recorded in `bifurcations.json`.
    pub settings: ContinueSettings,
    /// The continued parameter.
    pub axis: Parameter,
    /// N, fixed along the run.
    pub n: StepsPerPeriod,
    /// Wall time of the continuation, s.
    pub wall_s: f64,
}

/// Continues the orbit(s) of `spec` and writes `branch.csv`, `branch.png` and
/// `bifurcations.json` into `dest.dir`.
///
/// The shape of every product (see [`super::driver`]) without a `Plan` or an engine: the
/// continuation's settings are in the spec and the integration is the CPU f64 reference path. In
/// order: the spec and its start are checked (a flag the start ignores, a start file's model,
/// current, duty, parameter set or fixed value that differs from the run's, a step control that
/// cannot step, each refused naming the value); the cost of the start's search and of one branch
/// is checked against `spec.max_steps` and `dest.max_steps` (see [`super::orbit::cost`]); the folder is claimed as
/// `continue`; the branches are computed (one unit of progress each, a stop asked between them)
/// and written.
pub fn run(
    spec: &ContinueSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<ContinueReport, ProductError> {
    let resolved = start::resolve(spec)?;
    resolved.check_cost(spec.max_steps.min(dest.max_steps))?;
    let settings = settings_of(
        &resolved.req,
        spec.from.text(),
        spec.overlay_sweep.clone(),
        spec.dt_max,
        spec.min_steps,
    );
    let out = driver::claim(dest, "continue", &resolved.claim_settings(&settings))?;
    let started = Instant::now();
    let result = run_continue(&resolved.req, observer)?;
    let wall_s = started.elapsed().as_secs_f64();
    write_continue(
        dest.dir,
        &resolved.req,
        &result,
        &settings,
        resolved.overlay.as_ref(),
        wall_s,
    )?;
    out.finish()?;
    Ok(ContinueReport {
        result,
        settings,
        axis: resolved.req.axis,
        n: resolved.req.map.n,
        wall_s,
    })
}
