//! `magpend orbit`: a periodic orbit by Newton–shooting, with its Floquet multipliers.

use super::common::{DynamicsArgs, ParamArgs};
use super::parse;
use super::progress::Lines;
use crate::orbit::{NewtonSettings, Orbit, OrbitError};
use crate::products::driver::{Dest, ProductError};
use crate::products::orbit::{self, cost, OrbitSpec};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend orbit`.
#[derive(Args, Debug)]
pub struct OrbitCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Forcing frequency f, Hz (> 0).
    #[arg(long = "f", value_name = "HZ", default_value_t = 3.2, value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Current amplitude I_m, amperes.
    #[arg(long = "im", value_name = "AMPS", default_value_t = 0.2, value_parser = parse::finite, allow_negative_numbers = true)]
    im: f64,
    /// Initial condition THETA0,OMEGA0 (rad, rad/s) run for --transient periods; the orbit's period
    /// is then detected (up to 16) unless --period gives it [default: 0.1,0].
    #[arg(long, value_name = "THETA0,OMEGA0", value_parser = parse::ic, allow_hyphen_values = true, conflicts_with = "guess")]
    ic: Option<[f64; 2]>,
    /// A point on the orbit, THETA,OMEGA at phase 0 (rad, rad/s), taken as Newton's guess directly
    /// (needs --period; no transient runs).
    #[arg(long, value_name = "THETA,OMEGA", value_parser = parse::ic, allow_hyphen_values = true)]
    guess: Option<[f64; 2]>,
    /// The orbit's period in forcing periods (a period-p orbit repeats after pT).
    #[arg(long, value_name = "P", value_parser = parse::count)]
    period: Option<u32>,
    /// Periods of transient from --ic; default: enough for 100 s of simulated time (at least 100).
    #[arg(long, value_name = "PERIODS", value_parser = parse::periods)]
    transient: Option<u64>,
    /// Newton's tolerance on ‖P^p(x) − x‖ (rad, rad/s, Euclidean).
    #[arg(long, value_name = "TOL", default_value_t = 1e-11, value_parser = parse::positive)]
    tol: f64,
    /// Refuse an orbit search of more RK4 steps than this (its transient and Newton's flows,
    /// estimated before it runs; about 1e7 steps/s on one core).
    #[arg(long, value_name = "STEPS", default_value_t = cost::DEFAULT_MAX_STEPS, value_parser = parse::big_count)]
    max_steps: u64,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

/// A Newton product's error as the CLI says it: the typed errors inside a [`ProductError`] get
/// the CLI's advice ([`super::explain`]), an orbit search's failure the flag that fixes it.
pub fn cli_error(e: ProductError) -> anyhow::Error {
    match e {
        ProductError::Folder(e) => e.into(),
        ProductError::Cost(e) => e.into(),
        ProductError::Failed(e) => match e.downcast_ref::<OrbitError>() {
            Some(o @ OrbitError::WrongPeriod { least, .. }) => {
                anyhow::anyhow!("{o}: use --period {least}")
            }
            Some(o @ OrbitError::NoPeriod { .. }) => anyhow::anyhow!("{o} (--period, --transient)"),
            _ => e,
        },
        e => e.into(),
    }
}

impl OrbitCmd {
    /// Finds the orbit, prints it and writes orbit.json and phase.png.
    pub fn run(&self) -> Result<()> {
        let spec = OrbitSpec {
            params: self.params.load()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            dt_max: self.dynamics.dt_max,
            min_steps: self.dynamics.min_steps,
            f: self.f,
            im: self.im,
            ic: self.ic,
            guess: self.guess,
            period: self.period.map(|p| p as usize),
            transient: self.transient,
            newton: NewtonSettings {
                tol: self.tol,
                ..NewtonSettings::default()
            },
            max_steps: self.max_steps,
        };
        let dest = Dest {
            force: self.force,
            max_steps: self.max_steps,
            ..Dest::new(&self.out)
        };
        let report = orbit::run(&spec, &dest, &Lines).map_err(cli_error)?;
        print!("{}", describe(&report.orbit));
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

/// A few lines describing an orbit: points, multipliers, stability, Newton history.
pub fn describe(o: &Orbit) -> String {
    let m = &o.map;
    let mut s = format!(
        "period-{} orbit: model {}, {} current, f = {} Hz, I_m = {} A (N = {}, dt = {:.4e} s)\n",
        o.period,
        m.model.name(),
        m.current.kind.name(),
        m.f,
        m.current.amplitude,
        m.n.get(),
        m.step_s()
    );
    let hist: Vec<String> = o.history.iter().map(|r| format!("{r:.2e}")).collect();
    s += &format!(
        "Newton: ‖P^p(x) − x‖ {} ({} iterations)\n",
        hist.join(" → "),
        o.iterations()
    );
    s += "Poincaré points (θ rad, ω rad/s):\n";
    for (k, p) in o.points.iter().enumerate() {
        s += &format!("  x{k} = ({:+.12}, {:+.12})\n", p[0], p[1]);
    }
    let [a, b] = o.floquet.multipliers;
    let mus = if a.im != 0.0 {
        format!("{:.8} ± {:.8}i", a.re, a.im.abs())
    } else {
        format!("{:.8}, {:.8}", a.re, b.re)
    };
    s += &format!(
        "multipliers: {mus} (|μ|max {:.8}, dominant {:?})\n",
        o.floquet.max_abs, o.floquet.kind
    );
    s += &format!(
        "{}; Lyapunov exponents {:.6}, {:.6} 1/s; θm {:.6} rad, mean θ {:.6} rad\n",
        if o.floquet.stable {
            "stable"
        } else {
            "unstable"
        },
        o.floquet.exponents[0],
        o.floquet.exponents[1],
        o.theta_m,
        o.mean_theta
    );
    s
}
