//! Every call from `explore` into the compute layers (engines, the tiled driver, products, the
//! trajectory path, run directories and map outputs) goes through this module's few functions, so
//! the rest of the server depends only on them and on the library's data types (`MapSpec`, `Plan`,
//! `Tiling`, `AxisSpec`, `Params`).

pub use crate::analysis::spectrum::Peak;

use crate::analysis::spectrum::{amplitude_spectrum, dominant_peaks};
use crate::classify::attractor::IdentityTolerance;
use crate::engine::select::{self, EngineChoice};
use crate::engine::Engine;
use crate::io::checkpoint::RunDir;
use crate::job::tiles::{Shard, Tiling};
use crate::job::{AxisSpec, Plan};
use crate::model::Current;
use crate::observe::{Counter, Event, Observer};
use crate::products::basins::{self, BasinGrid};
use crate::products::map::{self, DirOutcome, DirRun, MapError, MapSpec, MAX_BLOCK_ROWS};
pub use crate::products::map::{load_map, Layers, LoadedMap};
use crate::record::Record;
use crate::render::palette::Rgb;
use crate::trajectory::{simulate, TrajectorySpec};
use anyhow::Result;
use serde_json::{json, Value};
use std::ops::Range;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Builds the engine of `choice` (backend `auto` events are not shown: the page names the engine).
pub fn build_engine(choice: &EngineChoice) -> Result<Box<dyn Engine>> {
    select::build(choice, &Counter::default())
}

/// Tiles of a map streamed to the page: about 16 column strips (bands of at most
/// [`MAX_BLOCK_ROWS`] rows, like `magpend map`), never more cells per tile than the engine prefers.
pub fn tiling(spec: &MapSpec, engine: &dyn Engine) -> Tiling {
    spec.tiling(tile_cells(spec, engine))
}

/// Cells per tile of [`tiling`].
fn tile_cells(spec: &MapSpec, engine: &dyn Engine) -> usize {
    let rows = spec.im.n.min(MAX_BLOCK_ROWS);
    let by_engine = (engine.tile_size() / rows).max(1);
    let cols = spec.f.n.div_ceil(16).clamp(1, by_engine);
    rows * cols
}

/// What decides a map's records (the run manifest's identity, as `magpend map` writes it): two
/// views with equal identities are the same run directory.
pub fn run_identity(spec: &MapSpec, plan: &Plan, engine: &dyn Engine, tiling: Tiling) -> Value {
    map::manifest(spec, plan, engine, tiling, Shard::ALL).identity
}

/// Instance-steps a map can take at most (every cell running to its last period).
pub fn map_steps_bound(spec: &MapSpec, plan: &Plan) -> u64 {
    spec.f
        .centres()
        .iter()
        .map(|&f| instance_steps_bound(plan, f))
        .fold(0u64, u64::saturating_add)
        .saturating_mul(spec.im.n as u64)
}

/// Instance-steps one instance at `f` can take at most under `plan`.
fn instance_steps_bound(plan: &Plan, f: f64) -> u64 {
    (plan.schedule(f).last as u64).saturating_mul(plan.steps(f).get() as u64)
}

impl Layers {
    fn from_records(records: &[Record], lyapunov: bool) -> Self {
        Layers {
            label: records.iter().map(|r| r.label).collect(),
            periods: records.iter().map(|r| r.periods).collect(),
            mean_theta: records.iter().map(|r| r.mean_theta).collect(),
            amplitude: records.iter().map(|r| r.amplitude).collect(),
            lyapunov: lyapunov.then(|| records.iter().map(|r| r.lyapunov).collect()),
        }
    }
}

/// A finished block of a map: grid rows and columns it covers, and its layers.
#[derive(Clone, Debug)]
pub struct Block {
    /// The tile number (0 for a whole map read from a directory).
    pub tile: usize,
    /// Grid rows (row 0 the lowest I_m).
    pub rows: Range<usize>,
    /// Grid columns (column 0 the lowest f).
    pub cols: Range<usize>,
    /// The cells' layers.
    pub layers: Layers,
}

/// What a map computation reports while it runs.
pub trait MapEvents: Sync {
    /// Tile `block` is finished (computed now or found in the run directory).
    fn block(&self, block: Block);
    /// `cells` more cells are finished.
    fn cells(&self, cells: u64);
}

/// The map driver's observer for the page: finished tiles become [`Block`]s, finished instances
/// count cells, and the cancel flag is the stop request.
struct PageObserver<'a> {
    events: &'a dyn MapEvents,
    cancel: &'a AtomicBool,
    tiling: Tiling,
    lyapunov: bool,
}

