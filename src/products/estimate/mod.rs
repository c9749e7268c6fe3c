//! What a job will cost, said before it is run (`map --estimate`, `basins --estimate`): its
//! instance-steps, the memory and disk its outputs take, and the time each backend of this
//! machine would need, so that a user can size a job and a cluster array before submitting them.
//!
//! Instance-steps come in two kinds:
//! - the **bound**: every instance integrating to its last period, exact and computed without
//!   running anything (what `--max-steps` is checked against). With a fixed transient it is what
//!   the run integrates, except for instances that diverge (they stop early);
//! - the **expected** count: with a fixed transient, the bound; with the adaptive one, the bound
//!   times the share of it that a [`Sample`] of the job's own instances, run in full with the
//!   job's plan on the engine that will run the job, actually integrated (the adaptive transient
//!   stops most instances early, and where depends on the dynamics: no formula knows it). The
//!   share is a ratio estimator with its standard error; a sample that is the whole job makes it
//!   exact.
//!
//! Time: each backend ([`Rate`]) is calibrated by short runs of the job's instances at one
//! frequency with a fixed transient (the job's steps per period and options), growing (in
//! instances up to the engine's tile, then in periods) until one lasts half a second; expected
//! seconds are expected instance-steps over that rate.

mod calibrate;
mod text;

pub use calibrate::{calibrate, calibrate_backends, BackendTime, Rate};
pub use text::plan_words;

use crate::engine::Engine;
use crate::job::cost::{self, CostError};
use crate::job::tiles::Shard;
use crate::job::{Job, Plan, Transient};
use crate::observe::Counter;
use serde::Serialize;
use std::time::Instant;

/// Instances run in full for the expected count (at most; the whole job when it is smaller).
pub const SAMPLE_INSTANCES: usize = 64;

/// Instance-steps of a part of a job (the whole job or a shard).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Steps {
    /// Every instance to its last period (exact; what `--max-steps` is checked against).
    pub bound: u64,
    /// The bound times the sample's share of it (exact when the sample is the whole job).
    pub expected: u64,
    /// One standard error of `expected`.
    pub error: u64,
}

/// Instances of the job run in full with its plan on the engine that will run it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Instances run.
    pub instances: usize,
    /// Instances of the job they were drawn from.
    pub population: u64,
    /// Instance-steps they integrated.
    pub steps: u64,
    /// Their bound.
    pub bound: u64,
    /// `steps / bound`.
    pub share: f64,
    /// One standard error of `share` (ratio estimator, finite-population corrected).
    pub share_error: f64,
    /// The engine that ran them.
    pub engine: String,
    /// Wall time, s.
    pub wall_s: f64,
}

impl Sample {
    /// Runs `job` (the sample's instances, drawn from `population` instances) under `plan` on
    /// `engine`.
    pub fn run(
        engine: &dyn Engine,
        job: &Job,
        plan: &Plan,
        population: u64,
    ) -> anyhow::Result<Sample> {
        let started = Instant::now();
        let n = job.instances.len();
        let records = engine.run(job, plan, 0..n, &Counter::default())?;
        let wall_s = started.elapsed().as_secs_f64();
        let mut pairs = Vec::with_capacity(n);
        for (inst, r) in job.instances.iter().zip(&records) {
            let steps = plan.steps(inst.f).get() as u64;
            pairs.push((
                r.periods as u64 * steps,
                cost::periods_at(plan, inst.f)? * steps,
            ));
        }
        let (share, share_error) = ratio(&pairs, population);
        Ok(Sample {
            instances: n,
            population,
            steps: pairs.iter().map(|p| p.0).sum(),
            bound: pairs.iter().map(|p| p.1).sum(),
            share,
            share_error,
            engine: engine.describe(),
            wall_s,
        })
    }

    /// The sample of a job of `population` instances under `plan`: none with a fixed transient
    /// (every instance integrates to its last period, unless it diverges: the bound is the
    /// count), else `job()` run in full on `engine` (see [`Sample::run`]).
    pub fn of(
        engine: &dyn Engine,
        job: &dyn Fn() -> Job,
        plan: &Plan,
        population: u64,
    ) -> anyhow::Result<Sample> {
        match plan.transient {
            Transient::Fixed { .. } => Ok(Sample {
                instances: 0,
                population,
                steps: 0,
                bound: 0,
                share: 1.0,
                share_error: 0.0,
                engine: String::new(),
                wall_s: 0.0,
            }),
            Transient::Adaptive { .. } => Sample::run(engine, &job(), plan, population),
        }
    }

    /// The steps of a part of the job whose bound is `bound`.
    pub fn apply(&self, bound: u64) -> Steps {
        let scale = |s: f64| (s * bound as f64).round().min(u64::MAX as f64) as u64;
        Steps {
            bound,
            expected: if self.share == 1.0 {
                bound
            } else {
                scale(self.share)
            },
            error: scale(self.share_error),
        }
    }
}

/// The ratio estimator Σy / Σx of `(y, x)` pairs drawn from `population` units, with its standard
/// error (Cochran's approximation, finite-population corrected: 0 when the pairs are all units).
pub fn ratio(pairs: &[(u64, u64)], population: u64) -> (f64, f64) {
    let n = pairs.len();
    let (sy, sx) = pairs
        .iter()
        .fold((0f64, 0f64), |(a, b), &(y, x)| (a + y as f64, b + x as f64));
    if n == 0 || sx == 0.0 {
        return (1.0, 0.0);
    }
    let r = sy / sx;
    if n < 2 {
        return (r, 0.0);
    }
    let mean_x = sx / n as f64;
    let residual: f64 = pairs
        .iter()
        .map(|&(y, x)| (y as f64 - r * x as f64).powi(2))
        .sum::<f64>()
        / (n - 1) as f64;
    let fpc = (1.0 - n as f64 / population.max(n as u64) as f64).max(0.0);
    (r, (fpc * residual / n as f64).sqrt() / mean_x)
}

