//! `magpend merge`: the shards of any sharded product, assembled by the product they belong to.

use super::basins::BasinResult;
use super::map::{self, MapError, MapSummary};
use crate::observe::Observer;
use std::path::{Path, PathBuf};

/// What a merge assembled.
#[derive(Debug)]
pub enum Merged {
    /// A map (see [`map::merge`]).
    Map(MapSummary),
    /// A basin picture (see [`super::basin_shards::merge`]).
    Basins(Box<BasinResult>),
}

/// Assembles the shards in `dirs` into `out`: a basin picture's when the first directory holds
/// one, else a map's (ensemble maps mark cells below `min_confidence` as uncertain).
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    min_confidence: f64,
    observer: &dyn Observer,
) -> Result<Merged, MapError> {
    match dirs.first() {
        Some(d) if super::basin_shards::is_basins(d) => Ok(Merged::Basins(Box::new(
            super::basin_shards::merge(dirs, out, observer)?,
        ))),
        _ => Ok(Merged::Map(map::merge(
            dirs,
            out,
            min_confidence,
            observer,
        )?)),
    }
}
