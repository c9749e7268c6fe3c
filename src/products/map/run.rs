//! The resumable, sharded map driver: tile by tile through an engine into a [`TileStore`],
//! skipping the tiles the store already holds, stopping between tiles when the observer asks,
//! retrying a failed tile once, reporting every finished tile to the observer ([`run_tiles`]).
//! [`run_in_dir`] is the map on a run directory: open (or resume) it, run, write the outputs —
//! without the folder claim and the cost check of the product ([`super::run`]), for a caller
//! that owns its folders (the explorer's cache).

use super::floquet::{write_floquet, FloquetSummary};
use super::outputs::{write_outputs, MapSummary, RunInfo, TileBands};
use super::{MapError, MapSpec};
use crate::engine::Engine;
use crate::io::checkpoint::{Manifest, RunDir};
use crate::job::tiles::{Shard, Tiling};
use crate::job::{Plan, Record, Stored, TileStore};
use crate::observe::{Event, Observer};
use crate::orbit::NewtonSettings;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Bytes of memory one map cell needs at most (record, arrays, images).
const BYTES_PER_CELL: u64 = 200;

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// Tiles of this shard.
    pub tiles: usize,
    /// Tiles found already in the store.
    pub resumed: usize,
    /// Instance-steps computed in this run (resumed tiles count none).
    pub computed_steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
}

/// Passes everything to the caller's observer and counts the instance-steps reported.
struct Counting<'a> {
    inner: &'a dyn Observer,
    steps: AtomicU64,
}

impl Observer for Counting<'_> {
    fn done(&self, instances: u64, steps: u64) {
        self.steps.fetch_add(steps, Ordering::Relaxed);
        self.inner.done(instances, steps);
    }

    fn event(&self, event: &Event<'_>) {
        self.inner.event(event);
    }

    fn stop_requested(&self) -> bool {
        self.inner.stop_requested()
    }
}

/// Computes the tiles of `shard` that `store` does not hold yet (the store's tiling cuts the
/// map), saving each as it finishes; a tile found damaged is recomputed. Stops with
/// [`MapError::Interrupted`] before the next tile once `observer.stop_requested()`.
///
/// Every tile, computed or found, is reported as [`Event::TileDone`] with its cells and records,
/// so an interactive caller can draw the map as it fills in.
pub fn run_tiles(
    spec: &MapSpec,
    plan: &Plan,
    engine: &dyn Engine,
    store: &dyn TileStore,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<RunReport, MapError> {
    spec.check()?;
    let tiles = Tiles {
        job: &|cells| spec.tile_job(cells),
        per_cell: spec.members(),
    };
    run_tiled(&tiles, plan, engine, store, shard, observer)
}

/// The jobs of a tiled product's tiles.
pub struct Tiles<'a> {
    /// The job of a tile's cells (row-major cell indices), `per_cell` instances per cell.
    pub job: &'a dyn Fn(&[usize]) -> crate::job::Job,
    /// Instances per cell.
    pub per_cell: usize,
}

