//! `magpend merge`: the shards of any sharded product (a map, a basin picture), assembled by the
//! product they belong to.

use super::basin_shards;
use super::basins::BasinResult;
use super::driver::{self, Dest, ProductError};
use super::map::{self, MapSummary};
use crate::io::checkpoint::RunDir;
use crate::observe::Observer;
use serde_json::json;

pub use super::map::MergeSpec;

/// What a merge assembled.
#[derive(Debug)]
pub enum Merged {
    /// A map (see [`map::merge`]).
    Map(MapSummary),
    /// A basin picture: its probes and metrics computed on the shards' engine.
    Basins(Box<BasinResult>),
}

/// `magpend merge`: checks that `spec.dirs` hold shards of one job that together cover it,
/// claims `dest.dir` for `merge` (its settings: the job and the threshold) and writes there the
/// outputs of the unsharded run: a basin picture's when the first directory holds one (its
/// probes and metrics computed here, on the shards' backend with all cores), else a map's
/// (see [`map::merge`]).
///
/// No plan and no engine: the shards' manifests say both.
pub fn run(
    spec: &MergeSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<Merged, ProductError> {
    let Some(first) = spec.dirs.first() else {
        return Err(ProductError::invalid(
            "no shard directories given: expected at least one",
        ));
    };
    if !basin_shards::is_basins(first) {
        return Ok(Merged::Map(map::merge(spec, dest, observer)?));
    }
    map::check_min_confidence(spec.min_confidence)?;
    let job = RunDir::read_manifest(first)
        .map_err(driver::invalid_input)?
        .identity;
    let settings = json!({"job": job, "min_confidence": spec.min_confidence});
    let out = driver::claim(dest, "merge", &settings)?;
    let res = basin_shards::merge(&spec.dirs, dest.dir, observer)?;
    out.finish()?;
    Ok(Merged::Basins(Box::new(res)))
}
