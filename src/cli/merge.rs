//! `magpend merge`: assembles the outputs of a sharded run from its shards' run directories.

use crate::io::checkpoint::{first_difference, RunDir};
use crate::job::Plan;
use crate::products::map::{write_outputs, MapSpec, RunInfo, TileBands};
use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::json;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `magpend merge`.
#[derive(Args, Debug)]
pub struct MergeCmd {
    /// Run directories of the shards (each written by `magpend map ... --shard I/N --out DIR`).
    #[arg(value_name = "DIR", required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory of the assembled map.
    #[arg(long, value_name = "DIR", default_value = "out-merged")]
    out: PathBuf,
    /// Print nothing on stderr.
    #[arg(long)]
    quiet: bool,
}

impl MergeCmd {
    /// Checks that the shards belong to one job and cover it, then writes the map's outputs.
    pub fn run(&self) -> Result<()> {
        let started = Instant::now();
        let runs = self
            .dirs
            .iter()
            .map(|d| RunDir::existing(d))
            .collect::<Result<Vec<_>>>()?;
        let first = &runs[0].manifest;
        for r in &runs[1..] {
            if let Some(diff) = first_difference(&first.identity, &r.manifest.identity, "") {
                bail!(
                    "{} and {} are not shards of the same job ({diff})",
                    self.dirs[0].display(),
                    r.dir().display()
                );
            }
            if r.manifest.shard.count != first.shard.count {
                bail!(
                    "{} is cut into {} shards but {} into {}: not the same sharding",
                    self.dirs[0].display(),
                    first.shard.count,
                    r.dir().display(),
                    r.manifest.shard.count
                );
            }
        }
        if first.kind() != "map" {
            bail!(
                "merge assembles maps; {} holds a '{}' run",
                self.dirs[0].display(),
                first.kind()
            );
        }
        let spec: MapSpec =
            serde_json::from_value(first.identity["spec"].clone()).context("manifest spec")?;
        let plan: Plan =
            serde_json::from_value(first.identity["plan"].clone()).context("manifest plan")?;
        let tiling = first.tiling;
        let missing: Vec<usize> = (0..tiling.count())
            .filter(|&t| !runs.iter().any(|r| r.has_tile(t)))
            .collect();
        if !missing.is_empty() {
            let shards: BTreeSet<usize> = missing.iter().map(|t| t % first.shard.count).collect();
            let list: Vec<String> = missing.iter().take(10).map(|t| t.to_string()).collect();
            bail!(
                "{} of {} tiles are missing (tiles {}{}): shard(s) {} of {} not run or not finished",
                missing.len(),
                tiling.count(),
                list.join(", "),
                if missing.len() > 10 { ", ..." } else { "" },
                shards.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "),
                first.shard.count
            );
        }
        crate::io::atomic::prepare_dir(&self.out)?;
        let load = |t: usize, n: usize| {
            runs.iter().find_map(|r| r.load_tile(t, n)).ok_or_else(|| {
                anyhow::anyhow!(
                    "tile {t} is damaged in every shard directory holding it: re-run its shard"
                )
            })
        };
        let engine = first.identity["engine"].to_string();
        let mut settings = spec.settings();
        settings["engine"] = first.identity["engine"].clone();
        settings["tiling"] = json!(tiling);
        settings["merged_from"] = json!(self.dirs);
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
                wall_s: started.elapsed().as_secs_f64(),
                engine: &engine,
                computed_steps: Some(0),
            },
            settings,
        )?;
        if !self.quiet {
            super::map::report(&summary, 0);
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