/// About `n` cells of a `rows × cols` grid on a lattice at the centres of equal strata (every
/// cell when the grid has at most `n`), row-major indices.
pub fn lattice(rows: usize, cols: usize, n: usize) -> Vec<usize> {
    if rows * cols <= n {
        return (0..rows * cols).collect();
    }
    let sc = ((n as f64 * cols as f64 / rows as f64).sqrt().round() as usize).clamp(1, cols.min(n));
    let sr = (n / sc).clamp(1, rows);
    let mut cells = Vec::with_capacity(sr * sc);
    for i in 0..sr {
        let r = (2 * i + 1) * rows / (2 * sr);
        for j in 0..sc {
            cells.push(r * cols + (2 * j + 1) * cols / (2 * sc));
        }
    }
    cells
}

/// Instance-steps of a shard of the job, beside the largest shard's (which sets an array's wall
/// time).
#[derive(Clone, Debug, Serialize)]
pub struct ShardSteps {
    /// The shard.
    pub shard: Shard,
    /// Its tiles.
    pub tiles: usize,
    /// Tiles of the job.
    pub of_tiles: usize,
    /// Its instances.
    pub instances: u64,
    /// Its instance-steps.
    pub steps: Steps,
    /// The shard with the largest bound.
    pub largest: Shard,
    /// That shard's instance-steps.
    pub largest_steps: Steps,
}

/// Bytes the job's outputs take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Disk {
    /// The `.npy` arrays (exact).
    pub arrays: u64,
    /// The PNG images, at most (uncompressed size).
    pub images_at_most: u64,
    /// The tile files of the whole job (what `--resume` and `merge` read; none: 0).
    pub tiles: u64,
    /// The tile files of the shard (with `--shard`).
    pub shard_tiles: Option<u64>,
}

/// What `--estimate` says.
#[derive(Clone, Debug, Serialize)]
pub struct Estimate {
    /// The job in words (`48x48 map, model charges, current sine`).
    pub job: String,
    /// The plan in words.
    pub plan: String,
    /// Instances of the job.
    pub instances: u64,
    /// Its instance-steps.
    pub steps: Steps,
    /// The `--max-steps` the run is checked against.
    pub max_steps: u64,
    /// The shard's (with `--shard`).
    pub shard: Option<ShardSteps>,
    /// The sample behind `expected`.
    pub sample: Sample,
    /// Memory while computing, as the run's own check counts it (bytes), and what most of it is for.
    pub memory: (u64, &'static str),
    /// Disk taken by the outputs.
    pub disk: Disk,
    /// Every backend's calibration.
    pub times: Vec<BackendTime>,
    /// What the estimate leaves out.
    pub notes: Vec<String>,
}

/// The memory of `groups` (as the run's cost check counts it: `(f, instances at f)`, `kept`
/// records held) on `engine`.
pub fn memory(
    plan: &Plan,
    groups: &[(f64, u64)],
    engine: &dyn Engine,
    kept: u64,
) -> Result<(u64, &'static str), CostError> {
    let c = cost::estimate(plan, groups, engine.in_flight() as u64, kept)?;
    Ok((c.memory, c.memory_for))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_is_exact_on_the_whole_population_and_has_an_error_on_a_part() {
        let pairs = [(50, 100), (100, 100), (30, 100), (100, 100)];
        let (r, e) = ratio(&pairs, 4);
        assert_eq!((r, e), (0.7, 0.0));
        let (r, e) = ratio(&pairs, 400);
        assert_eq!(r, 0.7);
        // Residuals -20, 30, -40, 30 → s² = 3800/3; se = sqrt(0.99 · s²/4)/100.
        let want = (0.99f64 * 3800.0 / 3.0 / 4.0).sqrt() / 100.0;
        assert!((e - want).abs() < 1e-12, "{e} vs {want}");
        assert_eq!(ratio(&[(7, 7), (9, 9)], 100), (1.0, 0.0));
    }

    #[test]
    fn the_lattice_is_spread_over_the_grid_or_is_all_of_it() {
        let c = lattice(48, 48, 64);
        assert_eq!(c.len(), 64);
        let (rows, cols): (Vec<_>, Vec<_>) = c.iter().map(|&i| (i / 48, i % 48)).unzip();
        assert_eq!((rows[0], *rows.last().unwrap()), (3, 45));
        assert_eq!((cols[0], cols[7]), (3, 45));
        assert_eq!(lattice(4, 5, 64), (0..20).collect::<Vec<_>>());
        let mut wide = lattice(2, 4096, 64);
        assert!(
            wide.len() == 64 && wide.iter().all(|&i| i < 2 * 4096),
            "{wide:?}"
        );
        wide.dedup();
        assert_eq!(wide.len(), 64);
    }

    #[test]
    fn a_share_of_one_keeps_the_bound_exact() {
        let s = Sample {
            instances: 2,
            population: 10,
            steps: 5,
            bound: 5,
            share: 1.0,
            share_error: 0.0,
            engine: String::new(),
            wall_s: 0.0,
        };
        let big = (1u64 << 60) + 1;
        assert_eq!(s.apply(big).expected, big);
        let half = Sample { share: 0.5, ..s };
        assert_eq!(half.apply(10).expected, 5);
    }
}
