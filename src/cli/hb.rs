//! `magpend hb`: harmonic-balance amplitudes against I_m at a fixed f (Figs 6 and 19): the printed
//! formulas (eqs. 20–21 sine, 125–127 square) in both readings of their ω, the numerical Galerkin
//! balance of the same truncated equation, and, with `--simulate`, simulated amplitudes.

use super::common::{DynamicsArgs, ParamArgs};
use super::parse::{self, PointRange};
use super::progress::Lines;
use crate::products::driver::Dest;
use crate::products::hb::{self, HbSpec, DEFAULT_TRANSIENT_SECONDS};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend hb`.
#[derive(Args, Debug)]
pub struct HbCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// `--current` sine (eqs. 18–21) or square (eqs. 122–127, duty 0.5); `--model` and the step
    /// options apply to `--simulate` only (the balance is of model charges).
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Forcing frequency f, Hz.
    #[arg(long = "f", value_name = "HZ", default_value_t = 3.2, value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Current amplitudes I_m: MIN:MAX:N in amperes, N points with both ends included.
    #[arg(long, value_name = "MIN:MAX:N", default_value = "0.01:1:100", value_parser = parse::point_range, allow_hyphen_values = true)]
    im_range: PointRange,
    /// Also simulate each I_m (in parallel) and overlay θm = (max θ − min θ)/2 and the mean θ.
    #[arg(long)]
    simulate: bool,
    /// Also add the exact branches: the periodic orbits reached from the simulations' initial
    /// condition at 5 I_m values of the range, continued in I_m by pseudo-arclength (θm, and the
    /// mean θ of one-sided orbits; stable solid, unstable dashed): exact.csv, drawn in hb.png.
    #[arg(long)]
    exact: bool,
    /// Initial condition of the simulations THETA0,OMEGA0 (rad, rad/s); default 0.1,0 for sine and
    /// 0.3,-0.5 (the positive side well, Fig 20b) for square.
    #[arg(long, value_name = "THETA0,OMEGA0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: Option<[f64; 2]>,
    /// Simulated time discarded before measuring, seconds (rounded up to whole periods).
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_TRANSIENT_SECONDS, value_parser = parse::positive, allow_negative_numbers = true)]
    transient_seconds: f64,
    /// Periods over which θm and the mean are measured.
    #[arg(long, value_name = "PERIODS", default_value_t = 40, value_parser = parse::count, allow_negative_numbers = true)]
    periods: u32,
    /// With --simulate: refuse more instance-steps than this in all (single trajectories on the
    /// CPU f64 path at some 1e7 steps/s per core: 1e11 is about an hour on 2 cores).
    #[arg(long, value_name = "STEPS", default_value = "1e11", value_parser = parse::big_count)]
    max_steps: u64,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-hb")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl HbCmd {
    /// Computes the curves and writes the outputs.
    pub fn run(&self) -> Result<()> {
        let spec = HbSpec {
            params: self.params.load()?,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            f: self.f,
            im_range: self.im_range,
            model: self.dynamics.model,
            ic: self.ic,
            transient_seconds: self.transient_seconds,
            periods: self.periods,
            dt_max: self.dynamics.dt_max,
            min_steps: self.dynamics.min_steps,
            simulate: self.simulate,
            exact: self.exact,
        };
        let dest = Dest {
            force: self.force,
            max_steps: self.max_steps,
            ..Dest::new(&self.out)
        };
        hb::run(&spec, &dest, &Lines)?;
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
