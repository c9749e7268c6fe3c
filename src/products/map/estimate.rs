//! `map --estimate`: what a map (and a shard of it) will cost, said without computing it (see
//! [`crate::products::estimate`] for what the numbers mean and how they are measured).

use super::{MapSpec, LABEL_SLOTS};
use crate::engine::select::EngineChoice;
use crate::engine::Engine;
use crate::io::{checkpoint, npy};
use crate::job::cost;
use crate::job::tiles::{Shard, Tiling};
use crate::job::{Job, Plan};
use crate::observe::{Event, Observer};
use crate::products::driver::ProductError;
use crate::products::estimate::{self, Disk, Estimate, Sample, ShardSteps, SAMPLE_INSTANCES};
use crate::render::map_image;

/// How the map would be run.
#[derive(Clone, Debug)]
pub struct EstimateRun<'a> {
    /// Cells per tile (`None`: the engine's preference), as `map --tile`.
    pub tile: Option<usize>,
    /// The shard the command computes.
    pub shard: Shard,
    /// The engine choice, for the other backends' calibration (threads, adapter).
    pub choice: &'a EngineChoice,
    /// The limit the run is checked against.
    pub max_steps: u64,
    /// Initial conditions per cell of a multi-IC map (`map --ics`; only 1 is estimated).
    pub ics: usize,
    /// Whether the map's periodic cells are then refined by Newton–shooting (`map --floquet`:
    /// not counted, said in a note).
    pub floquet: bool,
}

