//! `magpend statics`: torque shapes (Fig 2), equilibria and their eigenvalues (Figs 3–4, with the
//! series roots of eqs. 13–14), potentials and barriers (Fig 5, eqs. 15–17) at constant current.

use super::common::ParamArgs;
use super::parse::{self, PointRange};
use super::progress::Lines;
use crate::products::driver::Dest;
use crate::products::statics::{self, StaticsSpec};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend statics`.
#[derive(Args, Debug)]
pub struct StaticsCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// Constant currents I for equilibria, eigenvalues and barriers: MIN:MAX:N in amperes, N points
    /// with both ends included (the default has a point at I = 0 every 10 mA).
    #[arg(long, value_name = "MIN:MAX:N", default_value = "-1:2:301", value_parser = parse::point_range, allow_hyphen_values = true)]
    i_range: PointRange,
    /// Constant current of torque.png (Fig 2 uses 1 A), amperes.
    #[arg(long, value_name = "AMPS", default_value_t = 1.0, value_parser = parse::finite, allow_negative_numbers = true)]
    torque_current: f64,
    /// Currents of potential.png (Fig 5: I <= 0 monostable, I > I* bistable), comma-separated, amperes.
    #[arg(long, value_name = "AMPS,...", default_value = "-0.5,0,0.2,0.5", value_delimiter = ',', value_parser = parse::finite, allow_hyphen_values = true)]
    potential_currents: Vec<f64>,
    /// Half-width of the θ axis of torque.png and potential.png, rad.
    #[arg(long, value_name = "RAD", default_value_t = 0.6, value_parser = parse::positive, allow_negative_numbers = true)]
    theta_max: f64,
    /// Largest |θ| searched for equilibria, rad (roots beyond are not reported).
    #[arg(long, value_name = "RAD", default_value_t = std::f64::consts::PI, value_parser = parse::positive, allow_negative_numbers = true)]
    search_max: f64,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-statics")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl StaticsCmd {
    /// Computes everything, writes the outputs and prints each model's active zone and threshold.
    pub fn run(&self) -> Result<()> {
        let spec = StaticsSpec {
            params: self.params.load()?,
            i_range: self.i_range,
            torque_current: self.torque_current,
            potential_currents: self.potential_currents.clone(),
            theta_max: self.theta_max,
            search_max: self.search_max,
        };
        let dest = Dest {
            force: self.force,
            ..Dest::new(&self.out)
        };
        let found = statics::run(&spec, &dest, &Lines)?;
        for s in &found {
            let (sym, nu) = (s.model.symbol(), s.numeric);
            match s.closed_form {
                Some(cf) => println!(
                    "model {}: θ{sym} = {:.6} rad (numeric {:.6}), Γ{sym}m = {:.6e} N·m (numeric {:.6e})",
                    s.model.name(),
                    cf.theta_peak,
                    nu.theta_peak,
                    cf.peak,
                    nu.peak
                ),
                None => println!(
                    "model {}: θ{sym} = {:.6} rad, Γ{sym}m = {:.6e} N·m (numeric)",
                    s.model.name(),
                    nu.theta_peak,
                    nu.peak
                ),
            }
        }
        for s in &found {
            println!(
                "model {}: pitchfork threshold I* = {:.6e} A",
                s.model.name(),
                s.pitchfork
            );
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
