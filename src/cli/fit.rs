//! `magpend fit`: the rig's parameters identified from an experiment's trajectory records, with
//! their standard errors, 95% intervals and correlations.

use super::parse;
use super::progress::Bar;
use crate::experiment::fit::{
    lm, FitSettings, DEFAULT_CONTINUITY_WEIGHT, DEFAULT_REST_SECONDS, DEFAULT_SEGMENT_SECONDS,
};
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::model::{Key, TorqueModel};
use crate::products::driver::Dest;
use crate::products::fit::{self, FitSpec};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// A list of parameter keys.
#[derive(Clone, Debug)]
struct Keys(Vec<Key>);

/// A list of record names `a,b`.
#[derive(Clone, Debug)]
struct Names(Vec<String>);

fn keys(s: &str) -> Result<Keys, String> {
    parse::keys(s).map(Keys)
}

fn names(s: &str) -> Result<Names, String> {
    Ok(Names(s.split(',').map(|n| n.trim().to_string()).collect()))
}

/// Arguments of `magpend fit`.
#[derive(Args, Debug)]
pub struct FitCmd {
    /// The experiment file (TOML: model, params, [[record]] with file, current off|sine|square|dc,
    /// f, im, duty, counts_per_rev or resolution, ic = [theta0, omega0] if known). Amplitude
    /// records are left out.
    #[arg(value_name = "EXPERIMENT.toml")]
    experiment: PathBuf,
    /// Parameters to identify, e.g. `beta,Mc,sigma,epsilon` (any keys of the parameter file the
    /// model uses; sigma, epsilon or k, Q, r, l, not both).
    #[arg(long = "fit", value_name = "KEY[,KEY...]", value_parser = keys)]
    keys: Keys,
    /// Torque model (default: the experiment's `model`, else charges).
    #[arg(long, value_parser = parse::choice::<TorqueModel>())]
    model: Option<TorqueModel>,
    /// Start parameter set (TOML) in place of the experiment's (default: the experiment's, else
    /// Table 1).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Only these records (their names: the experiment's `name`, else the file's stem).
    #[arg(long, value_name = "NAME[,NAME...]", value_parser = names)]
    records: Option<Names>,
    /// Only each record's first SECONDS of samples (default: all), seconds.
    #[arg(long, value_name = "SECONDS", value_parser = parse::finite, allow_negative_numbers = true)]
    seconds: Option<f64>,
    /// Multiple-shooting segment length (each segment starts from its own fitted state), seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_SEGMENT_SECONDS, value_parser = parse::positive, allow_negative_numbers = true)]
    segment: f64,
    /// Weight of the continuity defects between segments (a defect of one noise unit costs
    /// weight² samples' worth).
    #[arg(long, value_name = "W", default_value_t = DEFAULT_CONTINUITY_WEIGHT, value_parser = parse::positive, allow_negative_numbers = true)]
    continuity_weight: f64,
    /// A run of one encoder reading longer than this keeps only its ends, seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_REST_SECONDS, value_parser = parse::positive, allow_negative_numbers = true)]
    rest: f64,
    /// Most Levenberg–Marquardt iterations per continuity stage (three stages).
    #[arg(long, value_name = "N", default_value_t = lm::Settings::default().max_iterations, value_parser = parse::count)]
    max_iterations: u32,
    /// Largest RK4 step, seconds (N = max(MIN_STEPS, ⌈T/DT⌉) steps per period, even).
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_DT_MAX, value_parser = parse::positive, allow_negative_numbers = true)]
    dt_max: f64,
    /// Least number of RK4 steps per forcing period.
    #[arg(long, value_name = "STEPS", default_value_t = DEFAULT_MIN_STEPS, value_parser = parse::count, allow_negative_numbers = true)]
    min_steps: u32,
    /// Refuse a fit of more RK4 steps than this (steps × directions × most evaluations).
    #[arg(long, value_name = "STEPS", default_value = "1e13", value_parser = parse::big_count)]
    max_steps: u64,
    /// Output directory: params.toml, fit.json, fit.csv, fit.png, meta.json.
    #[arg(long, value_name = "DIR", default_value = "out-fit")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

impl FitCmd {
    /// Fits and prints the estimates.
    pub fn run(&self) -> Result<()> {
        let spec = FitSpec {
            experiment: self.experiment.clone(),
            keys: self.keys.0.clone(),
            model: self.model,
            params: self.params.clone(),
            records: self.records.clone().map(|n| n.0),
            seconds: self.seconds,
            settings: FitSettings {
                segment_seconds: self.segment,
                continuity_weight: self.continuity_weight,
                dt_max: self.dt_max,
                min_steps: self.min_steps,
                rest_seconds: self.rest,
                lm: lm::Settings {
                    max_iterations: self.max_iterations,
                    ..lm::Settings::default()
                },
            },
        };
        let dest = Dest {
            force: self.force,
            max_steps: self.max_steps,
            ..Dest::new(&self.out)
        };
        let bar = Bar::new(3 * self.max_iterations as u64, "iterations", self.quiet);
        let rep = fit::run(&spec, &dest, &bar);
        bar.finish();
        let rep = rep?;
        let r = &rep.result;
        println!(
            "model {}, {} record(s){}: {} after {} iterations ({}), residual sigma {:.3} x noise",
            rep.model.name(),
            rep.fitted.len(),
            if rep.synthetic.is_empty() {
                String::new()
            } else {
                format!(" [{} SYNTHETIC]", rep.synthetic.len())
            },
            if r.stop.converged() {
                "converged"
            } else {
                "NOT converged"
            },
            r.iterations,
            r.stop.name(),
            r.sigma_ratio
        );
        for e in &r.estimates {
            match (e.standard_error, e.interval) {
                (Some(se), Some((lo, hi))) => println!(
                    "  {:8} {:.6e} ± {:.2e} {} (95%: {:.6e} .. {:.6e}; start {:.6e})",
                    e.key.name(),
                    e.value,
                    se,
                    e.key.unit(),
                    lo,
                    hi,
                    e.start
                ),
                _ => println!(
                    "  {:8} not identified: held at its start {:.6e} {}",
                    e.key.name(),
                    e.start,
                    e.key.unit()
                ),
            }
        }
        for u in &r.undetermined {
            println!("  undetermined: {}", u.combination);
        }
        for f in &r.records {
            println!(
                "  {}: RMS {:.3e} rad = {:.2} noise units over {} samples, {} segments",
                f.name,
                f.rms,
                f.rms / f.noise,
                f.samples,
                f.segments
            );
        }
        if !rep.left_out.is_empty() {
            println!(
                "  left out (amplitude records): {}",
                rep.left_out.join(", ")
            );
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
