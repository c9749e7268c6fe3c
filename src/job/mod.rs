//! Jobs (the instances to run), the Plan (how to run them), tiles and the per-instance Record.

pub mod grid;
pub mod plan;
pub mod record;
pub mod tiles;

pub use grid::{AxisSpec, Instance, Job};
pub use plan::{Plan, Schedule, Transient};
pub use record::Record;
