//! Assembling a sharded map: the shards' run directories must hold one job, cut the same way, and
//! together cover it; the outputs are then those of an unsharded run.

use super::outputs::{write_outputs, MapSummary, RunInfo, TileBands};
use super::{MapError, MapSpec};
use crate::io::checkpoint::{first_difference, RunDir};
use crate::job::{Plan, Record, Stored, TileStore};
use crate::observe::{Event, Observer};
use serde_json::{json, Value};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Checks that `dirs` (each written by a map run with a shard) hold shards of one job that
/// together cover it, then writes the map's outputs into `out`. A damaged tile is read from
/// another directory holding it if there is one (reported to `observer`). Ensemble maps mark
/// cells below `min_confidence` as uncertain in `figure.png`.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    min_confidence: f64,
    observer: &dyn Observer,
) -> Result<MapSummary, MapError> {
    let started = Instant::now();
    let runs = open_shards(dirs)?;
    let first = &runs[0].manifest;
    if first.kind() != "map" {
        return Err(MapError::NotAMap {
            dir: dirs[0].clone(),
            kind: first.kind().to_string(),
        });
    }
    let spec: MapSpec = serde_json::from_value(first.identity["spec"].clone())
        .map_err(|e| MapError::Io(anyhow::Error::from(e).context("manifest spec")))?;
    let plan: Plan = serde_json::from_value(first.identity["plan"].clone())
        .map_err(|e| MapError::Io(anyhow::Error::from(e).context("manifest plan")))?;
    let tiling = first.tiling;
    check_covered(&runs)?;
    crate::io::atomic::prepare_dir(out).map_err(MapError::Io)?;
    let load = |t: usize, n: usize| load_tile(&runs, t, n, observer);
    let engine = engine_words(&first.identity["engine"]);
    let mut settings = spec.settings();
    settings["engine"] = first.identity["engine"].clone();
    settings["tiling"] = json!(tiling);
    settings["merged_from"] = json!(dirs);
    let bands = TileBands {
        tiling,
        per_cell: spec.members(),
        load: &load,
    };
    write_outputs(
        out,
        &spec,
        &plan,
        &bands,
        RunInfo {
            wall_s: started.elapsed().as_secs_f64(),
            engine: &engine,
            computed_steps: Some(0),
            min_confidence,
        },
        settings,
    )
    .map_err(|e| match e.downcast::<MapError>() {
        Ok(m) => m,
        Err(e) => MapError::Io(e),
    })
}

/// Opens the run directories `dirs` of a merge: they must hold shards of one job (naming the
/// first differing setting otherwise), cut into the same number of shards.
pub fn open_shards(dirs: &[PathBuf]) -> Result<Vec<RunDir>, MapError> {
    let runs = dirs
        .iter()
        .map(|d| RunDir::existing(d))
        .collect::<anyhow::Result<Vec<_>>>()
        .map_err(MapError::Io)?;
    let Some(first_run) = runs.first() else {
        return Err(MapError::Io(anyhow::anyhow!(
            "no shard directories given: expected at least one"
        )));
    };
    let first = &first_run.manifest;
    for r in &runs[1..] {
        if let Some(difference) = first_difference(&first.identity, &r.manifest.identity, "") {
            return Err(MapError::NotSameJob {
                first: dirs[0].clone(),
                other: r.dir().to_path_buf(),
                difference,
            });
        }
        if r.manifest.shard.count != first.shard.count {
            return Err(MapError::OtherSharding {
                first: dirs[0].clone(),
                first_count: first.shard.count,
                other: r.dir().to_path_buf(),
                other_count: r.manifest.shard.count,
            });
        }
    }
    Ok(runs)
}

/// Refuses shards (from [`open_shards`]) that do not cover their job, naming the missing tiles
/// and the shards they belong to.
pub fn check_covered(runs: &[RunDir]) -> Result<(), MapError> {
    let first = &runs[0].manifest;
    let tiling = first.tiling;
    let missing: Vec<usize> = (0..tiling.count())
        .filter(|&t| !runs.iter().any(|r| r.contains(t)))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let shards: BTreeSet<usize> = missing.iter().map(|t| t % first.shard.count).collect();
    Err(MapError::MissingTiles {
        missing,
        total: tiling.count(),
        shards: shards.into_iter().collect(),
        shard_count: first.shard.count,
    })
}

/// The `n` records of tile `t` from the first of `runs` that holds it undamaged (a damaged copy
/// is reported to `observer`).
pub fn load_tile(
    runs: &[RunDir],
    t: usize,
    n: usize,
    observer: &dyn Observer,
) -> anyhow::Result<Vec<Record>> {
    runs.iter()
        .find_map(|r| match r.load(t, n) {
            Stored::Found(records) => Some(records),
            Stored::Damaged { location, why } => {
                observer.event(&Event::TileDamaged {
                    tile: t,
                    location: &location,
                    why: &why,
                });
                None
            }
            Stored::Missing => None,
        })
        .ok_or_else(|| MapError::DamagedEverywhere { tile: t }.into())
}

/// An engine's identity as words (`backend cpu, precision f64`), not raw JSON.
fn engine_words(identity: &Value) -> String {
    match identity {
        Value::Object(fields) => fields
            .iter()
            .map(|(k, v)| match v {
                Value::String(s) => format!("{k} {s}"),
                other => format!("{k} {other}"),
            })
            .collect::<Vec<_>>()
            .join(", "),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}