/// The estimate of the map `spec` under `plan` on `engine` (the engine that would run it): the
/// bound and the expected instance-steps of the job and of `opts.shard`, memory and disk, and
/// every backend's time on this machine. Runs [`SAMPLE_INSTANCES`] of the map's instances in
/// full and a short calibration per backend; writes nothing.
pub fn estimate(
    spec: &MapSpec,
    plan: &Plan,
    engine: &dyn Engine,
    opts: &EstimateRun<'_>,
    observer: &dyn Observer,
) -> Result<Estimate, ProductError> {
    spec.check()
        .map_err(|e| ProductError::invalid(e.to_string()))?;
    if opts.ics > 1 {
        return Err(ProductError::invalid(format!(
            "--estimate covers maps of one initial condition per cell or an --ensemble, not --ics {}: expected --ics 1",
            opts.ics
        )));
    }
    let (rows, cols, k) = (spec.im.n, spec.f.n, spec.members());
    let fs = spec.f.centres();
    // Bound of one instance per column, and prefix sums for the tiles' bounds.
    let mut prefix = vec![0u128; cols + 1];
    for (c, &f) in fs.iter().enumerate() {
        let n = cost::steps_per_period(f, plan.dt_max, plan.min_steps)?.get() as u128;
        prefix[c + 1] = prefix[c] + cost::periods_at(plan, f)? as u128 * n;
    }
    let sat = |v: u128| u64::try_from(v).unwrap_or(u64::MAX);
    let tiling = spec.engine_tiling(engine, opts.tile);
    let tile_bound = |t: usize| -> u128 {
        let (rs, cs) = tiling.block_extent(t).expect("maps are tiled in blocks");
        rs.len() as u128 * (prefix[cs.end] - prefix[cs.start]) * k as u128
    };
    let bound = prefix[cols] * rows as u128 * k as u128;
    let instances = (spec.cells() as u64).saturating_mul(k as u64);

    if matches!(plan.transient, crate::job::Transient::Adaptive { .. }) {
        observer.event(&Event::Note {
            text: "estimate: running the sample in full",
        });
    }
    let sample_job = || spec.tile_job(&estimate::lattice(rows, cols, SAMPLE_INSTANCES.div_ceil(k)));
    let sample = Sample::of(engine, &sample_job, plan, instances)?;
    let steps = sample.apply(sat(bound));
    let shard = (opts.shard != Shard::ALL).then(|| {
        let n = opts.shard.count;
        let mut per = vec![0u128; n];
        for t in 0..tiling.count() {
            per[t % n] += tile_bound(t);
        }
        let largest = (0..n)
            .max_by_key(|&s| (per[s], usize::MAX - s))
            .unwrap_or(0);
        let mine = opts.shard.tiles(tiling.count());
        ShardSteps {
            shard: opts.shard,
            tiles: mine.len(),
            of_tiles: tiling.count(),
            instances: mine.iter().map(|&t| (tiling.len_of(t) * k) as u64).sum(),
            steps: sample.apply(sat(per[opts.shard.index])),
            largest: Shard {
                index: largest,
                count: n,
            },
            largest_steps: sample.apply(sat(per[largest])),
        }
    });

    let per_f = (rows as u64)
        .saturating_mul(k as u64)
        .div_ceil(opts.shard.count as u64);
    let groups: Vec<(f64, u64)> = fs.iter().map(|&f| (f, per_f)).collect();
    let memory = estimate::memory(plan, &groups, engine, instances)?;
    let disk = disk(spec, plan, &tiling, opts.shard);

    let column = cols / 2;
    let batch = |m: usize| -> Job {
        let cells: Vec<usize> = (0..m.div_ceil(k))
            .map(|i| (i % rows) * cols + column)
            .collect();
        let mut job = spec.tile_job(&cells);
        job.instances.truncate(m);
        job
    };
    let times = estimate::calibrate_backends(engine, opts.choice, &batch, plan, observer);
    let mut notes = Vec::new();
    if sample.instances as u64 == instances {
        notes.push("the sample is the whole map: the expected count is exact".to_string());
    }
    if opts.floquet {
        notes.push("the Newton refinement of --floquet (after the map) is not counted".to_string());
    }
    Ok(Estimate {
        job: format!(
            "{}x{} map{}, model {}, current {}",
            cols,
            rows,
            if k > 1 {
                format!(" with an ensemble of {k} per cell")
            } else {
                String::new()
            },
            spec.model.name(),
            spec.current.name()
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

/// The map's outputs on disk: its `.npy` arrays (exact), its images (at most: uncompressed) and
/// its tile files (the whole job's and the shard's).
fn disk(spec: &MapSpec, plan: &Plan, tiling: &Tiling, shard: Shard) -> Disk {
    let (rows, cols, k) = (spec.im.n, spec.f.n, spec.members());
    let s = [rows, cols];
    let v = [rows, cols, 2];
    let mut arrays = npy::file_bytes::<i8>(&s)
        + 2 * npy::file_bytes::<f64>(&s)
        + npy::file_bytes::<u32>(&s)
        + 2 * npy::file_bytes::<f64>(&v)
        // f.npy and im.npy, the axes.
        + npy::file_bytes::<f64>(&[cols])
        + npy::file_bytes::<f64>(&[rows]);
    let (w, h) = map_image::SIZE;
    let png = |width: u64, height: u64| height * (3 * width + 1) * 1001 / 1000 + 4096;
    let figure = png(w as u64, h as u64);
    // map.png, figure.png, periods.png.
    let mut images = png(cols as u64, rows as u64) + 2 * figure;
    if plan.lyapunov {
        arrays += npy::file_bytes::<f64>(&s);
        images += figure;
    }
    if !spec.ensemble.is_ordinary() {
        arrays += npy::file_bytes::<i8>(&s)
            + 2 * npy::file_bytes::<f64>(&s)
            + npy::file_bytes::<u32>(&[rows, cols, LABEL_SLOTS])
            + npy::file_bytes::<u8>(&s);
        images += figure;
    }
    let tile_bytes = |t: usize| checkpoint::tile_file_bytes(tiling.len_of(t) * k);
    Disk {
        arrays,
        images_at_most: images,
        tiles: (0..tiling.count()).map(tile_bytes).sum(),
        shard_tiles: (shard != Shard::ALL).then(|| {
            shard
                .tiles(tiling.count())
                .into_iter()
                .map(tile_bytes)
                .sum()
        }),
    }
}
