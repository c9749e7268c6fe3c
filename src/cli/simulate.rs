//! `magpend simulate`: one trajectory with its phase portrait, spectrum and stroboscopic points.

use super::common::{DynamicsArgs, ParamArgs, PointArgs};
use super::parse;
use super::progress::Lines;
use crate::products::driver::Dest;
use crate::products::trajectory::{self, SimulateSpec};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend simulate`.
#[derive(Args, Debug)]
pub struct SimulateCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    point: PointArgs,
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
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl SimulateCmd {
    /// Runs the simulation and writes the outputs.
    pub fn run(&self) -> Result<()> {
        let spec = SimulateSpec {
            params: self.params.load()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            f: self.point.f,
            im: self.point.im,
            ic: self.ic,
            transient_periods: self.transient,
            periods: self.periods,
            dt_max: self.dynamics.dt_max,
            min_steps: self.dynamics.min_steps,
            csv_rows_per_period: self.csv_rows_per_period,
        };
        let dest = Dest {
            force: self.force,
            ..Dest::new(&self.out)
        };
        let res = trajectory::run(&spec, &dest, &Lines)?;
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