impl Observer for PageObserver<'_> {
    fn done(&self, instances: u64, _steps: u64) {
        self.events.cells(instances);
    }

    fn event(&self, event: &Event<'_>) {
        if let Event::TileDone { tile, records, .. } = *event {
            let (rows, cols) = self
                .tiling
                .block_extent(tile)
                .expect("maps are tiled in blocks");
            self.events.block(Block {
                tile,
                rows,
                cols,
                layers: Layers::from_records(records, self.lyapunov),
            });
        }
    }

    fn stop_requested(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }
}

/// How a map computation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapEnd {
    /// Every tile is done and the map's outputs are in the run directory; `resumed` tiles were
    /// found there already.
    Done {
        /// Tiles found done.
        resumed: usize,
    },
    /// Stopped between tiles by the cancel flag; the finished tiles stay in the run directory.
    Cancelled,
}

/// Computes the map of `spec` under `plan` tile by tile into the run directory `dir` (skipping the
/// tiles it holds) with the library's map driver, reporting each finished tile to `events`; stops
/// before the next tile once `cancel` is set. When all tiles are done the map's outputs (arrays,
/// images, `meta.json`) are in `dir`, as `magpend map --out DIR` writes them (a directory that has
/// them already is only read).
pub fn compute_map(
    spec: &MapSpec,
    plan: &Plan,
    engine: &dyn Engine,
    dir: &Path,
    cancel: &AtomicBool,
    events: &dyn MapEvents,
) -> Result<MapEnd> {
    let observer = PageObserver {
        events,
        cancel,
        tiling: tiling(spec, engine),
        lyapunov: plan.lyapunov,
    };
    let outcome = if dir.join("meta.json").is_file() {
        let manifest = map::manifest(spec, plan, engine, observer.tiling, Shard::ALL);
        let store = RunDir::open(dir, manifest, false)?;
        map::run_tiles(spec, plan, engine, &store, Shard::ALL, &observer).map(|r| r.resumed)
    } else {
        let opts = DirRun {
            dir,
            tile: Some(tile_cells(spec, engine)),
            shard: Shard::ALL,
            resume: false,
            settings: json!({ "computed_by": "magpend explore" }),
            min_confidence: map::DEFAULT_MIN_CONFIDENCE,
            floquet: None,
        };
        map::run_in_dir(spec, plan, engine, &opts, &observer).map(|o| match o {
            DirOutcome::Map(report, ..) | DirOutcome::Shard(report) => report.resumed,
        })
    };
    match outcome {
        Ok(resumed) => Ok(MapEnd::Done { resumed }),
        Err(MapError::Interrupted { .. }) => Ok(MapEnd::Cancelled),
        Err(e) => Err(e.into()),
    }
}

/// One trajectory to compute: a point of the plane and how long to integrate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryRequest {
    /// Forcing frequency, Hz.
    pub f: f64,
    /// Current amplitude, A.
    pub im: f64,
    /// Initial (θ, ω), rad and rad/s.
    pub ic: [f64; 2],
    /// Periods integrated before recording.
    pub transient: u64,
    /// Periods recorded.
    pub periods: u64,
}

/// Steps per period of a trajectory at `f` under `plan`'s step rule.
pub fn steps_per_period(plan: &Plan, f: f64) -> u32 {
    plan.steps(f).get()
}

/// The default transient of `magpend simulate` at `f`, periods.
pub fn default_transient(f: f64) -> u64 {
    crate::products::trajectory::default_transient(f)
}

/// A computed trajectory, thinned for display.
#[derive(Clone, Debug)]
pub struct TrajectoryResult {
    /// Steps per period.
    pub steps_per_period: u32,
    /// RK4 step, s.
    pub dt: f64,
    /// Samples kept: every `stride`-th step of the recorded window.
    pub stride: usize,
    /// Time of each kept sample, s.
    pub t: Vec<f64>,
    /// θ of each kept sample, rad.
    pub theta: Vec<f64>,
    /// ω of each kept sample, rad/s.
    pub omega: Vec<f64>,
    /// Stroboscopic points (t, θ, ω) at t = nT.
    pub poincare: Vec<[f64; 3]>,
    /// Spectrum of θ over the recorded window (every step), bins up to `f_max`: Hz and rad.
    pub spectrum: (Vec<f64>, Vec<f64>),
    /// Its dominant peaks.
    pub peaks: Vec<Peak>,
    /// Whether the state became non-finite.
    pub diverged: bool,
}

