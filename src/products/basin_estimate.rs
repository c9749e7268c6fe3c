//! `basins --estimate`: what a basin picture (and a shard of it) will cost, said without computing
//! it (see [`crate::products::estimate`] for what the numbers mean and how they are measured).

use super::basin_shards::{self, cells_job};
use super::basins::{self, BasinSpec};
use crate::engine::select::EngineChoice;
use crate::engine::Engine;
use crate::io::{checkpoint, npy};
use crate::job::cost;
use crate::job::tiles::Shard;
use crate::job::Plan;
use crate::observe::{Event, Observer};
use crate::products::driver::ProductError;
use crate::products::estimate::{self, Disk, Estimate, Sample, ShardSteps, SAMPLE_INSTANCES};
use crate::render::map_image;

/// How the picture would be run.
#[derive(Clone, Debug)]
pub struct EstimateRun<'a> {
    /// Cells per tile of a shard (`None`: the engine's preference), as `basins --tile`.
    pub tile: Option<usize>,
    /// The shard the command computes (`None`: the whole picture in one run).
    pub shard: Option<Shard>,
    /// The engine choice, for the other backends' calibration (threads, adapter).
    pub choice: &'a EngineChoice,
    /// The limit the run is checked against.
    pub max_steps: u64,
}

/// The estimate of the basin picture `spec` under `plan` on `engine` (the engine that would run
/// it): instance-steps of the grid, its probes and the metrics' extra instances (and of
/// `opts.shard`'s cells, the rest being the merge's), memory, disk, and every backend's time on
/// this machine. Runs [`SAMPLE_INSTANCES`] of the grid's cells in full and a short calibration per
/// backend; writes nothing.
pub fn estimate(
    spec: &BasinSpec,
    plan: &Plan,
    engine: &dyn Engine,
    opts: &EstimateRun<'_>,
    observer: &dyn Observer,
) -> Result<Estimate, ProductError> {
    basins::check(spec)?;
    let g = &spec.grid;
    let (rows, cols, cells) = (g.omega.n, g.theta.n, g.cells());
    let n = cost::steps_per_period(g.f, plan.dt_max, plan.min_steps)?.get() as u128;
    let per = cost::periods_at(plan, g.f)? as u128 * n;
    let sat = |v: u128| u64::try_from(v).unwrap_or(u64::MAX);
    let alpha = spec.metrics.as_ref().map_or(0, |m| {
        (m.samples_for(cells) as u64).saturating_mul(m.epsilons.len() as u64)
    });
    let extra = (g.probes.len() as u64).saturating_add(alpha);
    let instances = (cells as u64).saturating_add(extra);

    if matches!(plan.transient, crate::job::Transient::Adaptive { .. }) {
        observer.event(&Event::Note {
            text: "estimate: running the sample in full",
        });
    }
    let sample_job = || cells_job(spec, &estimate::lattice(rows, cols, SAMPLE_INSTANCES));
    let sample = Sample::of(engine, &sample_job, plan, cells as u64)?;
    let steps = sample.apply(sat(instances as u128 * per));
    let tiling = basin_shards::tiling(spec, engine, opts.tile);
    let mut notes = Vec::new();
    let shard = opts.shard.map(|shard| {
        let count = shard.count;
        let mut per_shard = vec![0u128; count];
        for t in 0..tiling.count() {
            per_shard[t % count] += tiling.len_of(t) as u128 * per;
        }
        let largest = (0..count)
            .max_by_key(|&s| (per_shard[s], usize::MAX - s))
            .unwrap_or(0);
        let mine = shard.tiles(tiling.count());
        notes.push(format!(
            "the merge computes the {extra} instances of the probes and the metrics on the shards' backend: at most {}, expected {} instance-steps",
            sat(extra as u128 * per),
            sample.apply(sat(extra as u128 * per)).expected
        ));
        ShardSteps {
            shard,
            tiles: mine.len(),
            of_tiles: tiling.count(),
            instances: mine.iter().map(|&t| tiling.len_of(t) as u64).sum(),
            steps: sample.apply(sat(per_shard[shard.index])),
            largest: Shard {
                index: largest,
                count,
            },
            largest_steps: sample.apply(sat(per_shard[largest])),
        }
    });
    if alpha > 0 {
        notes.push(format!(
            "{alpha} of the instances are the uncertainty exponent's points near basin boundaries, expected here at the grid's average share"
        ));
    }
    if sample.instances == cells && extra == 0 && sample.share < 1.0 {
        notes.push("the sample is the whole grid: the expected count is exact".to_string());
    }

    let memory = estimate::memory(plan, &[(g.f, instances)], engine, instances)?;
    let shape = [rows, cols];
    let (w, h) = map_image::SIZE;
    let png = |width: u64, height: u64| height * (3 * width + 1) * 1001 / 1000 + 4096;
    let tile_bytes = |t: usize| checkpoint::tile_file_bytes(tiling.len_of(t));
    let disk = Disk {
        arrays: npy::file_bytes::<i32>(&shape)
            + npy::file_bytes::<i8>(&shape)
            + 2 * npy::file_bytes::<f64>(&shape),
        images_at_most: if spec.images {
            png(cols as u64, rows as u64) + png(w as u64, h as u64)
        } else {
            0
        },
        tiles: match opts.shard {
            Some(_) => (0..tiling.count()).map(tile_bytes).sum(),
            None => 0,
        },
        shard_tiles: opts
            .shard
            .map(|s| s.tiles(tiling.count()).into_iter().map(tile_bytes).sum()),
    };

    let batch = |m: usize| {
        let picks: Vec<usize> = (0..m)
            .map(|i| if m <= cells { i * cells / m } else { i % cells })
            .collect();
        cells_job(spec, &picks)
    };
    let times = estimate::calibrate_backends(engine, opts.choice, &batch, plan, observer);
    Ok(Estimate {
        job: format!(
            "{cols}x{rows} basins at f = {} Hz, I_m = {} A, model {}, current {}, {} probe(s), {}",
            crate::io::text::num(g.f),
            crate::io::text::num(g.im),
            spec.model.name(),
            spec.current.name(),
            g.probes.len(),
            if alpha > 0 {
                format!("{alpha} metric instances")
            } else {
                "no metric instances".to_string()
            }
        ),
        plan: estimate::plan_words(plan),
        instances,
        steps,
        max_steps: opts.max_steps,
        shard,
        sample,
        memory,
        disk,
        times,
        notes,
    })
}
