//! `magpend sweep` as one call: [`SweepRun`] (what the command asks for: physics, the swept axis,
//! the fixed values, direction, initial condition) and [`run`] (checks, cost, folder claim,
//! computation, outputs).

use super::{compute, write_outputs, Direction, SweepAxis, SweepResult, SweepSpec};
use crate::engine::select::EngineChoice;
use crate::engine::Engine;
use crate::job::{parse, Job, Plan, PointRange, DEFAULT_F, DEFAULT_IC, DEFAULT_IM};
use crate::model::{CurrentKind, Params, TorqueModel};
use crate::observe::Observer;
use crate::products::driver::{self, Dest, ProductError};
use serde::Serialize;
use serde_json::json;

/// A swept axis `im:MIN:MAX:N` or `f:MIN:MAX:N`: the parameter and its points, ends included.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SweepRange {
    /// The parameter.
    pub axis: SweepAxis,
    /// Its points, ends included.
    pub range: PointRange,
}

impl SweepRange {
    /// Parses `im:MIN:MAX:N` or `f:MIN:MAX:N` (N >= 2 points, ends included; f > 0).
    pub fn parse(s: &str) -> Result<Self, String> {
        let (name, rest) = s
            .split_once(':')
            .ok_or_else(|| format!("'{s}' is not im:MIN:MAX:N or f:MIN:MAX:N (e.g. im:0:2:400)"))?;
        let axis = match name.trim() {
            "im" => SweepAxis::Im,
            "f" => SweepAxis::F,
            other => {
                return Err(format!(
                    "axis '{other}' in '{s}' is unknown: expected im or f"
                ))
            }
        };
        let range = parse::point_range(rest)?;
        if axis == SweepAxis::F && range.min <= 0.0 {
            return Err(format!(
                "f minimum {} in '{s}' is invalid: expected frequencies > 0 Hz",
                range.min
            ));
        }
        Ok(SweepRange { axis, range })
    }

    /// This range as `--axis` writes it.
    fn text(&self) -> String {
        let name = match self.axis {
            SweepAxis::Im => "im",
            SweepAxis::F => "f",
        };
        let r = self.range;
        format!("{name}:{}:{}:{}", r.min, r.max, r.n)
    }
}

/// What `magpend sweep` computes (serialised, with the plan and the engine's identity, as the
/// settings of its folder).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepRun {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape (sine or square: a sweep needs a forcing period).
    pub current: CurrentKind,
    /// Duty of the square current (0.5 for the others).
    pub duty: f64,
    /// The swept parameter and its points.
    pub axis: SweepRange,
    /// Fixed frequencies of an I_m sweep, Hz (one sweep each; `None`: [`DEFAULT_F`]); refused
    /// with an f sweep.
    pub f: Option<Vec<f64>>,
    /// Fixed amplitudes of an f sweep, A (one sweep each; `None`: [`DEFAULT_IM`]); refused with
    /// an I_m sweep.
    pub im: Option<Vec<f64>>,
    /// How steps are chained.
    pub direction: Direction,
    /// Initial condition (θ0, ω0) of the first step (of every step when independent).
    pub ic: [f64; 2],
    /// The engine asked for, recorded in `meta.json` beside the engine that computed (`None`:
    /// not recorded).
    #[serde(skip)]
    pub engine_choice: Option<EngineChoice>,
}

impl SweepRun {
    /// The defaults of `magpend sweep` along `axis`: Table 1, model charges, sine current, both
    /// directions from (0.1, 0) at the default fixed value.
    pub fn new(axis: SweepRange) -> Self {
        SweepRun {
            params: Params::paper(),
            model: TorqueModel::Charges,
            current: CurrentKind::Sine,
            duty: 0.5,
            axis,
            f: None,
            im: None,
            direction: Direction::Both,
            ic: DEFAULT_IC,
            engine_choice: None,
        }
    }

