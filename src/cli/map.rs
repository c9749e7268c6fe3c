//! `magpend map`: the (f, I_m) periodicity map of the paper's Figs 16 and 17.

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs, TileArgs};
use super::parse::{self, AxisSpec};
use super::progress::Bar;
use super::signal;
use crate::classify::attractor::IdentityTolerance;
use crate::engine::tiled::TiledRun;
use crate::engine::Engine;
use crate::io;
use crate::io::checkpoint::{Manifest, RunDir};
use crate::job::tiles::{Shard, Tiling};
use crate::job::Plan;
use crate::products::map::{label_name, write_outputs, MapSpec, MapSummary, RunInfo, TileBands};
use crate::products::multistability;
use anyhow::{bail, Result};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Tallest map tile, rows of I_m (each tile then holds many instances per frequency).
pub const MAX_BLOCK_ROWS: usize = 256;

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
    #[command(flatten)]
    tiles: TileArgs,
    /// Frequency axis MIN:MAX:N in Hz (N cells, values at cell centres).
    #[arg(long = "f", value_name = "MIN:MAX:N", default_value = "0.2:10:48", value_parser = parse::axis)]
    f: AxisSpec,
    /// Current amplitude axis MIN:MAX:N in A (N cells, values at cell centres).
    #[arg(long = "im", value_name = "MIN:MAX:N", default_value = "0:5:48", value_parser = parse::axis, allow_hyphen_values = true)]
    im: AxisSpec,
    /// Initial condition THETA0,OMEGA0 of every cell, rad and rad/s.
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Initial conditions per cell. K > 1 also runs K − 1 Halton points of the box θ0 ∈ [−0.5, 0.5]
    /// rad, ω0 ∈ [−1, 1] rad/s and writes n_attractors.npy, multistability.png,
    /// multistability_figure.png and multistability.json; the other outputs keep --ic's records.
    /// Multi-IC maps are computed in memory (no tiles, --resume or --shard).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = parse::count)]
    ics: u32,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

/// Memory the machine has available, bytes (Linux `MemAvailable`; `None` elsewhere).
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    line.split_whitespace()
        .nth(1)?
        .parse::<u64>()
        .ok()
        .map(|kb| kb * 1024)
}

