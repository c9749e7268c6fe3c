//! `magpend map`: the (f, I_m) periodicity map of the paper's Figs 16 and 17.

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs};
use super::parse::{self, AxisSpec};
use super::progress::Bar;
use crate::io;
use crate::job::Job;
use crate::products::map::{compute, label_name, write_outputs};
use anyhow::{bail, Result};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

/// Bytes of memory one map cell needs at most (record, arrays, images).
const BYTES_PER_CELL: u64 = 200;

/// Arguments of `magpend map`.
#[derive(Args, Debug)]
pub struct MapCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// Frequency axis MIN:MAX:N in Hz (N cells, values at cell centres).
    #[arg(long = "f", value_name = "MIN:MAX:N", default_value = "0.2:10:48", value_parser = parse::axis)]
    f: AxisSpec,
    /// Current amplitude axis MIN:MAX:N in A (N cells, values at cell centres).
    #[arg(long = "im", value_name = "MIN:MAX:N", default_value = "0:5:48", value_parser = parse::axis, allow_hyphen_values = true)]
    im: AxisSpec,
    /// Initial condition THETA0,OMEGA0 of every cell, rad and rad/s.
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

/// Memory the machine has available, bytes (Linux `MemAvailable`; `None` elsewhere).
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

impl MapCmd {
    /// Computes the map and writes its outputs.
    pub fn run(&self) -> Result<()> {
        if self.f.min <= 0.0 {
            bail!("--f minimum {} is invalid: expected frequencies > 0 Hz", self.f.min);
        }
        if self.dynamics.current == crate::model::CurrentKind::Dc {
            bail!("--current dc has no forcing period to map: expected sine or square");
        }
        let cells = (self.f.n as u64).saturating_mul(self.im.n as u64);
        let need = cells.saturating_mul(BYTES_PER_CELL);
        if let Some(avail) = available_memory() {
            if need > avail {
                bail!(
                    "a {}x{} map needs about {:.1} GB but {:.1} GB is available: reduce N in --f or --im",
                    self.f.n,
                    self.im.n,
                    need as f64 / 1e9,
                    avail as f64 / 1e9
                );
            }
        }
        let params = self.params.load()?;
        let plan = self.plan.plan(&self.dynamics)?;
        let engine = self.engine.engine()?;
        io::atomic::prepare_dir(&self.out)?;
        let job = Job::map(params, self.dynamics.model, self.dynamics.current, self.dynamics.duty, self.f, self.im, self.ic);
        let bar = Bar::new(cells, "cells", self.engine.quiet);
        let map = compute(engine.as_ref(), &job, &plan, self.f, self.im, &bar)?;
        bar.finish();
        let settings = json!({
            "model": job.model,
            "current": job.current,
            "duty": job.duty,
            "f_Hz": self.f,
            "im_A": self.im,
            "ic": {"theta0_rad": self.ic[0], "omega0_rad_per_s": self.ic[1]},
            "engine": map.engine,
            "backend": self.engine.backend,
            "precision": self.engine.precision,
            "threads": self.engine.threads,
        });
        write_outputs(&self.out, &job, &plan, &map, settings)?;
        if !self.engine.quiet {
            let total = map.records.len() as f64;
            let shares: Vec<String> = map
                .label_counts()
                .into_iter()
                .filter(|&(_, n)| n > 0)
                .map(|(l, n)| format!("{} {:.1}%", label_name(l), 100.0 * n as f64 / total))
                .collect();
            eprintln!(
                "{}x{} map in {:.1} s ({:.2e} instance-steps/s, {}): {}",
                self.f.n,
                self.im.n,
                map.wall_s,
                map.instance_steps as f64 / map.wall_s.max(1e-9),
                map.engine,
                shares.join(", ")
            );
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