    /// The sweep to compute: the checked axis, the fixed values (given, or the default) and
    /// the initial condition.
    pub fn sweep(&self) -> Result<SweepSpec, ProductError> {
        let join = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        SweepRange::parse(&self.axis.text())
            .map_err(|e| ProductError::invalid(format!("--axis: {e}")))?;
        let fixed = match self.axis.axis {
            SweepAxis::Im => {
                if let Some(im) = &self.im {
                    return Err(ProductError::invalid(format!("--im {} conflicts with --axis im:...: expected --f for the fixed frequency of an I_m sweep", join(im))));
                }
                self.f.clone().unwrap_or_else(|| vec![DEFAULT_F])
            }
            SweepAxis::F => {
                if let Some(f) = &self.f {
                    return Err(ProductError::invalid(format!("--f {} conflicts with --axis f:...: expected --im for the fixed amplitude of an f sweep", join(f))));
                }
                self.im.clone().unwrap_or_else(|| vec![DEFAULT_IM])
            }
        };
        let (flag, positive) = match self.axis.axis {
            SweepAxis::Im => ("f", true),
            SweepAxis::F => ("im", false),
        };
        if let Some(&v) = fixed
            .iter()
            .find(|v| !v.is_finite() || (positive && **v <= 0.0))
        {
            return Err(ProductError::invalid(format!(
                "--{flag} {v} is out of range: expected {}",
                if positive {
                    "frequencies > 0 Hz"
                } else {
                    "finite amplitudes (A)"
                }
            )));
        }
        if fixed.is_empty() {
            return Err(ProductError::invalid(format!(
                "--{flag} lists no value: expected at least one"
            )));
        }
        if !self.ic.iter().all(|v| v.is_finite()) {
            return Err(ProductError::invalid(format!(
                "--ic {},{} is not finite: expected finite numbers (rad, rad/s)",
                self.ic[0], self.ic[1]
            )));
        }
        Ok(SweepSpec {
            axis: self.axis.axis,
            values: self.axis.range.points(),
            fixed,
            ic: self.ic,
            direction: self.direction,
        })
    }

    /// Steps in all (points × branches): the length of a progress bar.
    pub fn steps(&self) -> Result<u64, ProductError> {
        let sweep = self.sweep()?;
        Ok((SweepResult::branch_count(&sweep) * sweep.values.len()) as u64)
    }

    /// The physics of every step (its instances are the sweep's).
    fn base(&self) -> Job {
        Job {
            params: self.params.clone(),
            model: self.model,
            current: self.current,
            duty: self.duty,
            instances: Vec::new(),
        }
    }
}

/// `magpend sweep`: checks `spec` (axis, fixed values, current, duty) and `plan`, checks the cost
/// of every branch to its last period against `dest.max_steps` and the memory, claims `dest.dir`
/// for `sweep` and runs the branches on `engine` (progress to `observer`, one instance per step),
/// then writes the outputs ([`write_outputs`]).
pub fn run(
    spec: &SweepRun,
    plan: &Plan,
    engine: &dyn Engine,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<SweepResult, ProductError> {
    let sweep = spec.sweep()?;
    if spec.current == CurrentKind::Dc {
        return Err(ProductError::invalid(format!(
            "--{}",
            super::super::NoForcingPeriod {
                purpose: "to sweep"
            }
        )));
    }
    driver::check_duty(spec.current, spec.duty)?;
    driver::check_plan(plan)?;
    let branches = SweepResult::branch_count(&sweep);
    let groups: Vec<(f64, u64)> = match sweep.axis {
        SweepAxis::F => sweep.values.iter().map(|&f| (f, branches as u64)).collect(),
        SweepAxis::Im => sweep
            .fixed
            .iter()
            .map(|&f| {
                (
                    f,
                    (branches * sweep.values.len()) as u64 / sweep.fixed.len().max(1) as u64,
                )
            })
            .collect(),
    };
    let kept = (branches * sweep.values.len()) as u64;
    driver::check_cost(plan, &groups, engine, kept, dest.max_steps)?;
    let mut identity = driver::settings_of(spec);
    identity["plan"] = json!(plan);
    identity["engine"] = engine.identity();
    let out = driver::claim(dest, "sweep", &identity)?;
    let base = spec.base();
    let res = compute(engine, &base, plan, &sweep, observer)?;
    let r = spec.axis.range;
    let mut settings = json!({
        "model": base.model,
        "current": base.current,
        "duty": base.duty,
        "fixed": sweep.fixed,
        "direction": sweep.direction,
        "ic": {"theta0_rad": sweep.ic[0], "omega0_rad_per_s": sweep.ic[1]},
        "engine": res.engine,
        "axis": {"name": sweep.axis, "min": r.min, "max": r.max, "n": r.n},
    });
    if let Some(choice) = &spec.engine_choice {
        crate::io::sidecar::extend(&mut settings, &json!(choice));
    }
    write_outputs(dest.dir, &base, plan, &res, settings)?;
    out.finish()?;
    Ok(res)
}
