//! `magpend compare`: the records of an experiment beside the models' simulations of their
//! drives (the paper's Figs 22–25), with a discrepancy per record and model.

use super::common::EngineArgs;
use super::parse;
use super::progress::Bar;
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::job::{Plan, Transient};
use crate::model::TorqueModel;
use crate::products::compare::{
    self, CompareSpec, Comparison, DEFAULT_SWEEP_STEP, DEFAULT_TRANSIENT,
};
use crate::products::driver::Dest;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// A list of model names `charges,fitted`.
#[derive(Clone, Debug)]
struct Models(Vec<TorqueModel>);

/// A list of record names `a,b`.
#[derive(Clone, Debug)]
struct Names(Vec<String>);

/// Parses `charges,fitted` (model names).
fn models(s: &str) -> Result<Models, String> {
    use crate::choice::Choice;
    s.split(',')
        .map(|m| {
            TorqueModel::from_name(m.trim()).ok_or_else(|| {
                format!(
                    "'{}' is not a torque model: expected some of {}",
                    crate::io::text::truncate(m, 40),
                    TorqueModel::ALL.map(TorqueModel::name).join(", ")
                )
            })
        })
        .collect::<Result<_, _>>()
        .map(Models)
}

/// Parses `a,b` (record names).
fn names(s: &str) -> Result<Names, String> {
    Ok(Names(s.split(',').map(|n| n.trim().to_string()).collect()))
}

/// Arguments of `magpend compare`.
#[derive(Args, Debug)]
pub struct CompareCmd {
    /// The experiment file (TOML: model, params, [[record]] with file, current off|sine|square|dc,
    /// f, im, duty, kind = "amplitude" for a measured up-sweep im,theta_m).
    #[arg(value_name = "EXPERIMENT.toml")]
    experiment: PathBuf,
    /// Models to simulate, e.g. `charges,fitted` (default: the experiment's model, else both).
    #[arg(long, value_name = "M[,M...]", value_parser = models)]
    models: Option<Models>,
    /// Parameter set (TOML) in place of the experiment's (default: the experiment's, else Table 1).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Only these records (their names: the experiment's `name`, else the file's stem).
    #[arg(long, value_name = "NAME[,NAME...]", value_parser = names)]
    records: Option<Names>,
    /// Simulated time before the compared window, seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_TRANSIENT, value_parser = parse::finite, allow_negative_numbers = true)]
    transient: f64,
    /// Largest I_m step of the simulated up-sweeps of amplitude records, A.
    #[arg(long, value_name = "AMPS", default_value_t = DEFAULT_SWEEP_STEP, value_parser = parse::finite, allow_negative_numbers = true)]
    sweep_step: f64,
    /// Most simulated time of one up-sweep point (the adaptive transient stops earlier when the
    /// point settles on a period), seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_TRANSIENT, value_parser = parse::positive, allow_negative_numbers = true)]
    sweep_max_time: f64,
    /// Largest RK4 step, seconds (N = max(MIN_STEPS, ⌈T/DT⌉) steps per period, even).
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_DT_MAX, value_parser = parse::positive, allow_negative_numbers = true)]
    dt_max: f64,
    /// Least number of RK4 steps per forcing period.
    #[arg(long, value_name = "STEPS", default_value_t = DEFAULT_MIN_STEPS, value_parser = parse::count, allow_negative_numbers = true)]
    min_steps: u32,
    #[command(flatten)]
    engine: EngineArgs,
    /// Refuse a comparison of more instance-steps than this (one RK4 step of one instance).
    #[arg(long, value_name = "STEPS", default_value = "1e13", value_parser = parse::big_count)]
    max_steps: u64,
    /// Output directory: compare.json, compare.csv, compare-NAME.png per record.
    #[arg(long, value_name = "DIR", default_value = "out-compare")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it.
    #[arg(long)]
    force: bool,
}

impl CompareCmd {
    /// Compares and prints the discrepancies.
    pub fn run(&self) -> Result<()> {
        let spec = CompareSpec {
            experiment: self.experiment.clone(),
            models: self.models.clone().map(|m| m.0),
            params: self.params.clone(),
            records: self.records.clone().map(|n| n.0),
            transient: self.transient,
            sweep_step: self.sweep_step,
        };
        let defaults = Plan::default();
        let transient = match defaults.transient {
            Transient::Adaptive {
                min_periods,
                max_periods,
                check_every,
                ..
            } => Transient::Adaptive {
                min_periods,
                max_periods,
                max_time: self.sweep_max_time,
                check_every,
            },
            fixed => fixed,
        };
        let plan = Plan {
            dt_max: self.dt_max,
            min_steps: self.min_steps,
            transient,
            ..defaults
        };
        let engine = self.engine.engine()?;
        let dest = Dest {
            force: self.force,
            max_steps: self.max_steps,
            ..Dest::new(&self.out)
        };
        let bar = Bar::new(0, "simulations", self.engine.quiet);
        let rep = compare::run(&spec, &plan, engine.as_ref(), &dest, &bar);
        bar.finish();
        let rep = rep?;
        for c in &rep.records {
            match c {
                Comparison::Trajectory(t) => {
                    let tag = if t.synthetic { " [SYNTHETIC]" } else { "" };
                    let label = t.measured.label.map_or("-".into(), |l| l.to_string());
                    println!(
                        "{}{tag}: period {label}, theta_m {:.4} rad",
                        t.name, t.measured.theta_m
                    );
                    for m in &t.models {
                        println!(
                            "  {:8} period {:>2} (agrees: {}), theta_m {:.4} rad ({:+.1}%), portrait distance {:.3e} rad",
                            m.model.name(),
                            m.label.map_or("-".into(), |l| l.to_string()),
                            m.period_agrees.map_or("-".into(), |a| a.to_string()),
                            m.theta_m,
                            100.0 * (m.theta_m - t.measured.theta_m) / t.measured.theta_m,
                            m.portrait_distance
                        );
                    }
                }
                Comparison::Amplitude(a) => {
                    let tag = if a.synthetic { " [SYNTHETIC]" } else { "" };
                    println!("{}{tag}: up-sweep of {} points", a.name, a.im.len());
                    for m in &a.models {
                        println!(
                            "  {:8} theta_m relative error {:.1}% (largest {:.4} rad)",
                            m.model.name(),
                            100.0 * m.theta_m_rel_error,
                            m.theta_m_max_error
                        );
                    }
                }
            }
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
