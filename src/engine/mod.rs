//! Engines run a Job's instances under a Plan and return one Record per instance. Only engines know
//! about devices. [`run_job`] runs a whole job in the engine's preferred tile size; the resumable
//! tiled driver of maps lives in `products::map`. Engines report progress and events to an
//! observer ([`Progress`] is [`crate::observe::Observer`] under the name engines have always used).

pub mod cpu;
pub mod gpu;
pub mod select;

use crate::job::{Job, Plan, Record};
use anyhow::Result;
use std::ops::Range;

pub use crate::observe::{Counter, Observer as Progress};

/// A way of computing records.
pub trait Engine: Sync {
    /// A one-line description (engine, precision, device), recorded in sidecars.
    fn describe(&self) -> String;
    /// What of this engine decides the records, e.g. `{"backend": "cpu", "precision": "f64"}`:
    /// a resumed run or a shard must compute with the same (recorded in run manifests).
    fn identity(&self) -> serde_json::Value;
    /// Instances per tile this engine prefers.
    fn tile_size(&self) -> usize;
    /// Instances integrated at once (what their working memory is counted for): a GPU holds a
    /// whole tile, the CPU engine a lane group per thread (a 64th of its tile).
    fn in_flight(&self) -> usize {
        (self.tile_size() / 64).max(1)
    }
    /// Records of `job.instances[range]`, in order.
    fn run(
        &self,
        job: &Job,
        plan: &Plan,
        range: Range<usize>,
        progress: &dyn Progress,
    ) -> Result<Vec<Record>>;
}

/// Runs the whole job tile by tile.
pub fn run_job(
    engine: &dyn Engine,
    job: &Job,
    plan: &Plan,
    progress: &dyn Progress,
) -> Result<Vec<Record>> {
    let n = job.instances.len();
    let tile = engine.tile_size().max(1);
    let mut out = Vec::with_capacity(n);
    let mut start = 0;
    while start < n {
        let end = (start + tile).min(n);
        out.extend(engine.run(job, plan, start..end, progress)?);
        start = end;
    }
    Ok(out)
}

/// Instance-steps a set of records represents (periods × N at each instance's f).
pub fn instance_steps(job: &Job, plan: &Plan, records: &[Record]) -> u64 {
    job.instances
        .iter()
        .zip(records)
        .map(|(i, r)| r.periods as u64 * plan.steps(i.f).get() as u64)
        .sum()
}