/// [`run_tiles`] for any product cut into tiles of cells (a map, a basin grid): computes the
/// tiles of `shard` that `store` does not hold, saving each, stopping between tiles when asked.
pub fn run_tiled(
    tiles_of: &Tiles<'_>,
    plan: &Plan,
    engine: &dyn Engine,
    store: &dyn TileStore,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<RunReport, MapError> {
    let started = Instant::now();
    let tiling = store.tiling();
    let tiles = shard.tiles(tiling.count());
    let counting = Counting {
        inner: observer,
        steps: AtomicU64::new(0),
    };
    let mut resumed = 0;
    let k = tiles_of.per_cell;
    for (done, &t) in tiles.iter().enumerate() {
        let cells = tiling.instances(t);
        let instances = instance_indices(&cells, k);
        match store.load(t, instances.len()) {
            Stored::Found(records) => {
                observer.done(instances.len() as u64, 0);
                tile_done(observer, t, &instances, &records, true);
                resumed += 1;
                continue;
            }
            Stored::Damaged { location, why } => observer.event(&Event::TileDamaged {
                tile: t,
                location: &location,
                why: &why,
            }),
            Stored::Missing => {}
        }
        if observer.stop_requested() {
            return Err(MapError::Interrupted {
                done,
                total: tiles.len(),
                location: store.location(),
            });
        }
        let job = (tiles_of.job)(&cells);
        let n = job.instances.len();
        let records = match engine.run(&job, plan, 0..n, &counting) {
            Ok(r) => r,
            Err(first) => {
                observer.event(&Event::TileRetried {
                    tile: t,
                    engine: &engine.describe(),
                    error: &format!("{first:#}"),
                });
                engine
                    .run(&job, plan, 0..n, &counting)
                    .map_err(|error| MapError::Engine { tile: t, error })?
            }
        };
        store.save(t, &records).map_err(MapError::Io)?;
        tile_done(observer, t, &instances, &records, false);
    }
    Ok(RunReport {
        tiles: tiles.len(),
        resumed,
        computed_steps: counting.steps.load(Ordering::Relaxed),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The job's instance numbers of `cells` with `k` members each (cell · k + m).
fn instance_indices(cells: &[usize], k: usize) -> Vec<usize> {
    if k == 1 {
        return cells.to_vec();
    }
    cells
        .iter()
        .flat_map(|&c| (0..k).map(move |m| c * k + m))
        .collect()
}

fn tile_done(
    observer: &dyn Observer,
    tile: usize,
    cells: &[usize],
    records: &[Record],
    resumed: bool,
) {
    observer.event(&Event::TileDone {
        tile,
        cells,
        records,
        resumed,
    });
}

/// The manifest of a map run: everything that decides its records (a resumed run or another
/// shard must have the same).
pub fn manifest(
    spec: &MapSpec,
    plan: &Plan,
    engine: &dyn Engine,
    tiling: Tiling,
    shard: Shard,
) -> Manifest {
    Manifest::new(
        "map",
        json!(spec),
        json!(plan),
        engine.identity(),
        tiling,
        shard,
    )
}

/// Refuses a map of `ics` records per cell that would not fit in the memory available.
pub fn check_memory(spec: &MapSpec, ics: usize) -> Result<(), MapError> {
    let cells = (spec.f.n as u64).saturating_mul(spec.im.n as u64);
    let need = cells
        .saturating_mul(BYTES_PER_CELL)
        .saturating_mul(ics as u64);
    match crate::job::cost::available_memory() {
        Some(available) if need > available => Err(MapError::TooLarge {
            cols: spec.f.n,
            rows: spec.im.n,
            need,
            available,
        }),
        _ => Ok(()),
    }
}

/// How [`run_in_dir`] runs (the product's [`super::MapRun`] makes one).
#[derive(Clone, Debug)]
pub struct DirRun<'a> {
    /// The run directory, also where the outputs go.
    pub dir: &'a Path,
    /// Cells per tile (`None`: the engine's preference).
    pub tile: Option<usize>,
    /// The part of the map this run computes.
    pub shard: Shard,
    /// Refuse to start: only continue a run already in `dir`.
    pub resume: bool,
    /// Settings of the caller recorded in `meta.json` beside the spec's (an object).
    pub settings: Value,
    /// Ensemble maps: cells whose confidence is below this are marked uncertain in `figure.png`.
    pub min_confidence: f64,
    /// Refine every periodic cell by Newton–shooting with these settings and write the Floquet
    /// outputs (see [`super::write_floquet`]); `None`: no Floquet outputs.
    pub floquet: Option<NewtonSettings>,
}

/// The tiling of a run: blocks of `tile` cells, or of the engine's preferred size in instances
/// (divided by the ensemble's members per cell).
pub fn tiling(spec: &MapSpec, engine: &dyn Engine, tile: Option<usize>) -> Tiling {
    spec.engine_tiling(engine, tile)
}

/// Cells of `shard` of the map cut by [`tiling`] (e.g. the length of a progress bar).
pub fn shard_cells(spec: &MapSpec, engine: &dyn Engine, tile: Option<usize>, shard: Shard) -> u64 {
    if shard == Shard::ALL {
        return spec.cells() as u64;
    }
    let tiling = tiling(spec, engine, tile);
    (shard.index..tiling.count())
        .step_by(shard.count)
        .map(|t| tiling.len_of(t) as u64)
        .sum()
}

/// What [`run_in_dir`] produced.
#[derive(Clone, Debug)]
pub enum DirOutcome {
    /// A shard's tiles are in the directory (assemble the shards with [`super::merge`]).
    Shard(RunReport),
    /// The map is complete and its outputs are written (with the Floquet refinement's summary
    /// when [`DirRun::floquet`] asked for it).
    Map(RunReport, MapSummary, Option<FloquetSummary>),
}

/// The whole map in a run directory: checks the memory, opens `opts.dir` (continuing the run it
/// holds, refused if it is another job's), computes the missing tiles of the shard and, when the
/// run is the whole map, writes every output (see [`write_outputs`]).
pub fn run_in_dir(
    spec: &MapSpec,
    plan: &Plan,
    engine: &dyn Engine,
    opts: &DirRun<'_>,
    observer: &dyn Observer,
) -> Result<DirOutcome, MapError> {
    spec.check()?;
    check_memory(spec, spec.members())?;
    crate::io::atomic::prepare_dir(opts.dir).map_err(MapError::Io)?;
    let tiling = tiling(spec, engine, opts.tile);
    let store = RunDir::open(
        opts.dir,
        manifest(spec, plan, engine, tiling, opts.shard),
        opts.resume,
    )?;
    let report = run_tiles(spec, plan, engine, &store, opts.shard, observer)?;
    observer.event(&Event::TilesFinished);
    if opts.shard != Shard::ALL {
        return Ok(DirOutcome::Shard(report));
    }
    let mut settings = spec.settings();
    settings["engine"] = json!(engine.describe());
    crate::io::sidecar::extend(&mut settings, &opts.settings);
    settings["tiling"] = json!(tiling);
    settings["resumed_tiles"] = json!(report.resumed);
    let load = |t: usize, n: usize| match store.load(t, n) {
        Stored::Found(records) => Ok(records),
        _ => Err(anyhow::anyhow!(
            "tile {t} vanished from {}",
            opts.dir.display()
        )),
    };
    let bands = TileBands {
        tiling,
        per_cell: spec.members(),
        load: &load,
    };
    let summary = write_outputs(
        opts.dir,
        spec,
        plan,
        &bands,
        RunInfo {
            wall_s: report.wall_s,
            engine: &engine.describe(),
            computed_steps: Some(report.computed_steps),
            min_confidence: opts.min_confidence,
        },
        settings,
    )
    .map_err(MapError::Io)?;
    let floquet = opts
        .floquet
        .as_ref()
        .map(|newton| write_floquet(opts.dir, spec, plan, &bands, newton))
        .transpose()
        .map_err(MapError::Io)?;
    Ok(DirOutcome::Map(report, summary, floquet))
}
