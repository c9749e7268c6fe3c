//! A basin picture too large for one machine, cut into shards for a cluster's job array:
//! `basins --shard I/N --out DIR` computes the grid cells of tiles I, I + N, ... into a run
//! directory (checkpointed tile by tile, resumed when run again, like a map's) through
//! [`basins::run`] with [`BasinSpec::shard`], and [`crate::products::merge::run`] assembles the
//! shards: it reads their records, runs what needs the whole grid on the engine the
//! shards used (the probes, and the extra instances of the uncertainty exponent, whose points lie
//! on the boundary found), clusters, and writes the outputs of an unsharded `basins` run.

use super::basins::{self, BasinResult, BasinSpec};
use super::driver::{self, Dest, ProductError};
use super::map::{self, MapError, RunReport, Tiles};
use crate::engine::cpu::Precision;
use crate::engine::select::{self, Backend, EngineChoice};
use crate::engine::{run_job, Engine};
use crate::io::checkpoint::{Manifest, RunDir};
use crate::job::tiles::{Shard, Tiling};
use crate::job::{Job, Plan};
use crate::observe::{Event, Observer};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The tiling of `spec`'s grid on `engine`: blocks of `tile` cells (or the engine's tile), up to
/// [`map::MAX_BLOCK_ROWS`] ω0-rows tall.
pub fn tiling(spec: &BasinSpec, engine: &dyn Engine, tile: Option<usize>) -> Tiling {
    let g = &spec.grid;
    Tiling::blocks(
        g.omega.n,
        g.theta.n,
        tile.unwrap_or_else(|| engine.tile_size()).max(1),
        map::MAX_BLOCK_ROWS,
    )
}

/// Everything that decides the records and outputs of a sharded picture (what every shard and
/// the merge must agree on).
fn identity_spec(spec: &BasinSpec) -> Value {
    json!({
        "params": spec.params,
        "model": spec.model,
        "current": spec.current,
        "duty": spec.duty,
        "grid": spec.grid,
        "tol": spec.tol,
        "metrics": spec.metrics,
        "images": spec.images,
    })
}

/// The spec back from a manifest's `identity_spec`.
fn spec_of(value: &Value) -> anyhow::Result<BasinSpec> {
    let field = |name: &str| value.get(name).cloned().unwrap_or(Value::Null);
    Ok(BasinSpec {
        params: serde_json::from_value(field("params"))?,
        model: serde_json::from_value(field("model"))?,
        current: serde_json::from_value(field("current"))?,
        duty: serde_json::from_value(field("duty"))?,
        grid: serde_json::from_value(field("grid"))?,
        tol: serde_json::from_value(field("tol"))?,
        metrics: serde_json::from_value(field("metrics"))?,
        images: serde_json::from_value(field("images"))?,
        engine_choice: None,
        shard: None,
        tile: None,
    })
}

/// The job of some grid cells (row-major indices, no probes).
pub fn cells_job(spec: &BasinSpec, cells: &[usize]) -> Job {
    let g = &spec.grid;
    let n_theta = g.theta.n;
    Job {
        instances: cells
            .iter()
            .map(|&c| crate::job::Instance {
                f: g.f,
                amplitude: g.im,
                ic: [g.theta.centre(c % n_theta), g.omega.centre(c / n_theta)],
            })
            .collect(),
        params: spec.params.clone(),
        model: spec.model,
        current: spec.current,
        duty: spec.duty,
    }
}

