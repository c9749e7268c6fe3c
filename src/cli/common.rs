//! Arguments shared by the commands that integrate: parameter set, model, current, step size.

use super::parse;
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::integrate::StepsPerPeriod;
use crate::model::{Current, CurrentKind, Params, TorqueModel};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// The parameter set: Table 1 unless `--params` names a TOML file.
#[derive(Args, Debug, Clone)]
pub struct ParamArgs {
    /// Parameter set as TOML (see assets/params/paper.toml); default: the paper's Table 1.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

impl ParamArgs {
    /// Loads the set.
    pub fn load(&self) -> Result<Params> {
        Ok(match &self.params {
            Some(path) => Params::from_file(path)?,
            None => Params::paper(),
        })
    }
}

/// Model, current waveform and step size.
#[derive(Args, Debug, Clone)]
pub struct DynamicsArgs {
    /// Torque model: `charges` (eq. 3) or `fitted` (eq. 6).
    #[arg(long, value_enum, default_value_t = TorqueModel::Charges)]
    pub model: TorqueModel,
    /// Coil current: `sine` (I_m sin 2πft), `square` (I_m for the first D of each period, else 0),
    /// `dc` (constant I_m).
    #[arg(long, value_enum, default_value_t = CurrentKind::Sine)]
    pub current: CurrentKind,
    /// Duty D of the square current, a fraction in (0, 1); 0.5 is the paper's I_m/2 [1 + sign(sin 2πft)].
    #[arg(long, value_name = "D", default_value_t = 0.5, value_parser = parse::duty, allow_negative_numbers = true)]
    pub duty: f64,
    /// Largest RK4 step, seconds: N = max(MIN_STEPS, ⌈T/DT⌉) steps per period, rounded up to even.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_DT_MAX, value_parser = parse::positive, allow_negative_numbers = true)]
    pub dt_max: f64,
    /// Least number of RK4 steps per forcing period.
    #[arg(long, value_name = "STEPS", default_value_t = DEFAULT_MIN_STEPS, value_parser = parse::count, allow_negative_numbers = true)]
    pub min_steps: u32,
}

impl DynamicsArgs {
    /// The current with amplitude `amplitude` (A).
    pub fn current(&self, amplitude: f64) -> Current {
        Current {
            kind: self.current,
            amplitude,
            duty: self.duty,
        }
    }

    /// Steps per period at forcing frequency `f` (Hz).
    pub fn steps(&self, f: f64) -> StepsPerPeriod {
        StepsPerPeriod::for_frequency(f, self.dt_max, self.min_steps)
    }
}
