//! Jobs (the instances to run), the Plan (how to run them), what they cost, tiles and where
//! finished tiles are kept; the per-instance Record is re-exported from [`crate::record`].

pub mod cost;
pub mod flags;
pub mod grid;
pub mod parse;
pub mod plan;
pub mod store;
pub mod tiles;

pub use crate::record::Record;
pub use grid::{
    AxisSpec, Instance, Job, PointRange, DEFAULT_F, DEFAULT_F_AXIS, DEFAULT_IC, DEFAULT_IM,
    DEFAULT_IM_AXIS,
};
pub use plan::{Plan, Schedule, Transient};
pub use store::{MemoryStore, Stored, TileStore};
pub use tiles::{Shard, Tiling};
