//! The outputs of `continue`: `branch.csv` (one row per branch, point and Poincaré point),
//! `branch.png` (see `figure.rs`) and `bifurcations.json` (every setting as [`ContinueSettings`],
//! the branches, their bifurcations, the sweep's jumps explained and the doubling cascade).

use super::super::sweep::SweepDir;
use super::compute::{ContinueRequest, ContinueResult};
use super::figure::write_branch_png;
use crate::io;
use crate::model::{CurrentKind, TorqueModel};
use crate::orbit::{Branch, ContinuationSettings, Direction, Parameter};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// How N is chosen along a continuation (recorded in `bifurcations.json`).
pub const STEPS_RULE: &str =
    "N fixed along the run: the step rule at the lowest f of the range (dt <= dt_max everywhere)";

/// The fixed parameter of a continuation and its value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixedValue {
    /// The parameter.
    pub name: Parameter,
    /// Its value, Hz or A.
    pub value: f64,
}

/// Every setting of a continuation, as `bifurcations.json` records it under `settings` (and
/// `curves` reads it back).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinueSettings {
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The continued parameter.
    pub axis: Parameter,
    /// Its range.
    pub range: [f64; 2],
    /// The fixed parameter.
    pub fixed: FixedValue,
    /// Which way from the start.
    pub direction: Direction,
    /// Switching at period doublings up to this period (0: none).
    pub switch_pd_up_to: usize,
    /// The continuation's settings.
    pub branch_settings: ContinuationSettings,
    /// N, fixed along the run.
    pub steps_per_period: u32,
    /// The RK4 step at the two ends of the range, s.
    pub dt_at_range_ends_s: [f64; 2],
    /// How N was chosen ([`STEPS_RULE`]).
    pub steps_rule: String,
    /// The start as given: an orbit.json, THETA0,OMEGA0 or a sweep folder.
    pub from: String,
    /// The sweep drawn over `branch.png` and whose jumps are explained, if any.
    pub overlay_sweep: Option<PathBuf>,
    /// Largest RK4 step, s.
    pub dt_max_s: f64,
    /// Least steps per period.
    pub min_steps: u32,
}

/// The settings of `req` as recorded: `from`, `overlay_sweep`, `dt_max` and `min_steps` are the
/// caller's inputs.
pub fn settings_of(
    req: &ContinueRequest,
    from: String,
    overlay_sweep: Option<PathBuf>,
    dt_max: f64,
    min_steps: u32,
) -> ContinueSettings {
    let map = &req.map;
    ContinueSettings {
        model: map.model,
        current: map.current.kind,
        duty: map.current.duty,
        axis: req.axis,
        range: [req.range.0, req.range.1],
        fixed: FixedValue {
            name: req.axis.other(),
            value: map.get(req.axis.other()),
        },
        direction: req.direction,
        switch_pd_up_to: req.switch_up_to,
        branch_settings: req.settings,
        steps_per_period: map.n.get(),
        dt_at_range_ends_s: {
            let (a, b) = req.dt_range();
            [a, b]
        },
        steps_rule: STEPS_RULE.to_string(),
        from,
        overlay_sweep,
        dt_max_s: dt_max,
        min_steps,
    }
}

/// Writes `branch.csv`, `branch.png` and `bifurcations.json` of a continuation into `dir`, with
/// `overlay` drawn over the figure.
pub fn write_continue(
    dir: &Path,
    req: &ContinueRequest,
    res: &ContinueResult,
    settings: &ContinueSettings,
    overlay: Option<&SweepDir>,
    wall_s: f64,
) -> Result<()> {
    let map = &req.map;
    let axis = req.axis;
    let fixed = map.get(axis.other());
    let branches: Vec<_> = res.branches.iter().map(|r| r.branch.clone()).collect();
    write_branch_csv(&dir.join("branch.csv"), &branches)?;
    let title = format!(
        "{} {}, {} = {fixed} {}",
        map.model.name(),
        map.current.kind.name(),
        axis.other().name(),
        axis.other().unit()
    );
    write_branch_png(
        &dir.join("branch.png"),
        &title,
        &branches,
        req.range,
        overlay,
    )?;
    io::sidecar::write(
        &dir.join("bifurcations.json"),
        &map.params,
        json!({
            "command": "continue",
            "settings": settings,
            "branches": res.branches.iter().enumerate().map(|(i, r)| json!({
                "branch": i,
                "period": r.branch.period,
                "parent": r.parent,
                "born_at": r.born_at,
                "points": r.branch.points.len(),
                "parameter_range": r.branch.parameter_span(),
                "ends": r.branch.ends,
            })).collect::<Vec<_>>(),
            "bifurcations": bifurcations_json(&branches),
            "jumps": res.jumps,
            "cascade": {"doublings": res.doublings, "ratios": res.ratios},
            "failed_starts": res.failed,
            "results": {"wall_time_s": wall_s},
        }),
    )
}

/// Writes `branch.csv`: one row per (branch, point, Poincaré point k).
pub fn write_branch_csv(path: &Path, branches: &[Branch]) -> Result<()> {
    let header = [
        "branch",
        "period",
        "point",
        "k",
        "param",
        "theta_rad",
        "omega_rad_per_s",
        "theta_m_rad",
        "mean_theta_rad",
        "stable",
        "abs_mu_max",
        "mu1_re",
        "mu1_im",
        "mu2_re",
        "mu2_im",
        "newton",
        "s",
    ];
    let e = |v: f64| format!("{v:.12e}");
    let rows = branches.iter().enumerate().flat_map(|(b, br)| {
        br.points.iter().enumerate().flat_map(move |(i, p)| {
            p.points.iter().enumerate().map(move |(k, x)| {
                let m = p.floquet.multipliers;
                vec![
                    b.to_string(),
                    br.period.to_string(),
                    i.to_string(),
                    k.to_string(),
                    e(p.parameter),
                    e(x[0]),
                    e(x[1]),
                    e(p.theta_m),
                    e(p.mean_theta),
                    (p.floquet.stable as u8).to_string(),
                    e(p.floquet.max_abs),
                    e(m[0].re),
                    e(m[0].im),
                    e(m[1].re),
                    e(m[1].im),
                    p.newton.to_string(),
                    e(p.s),
                ]
            })
        })
    });
    io::csv::write_rows(path, &header, rows)
}

/// The bifurcation points of `branches` as JSON objects (for bifurcations.json).
pub fn bifurcations_json(branches: &[Branch]) -> Value {
    let list: Vec<Value> = branches
        .iter()
        .enumerate()
        .flat_map(|(b, br)| {
            br.bifurcations.iter().map(move |x| {
                json!({
                    "branch": b,
                    "kind": x.kind,
                    "label": x.kind.short(),
                    "period": x.period,
                    "axis": br.axis,
                    "parameter": x.parameter,
                    "fixed": fixed_json(br),
                    "state": x.points.first(),
                    "points": x.points,
                    "multipliers": x.floquet.multipliers,
                    "abs_mu_max": x.floquet.max_abs,
                    "eigenvector": x.eigenvector,
                    "monodromy": x.monodromy,
                    "bracket": x.bracket,
                    "located": x.located,
                    "stable_before": x.stable_before,
                    "stable_after": x.stable_after,
                    "note": x.note,
                })
            })
        })
        .collect();
    Value::Array(list)
}

fn fixed_json(br: &Branch) -> Value {
    match br.axis {
        Parameter::Im => json!({"name": "f", "value": br.map.f, "unit": "Hz"}),
        Parameter::F => json!({"name": "im", "value": br.map.current.amplitude, "unit": "A"}),
    }
}
