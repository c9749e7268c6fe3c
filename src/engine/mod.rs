//! Engines run a Job's instances under a Plan and return one Record per instance. Only engines know
//! about devices; the driver here cuts the job into tiles and reports progress.

pub mod cpu;
pub mod gpu;
pub mod select;
pub mod tiled;

use crate::job::{Job, Plan, Record};
use anyhow::Result;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

/// Receives progress from engines (instances finished, RK4 steps spent).
pub trait Progress: Sync {
    /// `instances` more instances finished, having used `steps` instance-steps in all.
    fn done(&self, instances: u64, steps: u64);
}

/// A progress observer that only counts (tests, `--quiet`).
#[derive(Debug, Default)]
pub struct Counter {
    /// Instances finished.
    pub instances: AtomicU64,
    /// Instance-steps spent.
    pub steps: AtomicU64,
}

impl Progress for Counter {
    fn done(&self, instances: u64, steps: u64) {
        self.instances.fetch_add(instances, Ordering::Relaxed);
        self.steps.fetch_add(steps, Ordering::Relaxed);
    }
}

/// A way of computing records.
pub trait Engine: Sync {
    /// A one-line description (engine, precision, device), recorded in sidecars.
    fn describe(&self) -> String;
    /// What of this engine decides the records, e.g. `{"backend": "cpu", "precision": "f64"}`:
    /// a resumed run or a shard must compute with the same (recorded in run manifests).
    fn identity(&self) -> serde_json::Value;
    /// Instances per tile this engine prefers.
    fn tile_size(&self) -> usize;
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
