//! The (f, I_m) periodicity map of the paper's Figs 16 and 17.
//!
//! - [`MapSpec`] (made by [`MapSpec::builder`]) says what is computed;
//! - [`run`] is `magpend map` as one call ([`MapRun`]: the map and its modes): checks, memory and
//!   cost, folder claim, computation and outputs;
//! - [`run_tiles`] is the resumable, sharded driver: tile by tile through an engine into a
//!   [`crate::job::TileStore`] (the run directory on disk, or memory), reporting every finished
//!   tile to the observer and stopping between tiles when it asks ([`run_tiled`]: the same for
//!   any product cut into tiles of cells, a basin grid's shards too);
//! - [`run_in_dir`] is the map on a run directory (opened or resumed, the run, the outputs)
//!   without the product's claim and cost check, for a caller that owns the folder;
//! - [`load_map`] reads a map directory back (spec, plan, arrays);
//! - [`estimate`] (`map --estimate`) says what a map and its shards will cost, computing a sample;
//! - [`merge`] assembles the outputs of a sharded run from its shards' directories;
//! - [`Ensemble`]: K instances per cell and the confidence outputs (`ensemble.rs`);
//! - [`write_outputs`] writes the arrays, images and sidecar from records delivered band by band;
//! - [`figures`]: figure.png and the continuous figures, with or without curves drawn over them;
//! - [`write_floquet`] (`map --floquet`) refines every periodic cell by Newton–shooting and writes
//!   its Floquet multipliers.

mod ensemble;
mod error;
mod estimate;
pub mod figures;
mod floquet;
mod merge;
mod outputs;
mod product;
mod read;
mod run;
mod spec;

pub use crate::record::label_name;
pub use ensemble::{
    is_transient_limited, verdict, CellVerdict, Ensemble, EnsembleSummary, DEFAULT_MIN_CONFIDENCE,
    DEFAULT_PERTURB, LABEL_SLOTS, LYAPUNOV_CLEARLY_POSITIVE,
};
pub use error::MapError;
pub use estimate::{estimate, EstimateRun};
pub use figures::Frame;
pub use floquet::{write_floquet, FloquetSummary};
pub(crate) use merge::check_min_confidence;
pub use merge::{check_covered, load_tile, merge, open_shards, MergeSpec};
pub use outputs::{write_outputs, MapSummary, RecordBands, RunInfo, TileBands};
pub use product::{run, MapReport, MapRun};
pub use read::{load_map, read_grid, Layers, LoadedMap};
pub use run::{
    check_memory, manifest, run_in_dir, run_tiled, run_tiles, shard_cells, tiling, DirOutcome,
    DirRun, RunReport, Tiles,
};
pub use spec::{MapSpec, MapSpecBuilder, SpecError, MAX_BLOCK_ROWS};