/// [`basins::run`] with a shard: computes the tiles of `shard` of the picture `spec` (checked
/// by the caller) into `dest.dir` (claimed for `basins`; continuing the shard's run there,
/// refused if it is another job's or shard's), after checking the shard's cost against
/// `dest.max_steps`; reports every tile to `observer` and stops between tiles when it asks.
pub(crate) fn run_shard(
    spec: &BasinSpec,
    plan: &Plan,
    engine: &dyn Engine,
    shard: Shard,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<RunReport, ProductError> {
    let tiling = tiling(spec, engine, spec.tile);
    let cells = shard_cells(spec, engine, shard);
    driver::check_cost(plan, &[(spec.grid.f, cells)], engine, cells, dest.max_steps)?;
    // The shard's identity is its run manifest (a rerun compares it), as a tiled map's.
    let out = driver::claim(dest, "basins", &Value::Null)?;
    let manifest = Manifest::new(
        "basins",
        identity_spec(spec),
        json!(plan),
        engine.identity(),
        tiling,
        shard,
    );
    let store = RunDir::open(dest.dir, manifest, dest.resume).map_err(MapError::from)?;
    let tiles = Tiles {
        job: &|cells| cells_job(spec, cells),
        per_cell: 1,
    };
    let report = map::run_tiled(&tiles, plan, engine, &store, shard, observer)?;
    observer.event(&Event::TilesFinished);
    out.finish()?;
    Ok(report)
}

/// Cells of `shard` of the picture `spec` cut into `spec.tile`'s tiles on `engine` (e.g. the
/// length of a progress bar).
pub fn shard_cells(spec: &BasinSpec, engine: &dyn Engine, shard: Shard) -> u64 {
    let tiling = tiling(spec, engine, spec.tile);
    shard
        .tiles(tiling.count())
        .iter()
        .map(|&t| tiling.len_of(t) as u64)
        .sum()
}

/// Whether the run directory `dir` holds a shard of a basin picture.
pub fn is_basins(dir: &Path) -> bool {
    RunDir::read_manifest(dir).is_ok_and(|m| m.kind() == "basins")
}

/// The engine the shards of `manifest` computed with (backend and precision; all cores, the best
/// adapter), for what the merge computes.
fn engine_of(manifest: &Manifest) -> anyhow::Result<Box<dyn Engine>> {
    let identity = &manifest.identity["engine"];
    let backend = match identity["backend"].as_str() {
        Some("gpu") => Backend::Gpu,
        _ => Backend::Cpu,
    };
    let precision: Precision =
        serde_json::from_value(identity["precision"].clone()).unwrap_or(Precision::F64);
    let choice = EngineChoice {
        backend,
        precision,
        threads: None,
        adapter: None,
    };
    select::build(&choice, &crate::observe::Counter::default())
}

/// Checks that `dirs` hold shards of one basin picture that together cover its grid, then
/// computes its probes and metrics on the shards' engine and writes the outputs of the whole
/// picture into `out` (as [`basins::run`] does). The caller claims `out` (see
/// [`crate::products::merge::run`]).
pub(crate) fn merge(
    dirs: &[PathBuf],
    out: &Path,
    observer: &dyn Observer,
) -> Result<BasinResult, MapError> {
    let started = Instant::now();
    let runs = map::open_shards(dirs)?;
    let first = &runs[0].manifest;
    let io = |e: anyhow::Error| MapError::Io(e.context("basin shards"));
    let spec = spec_of(&first.identity["spec"]).map_err(io)?;
    let plan: Plan =
        serde_json::from_value(first.identity["plan"].clone()).map_err(|e| io(e.into()))?;
    map::check_covered(&runs)?;
    crate::io::atomic::prepare_dir(out).map_err(MapError::Io)?;
    let engine = engine_of(first).map_err(MapError::Io)?;
    let job = spec.job();
    let cells = spec.grid.cells();
    let tiling = first.tiling;
    let mut records = vec![None; cells];
    for t in 0..tiling.count() {
        let idx = tiling.instances(t);
        let got = map::load_tile(&runs, t, idx.len(), observer).map_err(MapError::Io)?;
        for (i, r) in idx.into_iter().zip(got) {
            records[i] = Some(r);
        }
    }
    let mut records: Vec<_> = records
        .into_iter()
        .map(|r| r.expect("the tiles cover the grid"))
        .collect();
    let probes = Job {
        instances: job.instances[cells..].to_vec(),
        ..job.clone()
    };
    records.extend(run_job(engine.as_ref(), &probes, &plan, observer).map_err(MapError::Io)?);
    let res = basins::assemble(
        &job,
        &plan,
        records,
        spec.grid.clone(),
        spec.tol,
        (started.elapsed().as_secs_f64(), engine.describe()),
    );
    let settings =
        json!({"engine": first.identity["engine"], "tiling": tiling, "merged_from": dirs});
    basins::finish(
        out,
        engine.as_ref(),
        &spec,
        &plan,
        &job,
        res,
        settings,
        observer,
    )
    .map_err(MapError::Io)
}
