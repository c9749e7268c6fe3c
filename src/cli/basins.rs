//! `magpend basins`: basins of attraction over a θ0 × ω0 grid at fixed (f, I_m) (the paper's Fig 20b
//! coexisting one-sided orbits).

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs};
use super::parse::{self, AxisSpec};
use super::progress::Bar;
use crate::classify::attractor::{self, IdentityTolerance};
use crate::io;
use crate::products::basins::{compute, legend_text, write_outputs, BasinGrid};
use anyhow::{bail, Result};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `magpend basins`.
#[derive(Args, Debug)]
pub struct BasinsCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// θ0 axis MIN:MAX:N in rad (N cells, initial conditions at cell centres).
    #[arg(long, value_name = "MIN:MAX:N", default_value = "-0.5:0.5:64", value_parser = parse::axis, allow_hyphen_values = true)]
    theta: AxisSpec,
    /// ω0 axis MIN:MAX:N in rad/s (N cells, initial conditions at cell centres).
    #[arg(long, value_name = "MIN:MAX:N", default_value = "-1:1:64", value_parser = parse::axis, allow_hyphen_values = true)]
    omega: AxisSpec,
    /// Forcing frequency f, Hz (> 0).
    #[arg(long = "f", value_name = "HZ", default_value_t = 3.2, value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Current amplitude I_m, A.
    #[arg(long = "im", value_name = "AMPS", default_value_t = 0.17, value_parser = parse::finite, allow_negative_numbers = true)]
    im: f64,
    /// Attractor identity: bin and matching tolerance on Poincaré θ, rad.
    #[arg(long, value_name = "RAD", default_value_t = attractor::DEFAULT_THETA, value_parser = parse::positive, allow_negative_numbers = true)]
    id_theta: f64,
    /// Attractor identity: bin and matching tolerance on Poincaré ω, rad/s.
    #[arg(long, value_name = "RAD_PER_S", default_value_t = attractor::DEFAULT_OMEGA, value_parser = parse::positive, allow_negative_numbers = true)]
    id_omega: f64,
    /// Chaotic attractors with |mean θ| at most this are both-sided, others left or right, rad.
    #[arg(long, value_name = "RAD", default_value_t = attractor::DEFAULT_SIDE, value_parser = parse::positive, allow_negative_numbers = true)]
    side: f64,
    /// A probe initial condition THETA0,OMEGA0 (rad, rad/s), repeatable: run in the same batch, its
    /// attractor listed in attractors.json (e.g. `--probe=-0.3,0.5 --probe=0.3,-0.5` for Fig 20b).
    #[arg(long, value_name = "THETA0,OMEGA0", value_parser = parse::ic, allow_hyphen_values = true)]
    probe: Vec<[f64; 2]>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

impl BasinsCmd {
    /// Computes the basins and writes their outputs.
    pub fn run(&self) -> Result<()> {
        if self.dynamics.current == crate::model::CurrentKind::Dc {
            bail!("--current dc has no forcing period for basins: expected sine or square");
        }
        let cells = (self.theta.n as u64).saturating_mul(self.omega.n as u64);
        if cells > u32::MAX as u64 {
            bail!(
                "a {}x{} grid has too many cells: expected at most {} in all",
                self.theta.n,
                self.omega.n,
                u32::MAX
            );
        }
        let params = self.params.load()?;
        let plan = self.plan.plan(&self.dynamics)?;
        let engine = self.engine.engine()?;
        io::atomic::prepare_dir(&self.out)?;
        let grid = BasinGrid {
            theta: self.theta,
            omega: self.omega,
            f: self.f,
            im: self.im,
            probes: self.probe.clone(),
        };
        let job = grid.job(
            params,
            self.dynamics.model,
            self.dynamics.current,
            self.dynamics.duty,
        );
        let tol = IdentityTolerance {
            theta: self.id_theta,
            omega: self.id_omega,
            side: self.side,
        };
        let bar = Bar::new(cells + self.probe.len() as u64, "cells", self.engine.quiet);
        let res = compute(engine.as_ref(), &job, &plan, grid, tol, &bar)?;
        bar.finish();
        let mut settings = json!({
            "model": job.model,
            "current": job.current,
            "duty": job.duty,
            "f_Hz": self.f,
            "im_A": self.im,
            "theta0_rad": self.theta,
            "omega0_rad_per_s": self.omega,
            "probes": self.probe,
            "engine": res.engine,
        });
        self.engine.record(&mut settings);
        write_outputs(&self.out, &job, &plan, &res, settings)?;
        if !self.engine.quiet {
            eprintln!(
                "{}x{} basins in {:.1} s + {:.2} s clustering ({:.2e} instance-steps/s, {}): {} attractor(s)",
                self.theta.n,
                self.omega.n,
                res.engine_s,
                res.cluster_s,
                res.instance_steps as f64 / res.engine_s.max(1e-9),
                res.engine,
                res.clustering.attractors.len()
            );
            for (k, a) in res.clustering.attractors.iter().enumerate() {
                eprintln!("  {k}: {}", legend_text(a, res.share(k)));
            }
            for (ic, k) in self.probe.iter().zip(&res.probe_attractor) {
                eprintln!("  probe ({}, {}) -> attractor {k}", ic[0], ic[1]);
            }
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
