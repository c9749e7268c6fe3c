//! `magpend sweep`: a one-parameter orbit diagram and amplitude response along I_m or f (the
//! paper's Figs 6, 19, 23, 25), by continuation up and down or from one initial condition.

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs};
use super::parse;
use super::progress::Bar;
use crate::products::driver::Dest;
use crate::products::sweep::{self, Direction, SweepAxis, SweepRange, SweepRun};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// A list of values given as one argument `V1,V2,...` (an alias, so that clap takes it as one
/// value rather than as a repeated flag).
type List = Vec<f64>;

/// Parses `V1,V2,...` (Hz, each > 0).
fn frequencies(s: &str) -> Result<List, String> {
    parse::list(s, parse::positive)
}

/// Parses `V1,V2,...` (A).
fn amplitudes(s: &str) -> Result<List, String> {
    parse::list(s, parse::finite)
}

/// Arguments of `magpend sweep`.
#[derive(Args, Debug)]
pub struct SweepCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// The swept parameter and its points: `im:MIN:MAX:N` (A) or `f:MIN:MAX:N` (Hz); N points,
    /// both ends included.
    #[arg(long, value_name = "im|f:MIN:MAX:N", default_value = "im:0:2:200", value_parser = SweepRange::parse, allow_hyphen_values = true)]
    axis: SweepRange,
    /// Fixed forcing frequency of an I_m sweep, Hz [default: 3.2]; a list F1,F2,... runs one
    /// sweep per frequency, all together.
    #[arg(long = "f", value_name = "HZ[,HZ...]", value_parser = frequencies, allow_hyphen_values = true)]
    f: Option<List>,
    /// Fixed current amplitude of an f sweep, A [default: 0.2]; a list I1,I2,... runs one sweep per
    /// amplitude, all together.
    #[arg(long = "im", value_name = "AMPS[,AMPS...]", value_parser = amplitudes, allow_hyphen_values = true)]
    im: Option<List>,
    /// `up`, `down`, `both` (continuation: each step from the previous step's final state) or
    /// `independent` (every step from --ic, all in one engine batch).
    #[arg(long, value_parser = parse::choice::<Direction>(), default_value = "both")]
    direction: Direction,
    /// Initial condition THETA0,OMEGA0 (rad, rad/s) of the first step (of every step when independent).
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-sweep")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl SweepCmd {
    /// Runs the sweep and writes its outputs.
    pub fn run(&self) -> Result<()> {
        let spec = SweepRun {
            params: self.params.load()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            axis: self.axis,
            f: self.f.clone(),
            im: self.im.clone(),
            direction: self.direction,
            ic: self.ic,
            engine_choice: Some(self.engine.choice()),
        };
        let plan = self.plan.plan(&self.dynamics)?;
        let sweep = spec.sweep()?;
        let f_min = match sweep.axis {
            SweepAxis::F => &sweep.values,
            SweepAxis::Im => &sweep.fixed,
        }
        .iter()
        .fold(f64::INFINITY, |a, &b| a.min(b));
        self.plan.check_time(f_min);
        let engine = self.engine.engine()?;
        let dest = Dest {
            force: self.force,
            max_steps: self.plan.max_steps,
            ..Dest::new(&self.out)
        };
        let bar = Bar::new(spec.steps()?, "steps", self.engine.quiet);
        let res = sweep::run(&spec, &plan, engine.as_ref(), &dest, &bar);
        bar.finish();
        let res = res?;
        if !self.engine.quiet {
            eprintln!(
                "{} steps x {} branches in {:.1} s + {:.1} s Poincaré points ({:.2e} instance-steps/s, {})",
                sweep.values.len(),
                res.branches.len(),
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
