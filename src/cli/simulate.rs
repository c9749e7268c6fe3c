//! `magpend simulate`: one trajectory with its phase portrait, spectrum and stroboscopic points.

use super::common::{DynamicsArgs, ParamArgs};
use super::parse;
use crate::products::trajectory::{self, default_transient, Simulation};
use crate::trajectory::TrajectorySpec;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend simulate`.
#[derive(Args, Debug, serde::Serialize)]
pub struct SimulateCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Forcing frequency f, Hz (> 0).
    #[arg(long = "f", value_name = "HZ", default_value_t = 3.2, value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Current amplitude I_m, amperes (for `--current dc`, the constant current).
    #[arg(long = "im", value_name = "AMPS", default_value_t = 0.2, value_parser = parse::finite, allow_negative_numbers = true)]
    im: f64,
    /// Initial condition THETA0,OMEGA0 in rad and rad/s (e.g. `--ic -0.3,0.5`).
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Periods integrated before recording; default: enough periods for 100 s (at least 100).
    #[arg(long, value_name = "PERIODS", value_parser = parse::periods, allow_negative_numbers = true)]
    transient: Option<u64>,
    /// Periods recorded (the window of the CSV files, the figures and the spectrum).
    #[arg(long, value_name = "PERIODS", default_value_t = 100, value_parser = parse::periods, allow_negative_numbers = true)]
    periods: u64,
    /// Rows per period written to trajectory.csv (every step when N is smaller).
    #[arg(long, value_name = "ROWS", default_value_t = 200, value_parser = parse::count, allow_negative_numbers = true)]
    csv_rows_per_period: u32,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-simulate")]
    #[serde(skip)]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    #[serde(skip)]
    force: bool,
}

impl SimulateCmd {
    /// Runs the simulation and writes the outputs.
    pub fn run(&self) -> Result<()> {
        let params = self.params.load()?;
        let sim = Simulation {
            spec: TrajectorySpec {
                model: self.dynamics.model,
                current: self.dynamics.current(self.im),
                f: self.f,
                ic: self.ic,
                transient: self.transient.unwrap_or_else(|| default_transient(self.f)),
                periods: self.periods,
                n: self.dynamics.steps(self.f)?,
            },
            dt_max: self.dynamics.dt_max,
            min_steps: self.dynamics.min_steps,
            csv_rows_per_period: self.csv_rows_per_period,
        };
        let settings = super::common::run_settings(self, &params)?;
        let out = crate::io::outdir::claim_run(&self.out, "simulate", &settings, self.force)?;
        let res = trajectory::run(&self.out, &params, &sim)?;
        out.finish()?;
        let list: Vec<String> = res
            .peaks
            .iter()
            .map(|p| format!("{:.4} Hz ({:.4} rad)", p.freq, p.amplitude))
            .collect();
        println!("dominant peaks: {}", list.join(", "));
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
