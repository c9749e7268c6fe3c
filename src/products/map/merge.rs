//! Assembling a sharded map: the shards' run directories must hold one job, cut the same way, and
//! together cover it; the outputs are then those of an unsharded run.

use super::outputs::{write_outputs, MapSummary, RunInfo, TileBands};
use super::{MapError, MapSpec};
use crate::io::checkpoint::{first_difference, RunDir};
use crate::job::tiles::Tiling;
use crate::job::{Plan, Record, Stored, TileStore};
use crate::observe::{Event, Observer};
use crate::products::driver::{self, Dest, ProductError};
use serde_json::{json, Value};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `magpend merge` assembles.
#[derive(Clone, Debug, PartialEq)]
pub struct MergeSpec {
    /// The shards' run directories (each written by a map run with a shard).
    pub dirs: Vec<PathBuf>,
    /// Ensemble maps: cells whose confidence is below this are marked uncertain in
    /// `figure.png`.
    pub min_confidence: f64,
}

/// `magpend merge`: checks that `spec.dirs` hold shards of one job that together cover it,
/// claims `dest.dir` for `merge` (its settings: the job and the threshold) and writes the map's
/// outputs there. A damaged tile is read from another directory holding it if there is one
/// (reported to `observer`).
///
/// No plan, no engine and no cost: nothing is integrated, the shards' records are assembled.
pub fn merge(
    spec: &MergeSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<MapSummary, ProductError> {
    let started = Instant::now();
    check_min_confidence(spec.min_confidence)?;
    let shards = Shards::open(&spec.dirs)?;
    let settings =
        json!({"job": shards.runs[0].manifest.identity, "min_confidence": spec.min_confidence});
    let out = driver::claim(dest, "merge", &settings)?;
    let summary = shards.write(&spec.dirs, dest.dir, spec.min_confidence, started, observer)?;
    out.finish()?;
    Ok(summary)
}

/// Refuses a confidence threshold outside [0, 1].
pub(crate) fn check_min_confidence(min_confidence: f64) -> Result<(), ProductError> {
    if !(0.0..=1.0).contains(&min_confidence) {
        return Err(ProductError::invalid(format!(
            "--min-confidence {min_confidence} is out of range: expected a share in [0, 1]"
        )));
    }
    Ok(())
}

/// The shards of one job, checked to cover it.
struct Shards {
    runs: Vec<RunDir>,
    spec: MapSpec,
    plan: Plan,
    tiling: Tiling,
}

impl Shards {
    /// Opens `dirs` and checks that they hold shards of one job, cut the same way, that
    /// together cover it.
    fn open(dirs: &[PathBuf]) -> Result<Self, MapError> {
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
        Ok(Shards {
            runs,
            spec,
            plan,
            tiling,
        })
    }

    /// Writes the map's outputs into `out` (see [`merge`]).
    fn write(
        &self,
        dirs: &[PathBuf],
        out: &Path,
        min_confidence: f64,
        started: Instant,
        observer: &dyn Observer,
    ) -> Result<MapSummary, MapError> {
        let (runs, spec, plan, tiling) = (&self.runs, &self.spec, &self.plan, self.tiling);
        let first = &runs[0].manifest;
        let load = |t: usize, n: usize| load_tile(runs, t, n, observer);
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
            spec,
            plan,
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