/// Integrates one trajectory of the physics of `spec` (parameters, model, current) with the step
/// rule of `plan`, on the CPU f64 path of `magpend simulate`, keeping at most `max_points` samples.
pub fn trajectory(
    spec: &MapSpec,
    plan: &Plan,
    req: &TrajectoryRequest,
    max_points: usize,
) -> TrajectoryResult {
    let n = plan.steps(req.f);
    let ts = TrajectorySpec {
        model: spec.model,
        current: Current {
            kind: spec.current,
            amplitude: req.im,
            duty: spec.duty,
        },
        f: req.f,
        ic: req.ic,
        transient_periods: req.transient,
        periods: req.periods,
        n,
    };
    let tr = simulate(&spec.params, &ts);
    let stride = tr.t.len().div_ceil(max_points.max(1)).max(1);
    let thin = |v: &[f64]| v.iter().step_by(stride).copied().collect::<Vec<_>>();
    let (freq, amplitude, peaks) = if tr.theta.len() > 2 && !tr.diverged {
        let s = amplitude_spectrum(&tr.theta[..tr.theta.len() - 1], tr.dt);
        let peaks = dominant_peaks(&s, 0.05, 6);
        let f_max = (6.0 * req.f).max(10.0).min(0.5 / tr.dt);
        let keep = s.freq.iter().take_while(|&&f| f <= f_max).count();
        (s.freq[..keep].to_vec(), s.amplitude[..keep].to_vec(), peaks)
    } else {
        (vec![], vec![], vec![])
    };
    TrajectoryResult {
        steps_per_period: n.get(),
        dt: tr.dt,
        stride,
        t: thin(&tr.t),
        theta: thin(&tr.theta),
        omega: thin(&tr.omega),
        poincare: tr.poincare,
        spectrum: (freq, amplitude),
        peaks,
        diverged: tr.diverged,
    }
}

/// A basin picture to compute at one point of the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasinsRequest {
    /// Forcing frequency, Hz.
    pub f: f64,
    /// Current amplitude, A.
    pub im: f64,
    /// θ0 axis, rad (columns).
    pub theta: AxisSpec,
    /// ω0 axis, rad/s (rows).
    pub omega: AxisSpec,
}

/// Instance-steps a basin picture can take at most.
pub fn basins_steps_bound(plan: &Plan, req: &BasinsRequest) -> u64 {
    instance_steps_bound(plan, req.f)
        .saturating_mul(req.theta.n as u64)
        .saturating_mul(req.omega.n as u64)
}

/// One attractor of a basin picture.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AttractorInfo {
    /// Short name (`period-2`, `chaotic-left`, `diverged`).
    pub name: String,
    /// Its record label.
    pub label: i8,
    /// Legend text (kind, mean θ, share).
    pub legend: String,
    /// Share of the grid.
    pub share: f64,
    /// Display colour.
    pub color: Rgb,
}

/// A computed basin picture.
#[derive(Clone, Debug)]
pub struct BasinsResult {
    /// Attractor index of each cell, row-major (row 0 the lowest ω0).
    pub attractor: Vec<u32>,
    /// The attractors.
    pub attractors: Vec<AttractorInfo>,
    /// Wall time, s.
    pub wall_s: f64,
    /// The engine's description.
    pub engine: String,
}

/// Basins of attraction at `req` with the physics of `spec` and `plan` (Lyapunov off), on
/// `engine`, with the default attractor identity tolerances of `magpend basins`.
pub fn basins(
    engine: &dyn Engine,
    spec: &MapSpec,
    plan: &Plan,
    req: &BasinsRequest,
) -> Result<BasinsResult> {
    let started = Instant::now();
    let grid = BasinGrid {
        theta: req.theta,
        omega: req.omega,
        f: req.f,
        im: req.im,
        probes: vec![],
    };
    let job = grid.job(spec.params.clone(), spec.model, spec.current, spec.duty);
    let plan = Plan {
        lyapunov: false,
        ..*plan
    };
    let res = basins::compute(
        engine,
        &job,
        &plan,
        grid,
        IdentityTolerance::default(),
        &Counter::default(),
    )?;
    let attractors = res
        .clustering
        .attractors
        .iter()
        .enumerate()
        .map(|(k, a)| AttractorInfo {
            name: a.kind.name(),
            label: a.kind.label(),
            legend: basins::legend_text(a, res.share(k)),
            share: res.share(k),
            color: basins::attractor_color(k, a),
        })
        .collect();
    Ok(BasinsResult {
        attractor: res.clustering.index.clone(),
        attractors,
        wall_s: started.elapsed().as_secs_f64(),
        engine: res.engine,
    })
}
