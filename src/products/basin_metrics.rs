//! The basin metrics of `magpend basins` ([`crate::analysis::basin_metrics`] applied to a computed
//! picture): S_b and S_bb of the attractor grid, the uncertainty exponent from ε-moved initial
//! conditions run through the same engine and plan as the grid, and the Wada test when the grid
//! holds three attractors or more.

use super::basins::BasinResult;
use crate::analysis::basin_metrics::{
    basin_entropy, boundary_cells, uncertainty_exponent, uncertainty_sample, wada_by_merging,
    BasinEntropy, UncertaintyExponent, Wada, DEFAULT_BOX, DEFAULT_EPSILONS,
};
use crate::classify::attractor::{cluster, Cycles};
use crate::engine::{run_job, Engine, Progress};
use crate::job::{Instance, Job, Plan};
use crate::trajectory::record_cycle;
use anyhow::Result;
use serde::Serialize;
use std::time::Instant;

/// How the metrics are computed.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct MetricsSpec {
    /// Box side n of the basin entropy, cells.
    pub box_side: usize,
    /// ε of the uncertainty exponent, cells of the grid.
    pub epsilons: Vec<f64>,
    /// Sampled boundary cells per ε (`None`: 15% of the grid's cells spread over the ε, at least
    /// 100 per ε, or the grid's cells when fewer).
    pub samples: Option<usize>,
    /// Seed of the sample.
    pub seed: u64,
    /// Largest distance (cells) the Wada test allows between merged boundaries.
    pub wada_tolerance: usize,
}

impl Default for MetricsSpec {
    fn default() -> Self {
        MetricsSpec {
            box_side: DEFAULT_BOX,
            epsilons: DEFAULT_EPSILONS.to_vec(),
            samples: None,
            seed: 1,
            wada_tolerance: 1,
        }
    }
}

impl MetricsSpec {
    /// Samples per ε for a grid of `cells` cells.
    pub fn samples_for(&self, cells: usize) -> usize {
        self.samples
            .unwrap_or_else(|| (cells * 15 / 100 / self.epsilons.len().max(1)).max(cells.min(100)))
    }
}

/// What the metrics found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BasinMetrics {
    /// S_b and S_bb.
    pub entropy: BasinEntropy,
    /// α and f(ε).
    pub uncertainty: UncertaintyExponent,
    /// The Wada test (`None` with fewer than 3 attractors).
    pub wada: Option<Wada>,
    /// Instances run for α.
    pub instances: usize,
    /// Wall time of the metrics (engine runs included), s.
    pub wall_s: f64,
}

/// Computes the metrics of `res` (the grid of `job`, probes after it) under `plan` on `engine`.
pub fn compute(
    engine: &dyn Engine,
    job: &Job,
    plan: &Plan,
    res: &BasinResult,
    spec: &MetricsSpec,
    progress: &dyn Progress,
) -> Result<BasinMetrics> {
    let started = Instant::now();
    let [rows, cols] = res.grid.shape();
    let index = &res.clustering.index;
    let entropy = basin_entropy(index, rows, cols, spec.box_side);
    let boundary = boundary_cells(index, rows, cols);
    let samples = spec.samples_for(rows * cols);
    let sample = uncertainty_sample(&boundary, rows, cols, &spec.epsilons, samples, spec.seed);
    let g = &res.grid;
    let moved: Vec<Instance> = sample
        .moved
        .iter()
        .flatten()
        .map(|p| Instance {
            f: g.f,
            amplitude: g.im,
            ic: [
                g.theta.min + p[0] * (g.theta.max - g.theta.min),
                g.omega.min + p[1] * (g.omega.max - g.omega.min),
            ],
        })
        .collect();
    let n_moved = moved.len();
    let cells = rows * cols;
    // The grid and the moved points clustered together, so that they share attractor indices.
    let all = Job {
        instances: job.instances[..cells]
            .iter()
            .copied()
            .chain(moved)
            .collect(),
        ..job.clone()
    };
    let moved_job = Job {
        instances: all.instances[cells..].to_vec(),
        ..job.clone()
    };
    let moved_records = run_job(engine, &moved_job, plan, progress)?;
    let records: Vec<_> = res.records.iter().copied().chain(moved_records).collect();
    let joint = cluster(&records, &res.tol, Cycles::WhenAmbiguous, &|i| {
        record_cycle(&all, plan, &records, i)
    });
    let (grid_index, moved_index) = joint.index.split_at(cells);
    let mut moved_attractor = Vec::new();
    let mut rest = moved_index;
    for m in &sample.moved {
        let (now, later) = rest.split_at(m.len());
        moved_attractor.push(now.to_vec());
        rest = later;
    }
    let uncertainty = uncertainty_exponent(grid_index, &sample, &moved_attractor, boundary.len());
    let wada = wada_by_merging(
        index,
        rows,
        cols,
        spec.wada_tolerance,
        8 * spec.wada_tolerance,
    );
    Ok(BasinMetrics {
        entropy,
        uncertainty,
        wada,
        instances: n_moved,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