impl MapCmd {
    /// Computes the map (tile by tile, into a run directory under `--out`) and writes its outputs.
    pub fn run(&self) -> Result<()> {
        if self.f.min <= 0.0 {
            bail!(
                "--f minimum {} is invalid: expected frequencies > 0 Hz",
                self.f.min
            );
        }
        if self.dynamics.current == crate::model::CurrentKind::Dc {
            bail!("--current dc has no forcing period to map: expected sine or square");
        }
        let cells = (self.f.n as u64).saturating_mul(self.im.n as u64);
        let need = cells
            .saturating_mul(BYTES_PER_CELL)
            .saturating_mul(self.ics as u64);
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
        let spec = MapSpec {
            params: self.params.load()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            f: self.f,
            im: self.im,
            ic: self.ic,
        };
        let plan = self.plan.plan(&self.dynamics)?;
        let engine = self.engine.engine()?;
        io::atomic::prepare_dir(&self.out)?;
        if self.ics > 1 {
            return self.run_multistability(&spec, &plan, engine.as_ref());
        }
        let tile = self
            .tiles
            .tile
            .map_or_else(|| engine.tile_size(), |t| t as usize);
        let tiling = Tiling::blocks(self.im.n, self.f.n, tile, MAX_BLOCK_ROWS);
        let manifest = Manifest::new(
            "map",
            json!(spec),
            json!(plan),
            engine.identity(),
            tiling,
            self.tiles.shard,
        );
        let store = RunDir::open(&self.out, manifest, self.tiles.resume)?;
        let tiles = self.tiles.shard.tiles(tiling.count());
        let shard_cells: u64 = tiles
            .iter()
            .map(|&t| tiling.instances(t).len() as u64)
            .sum();
        let bar = Bar::new(shard_cells, "cells", self.engine.quiet);
        let started = Instant::now();
        let run = TiledRun {
            engine: engine.as_ref(),
            tiling,
            tiles,
            store: &store,
            stop: signal::stop_flag(),
        };
        let outcome = run.run(&|idx| spec.tile_job(idx), &plan, &bar);
        bar.finish();
        let resumed = outcome?;
        if self.tiles.shard != Shard::ALL {
            println!(
                "shard {}/{}: {} tiles in {}; assemble the shards with `magpend merge DIR... --out OUT`",
                self.tiles.shard.index,
                self.tiles.shard.count,
                run.tiles.len(),
                self.out.display()
            );
            return Ok(());
        }
        let wall_s = started.elapsed().as_secs_f64();
        let mut settings = spec.settings();
        settings["engine"] = json!(engine.describe());
        self.engine.record(&mut settings);
        settings["tiling"] = json!(tiling);
        settings["resumed_tiles"] = json!(resumed);
        let load = |t: usize, n: usize| {
            store
                .load_tile(t, n)
                .ok_or_else(|| anyhow::anyhow!("tile {t} vanished from {}", self.out.display()))
        };
        let bands = TileBands {
            tiling,
            load: &load,
        };
        let summary = write_outputs(
            &self.out,
            &spec,
            &plan,
            &bands,
            RunInfo {
                wall_s,
                engine: &engine.describe(),
                computed_steps: Some(bar.steps()),
            },
            settings,
        )?;
        if !self.engine.quiet {
            report(&summary, resumed);
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

impl MapCmd {
    /// `--ics K`: K initial conditions per cell in one in-memory engine job, the distinct
    /// attractors counted per cell; the map outputs hold the first IC's records.
    fn run_multistability(&self, spec: &MapSpec, plan: &Plan, engine: &dyn Engine) -> Result<()> {
        if self.tiles.shard != Shard::ALL || self.tiles.resume {
            bail!(
                "--ics {} maps are computed in memory: expected no --shard or --resume with them",
                self.ics
            );
        }
        let job = spec.tile_job(&(0..self.f.n * self.im.n).collect::<Vec<_>>());
        let ics =
            multistability::default_ics(self.ic, self.ics as usize, &multistability::DEFAULT_BOX);
        let tol = IdentityTolerance::default();
        let bar = Bar::new(
            (job.instances.len() * ics.len()) as u64,
            "instances",
            self.engine.quiet,
        );
        let res = multistability::compute(engine, &job, plan, &ics, tol, &bar);
        bar.finish();
        let res = res?;
        let mut settings = spec.settings();
        settings["engine"] = json!(res.engine);
        self.engine.record(&mut settings);
        settings["ics"] = json!(ics);
        let first = res.first_records();
        let summary = write_outputs(
            &self.out,
            spec,
            plan,
            &first,
            RunInfo {
                wall_s: res.engine_s + res.cluster_s,
                engine: &res.engine,
                computed_steps: Some(res.instance_steps),
            },
            settings,
        )?;
        multistability::write_outputs(&self.out, &job, &res, &tol, self.f, self.im)?;
        if !self.engine.quiet {
            report(&summary, 0);
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

/// One line on stderr: size, time, rate, engine and label shares.
pub fn report(map: &MapSummary, resumed: usize) {
    let total = (map.shape[0] * map.shape[1]) as f64;
    let shares: Vec<String> = map
        .counts
        .iter()
        .filter(|&&(_, n)| n > 0)
        .map(|&(l, n)| format!("{} {:.1}%", label_name(l), 100.0 * n as f64 / total))
        .collect();
    eprintln!(
        "{}x{} map in {:.1} s ({:.2e} instance-steps/s, {}{}): {}",
        map.shape[1],
        map.shape[0],
        map.wall_s,
        map.rate(),
        map.engine,
        if resumed > 0 {
            format!(", {resumed} tiles resumed")
        } else {
            String::new()
        },
        shares.join(", ")
    );
}
