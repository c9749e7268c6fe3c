//! `magpend sweep`: a one-parameter orbit diagram and amplitude response along I_m or f (the
//! paper's Figs 6, 19, 23, 25), by continuation up and down or from one initial condition.

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs};
use super::parse::{self, PointRange};
use super::progress::Bar;
use crate::job::Job;
use crate::products::sweep::{self, Direction, SweepAxis, SweepResult, SweepSpec};
use anyhow::{bail, Result};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

/// Default fixed frequency of an I_m sweep, Hz.
const DEFAULT_F: f64 = 3.2;
/// Default fixed amplitude of an f sweep, A.
const DEFAULT_IM: f64 = 0.2;

/// A swept axis `im:MIN:MAX:N` or `f:MIN:MAX:N`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AxisArg {
    /// The parameter.
    pub axis: SweepAxis,
    /// Its points, ends included.
    pub range: PointRange,
}

/// Parses `im:MIN:MAX:N` or `f:MIN:MAX:N` (N >= 2 points, ends included; f > 0).
pub fn sweep_axis(s: &str) -> Result<AxisArg, String> {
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
    Ok(AxisArg { axis, range })
}

/// A comma-separated list of finite numbers, each > 0 when `positive`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Values(pub Vec<f64>);

fn values(s: &str, positive: bool) -> Result<Values, String> {
    let v = s
        .split(',')
        .map(if positive {
            parse::positive
        } else {
            parse::finite
        })
        .collect::<Result<Vec<f64>, String>>()?;
    Ok(Values(v))
}

/// Parses `V1,V2,...` (Hz, each > 0).
pub fn frequencies(s: &str) -> Result<Values, String> {
    values(s, true)
}

/// Parses `V1,V2,...` (A).
pub fn amplitudes(s: &str) -> Result<Values, String> {
    values(s, false)
}

fn join(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

/// Arguments of `magpend sweep`.
#[derive(Args, Debug, serde::Serialize)]
pub struct SweepCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    #[serde(skip)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// The swept parameter and its points: `im:MIN:MAX:N` (A) or `f:MIN:MAX:N` (Hz); N points,
    /// both ends included.
    #[arg(long, value_name = "im|f:MIN:MAX:N", default_value = "im:0:2:200", value_parser = sweep_axis, allow_hyphen_values = true)]
    axis: AxisArg,
    /// Fixed forcing frequency of an I_m sweep, Hz [default: 3.2]; a list F1,F2,... runs one
    /// sweep per frequency, all together.
    #[arg(long = "f", value_name = "HZ[,HZ...]", value_parser = frequencies, allow_hyphen_values = true)]
    f: Option<Values>,
    /// Fixed current amplitude of an f sweep, A [default: 0.2]; a list I1,I2,... runs one sweep per
    /// amplitude, all together.
    #[arg(long = "im", value_name = "AMPS[,AMPS...]", value_parser = amplitudes, allow_hyphen_values = true)]
    im: Option<Values>,
    /// `up`, `down`, `both` (continuation: each step from the previous step's final state) or
    /// `independent` (every step from --ic, all in one engine batch).
    #[arg(long, value_parser = parse::choice::<Direction>(), default_value = "both")]
    direction: Direction,
    /// Initial condition THETA0,OMEGA0 (rad, rad/s) of the first step (of every step when independent).
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-sweep")]
    #[serde(skip)]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    #[serde(skip)]
    force: bool,
}

impl SweepCmd {
    /// Runs the sweep and writes its outputs.
    pub fn run(&self) -> Result<()> {
        let fixed = match self.axis.axis {
            SweepAxis::Im => {
                if let Some(Values(im)) = &self.im {
                    bail!("--im {} conflicts with --axis im:...: expected --f for the fixed frequency of an I_m sweep", join(im));
                }
                self.f.clone().map_or(vec![DEFAULT_F], |v| v.0)
            }
            SweepAxis::F => {
                if let Some(Values(f)) = &self.f {
                    bail!("--f {} conflicts with --axis f:...: expected --im for the fixed amplitude of an f sweep", join(f));
                }
                self.im.clone().map_or(vec![DEFAULT_IM], |v| v.0)
            }
        };
        let base = Job {
            params: self.params.load()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            instances: Vec::new(),
        };
        let plan = self.plan.plan(&self.dynamics)?;
        let engine = self.engine.engine()?;
        let spec = SweepSpec {
            axis: self.axis.axis,
            values: self.axis.range.points(),
            fixed,
            ic: self.ic,
            direction: self.direction,
        };
        let branches = SweepResult::branch_count(&spec);
        let groups: Vec<(f64, u64)> = match spec.axis {
            SweepAxis::F => spec.values.iter().map(|&f| (f, branches as u64)).collect(),
            SweepAxis::Im => spec
                .fixed
                .iter()
                .map(|&f| {
                    (
                        f,
                        (branches * spec.values.len()) as u64 / spec.fixed.len().max(1) as u64,
                    )
                })
                .collect(),
        };
        let f_min = match spec.axis {
            SweepAxis::F => &spec.values,
            SweepAxis::Im => &spec.fixed,
        }
        .iter()
        .fold(f64::INFINITY, |a, &b| a.min(b));
        self.plan.check_time(f_min);
        let kept = (branches * spec.values.len()) as u64;
        super::common::check_cost(&plan, &groups, engine.as_ref(), kept, self.plan.max_steps)?;
        let mut run = super::common::run_settings(self, &base.params)?;
        run["plan"] = json!(plan);
        let out = crate::io::outdir::claim_run(&self.out, "sweep", &run, self.force)?;
        let bar = Bar::new(
            (branches * spec.values.len()) as u64,
            "steps",
            self.engine.quiet,
        );
        let mut settings = json!({
            "axis": {"name": self.axis.axis, "min": self.axis.range.min, "max": self.axis.range.max, "n": self.axis.range.n},
        });
        self.engine.record(&mut settings);
        let res = sweep::run(
            &self.out,
            engine.as_ref(),
            &base,
            &plan,
            &spec,
            settings,
            &bar,
        );
        bar.finish();
        let res = res?;
        out.finish()?;
        if !self.engine.quiet {
            eprintln!(
                "{} steps x {} branches in {:.1} s + {:.1} s Poincaré points ({:.2e} instance-steps/s, {})",
                spec.values.len(),
                branches,
                res.engine_s,
                res.points_s,
                res.instance_steps as f64 / res.engine_s.max(1e-9),
                res.engine
            );
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
