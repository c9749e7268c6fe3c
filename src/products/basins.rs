//! Basins of attraction: a θ0 × ω0 grid of initial conditions at fixed (f, I_m), every record
//! assigned to an attractor (see [`crate::classify::attractor`]), and the outputs.

use super::basin_estimate;
use super::basin_metrics::{self, BasinMetrics, MetricsSpec};
use super::driver::{self, Dest, ProductError};
use super::estimate::Estimate;
use super::map::RunReport;
use crate::classify::attractor::{
    cluster, Attractor, AttractorKind, Clustering, Cycles, IdentityTolerance,
};
use crate::engine::cpu::Precision;
use crate::engine::select::{Backend, EngineChoice};
use crate::engine::{instance_steps, run_job, Engine, Progress};
use crate::io::{self, npy};
use crate::job::{AxisSpec, Instance, Job, Plan, Record, Shard};
use crate::model::{CurrentKind, Params, TorqueModel};
use crate::observe::Observer;
use crate::render::map_image::{write_figure, write_raw, ColorGrid, Key, MapFigure};
use crate::render::palette::{Rgb, DIVERGED};
use crate::trajectory::record_cycle;
use anyhow::{bail, Result};
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

/// The grid of initial conditions: θ0 along columns, ω0 along rows (row 0 the lowest ω0), and
/// probe points run beside it (the attractor a given IC reaches, whatever cell it falls in).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BasinGrid {
    /// θ0 axis, rad (columns).
    pub theta: AxisSpec,
    /// ω0 axis, rad/s (rows).
    pub omega: AxisSpec,
    /// Forcing frequency, Hz.
    pub f: f64,
    /// Current amplitude, A.
    pub im: f64,
    /// Probe initial conditions (θ0, ω0), run in the same batch, not part of the picture.
    pub probes: Vec<[f64; 2]>,
}

impl BasinGrid {
    /// The shape (n_omega, n_theta).
    pub fn shape(&self) -> [usize; 2] {
        [self.omega.n, self.theta.n]
    }

    /// Number of grid cells.
    pub fn cells(&self) -> usize {
        self.omega.n * self.theta.n
    }

    /// The job: instance `row * n_theta + col` starts at (θ0\[col\], ω0\[row\]); the probes follow.
    pub fn job(&self, params: Params, model: TorqueModel, current: CurrentKind, duty: f64) -> Job {
        let (thetas, omegas) = (self.theta.centres(), self.omega.centres());
        let instances = omegas
            .iter()
            .flat_map(|&w| {
                thetas.iter().map(move |&t| Instance {
                    f: self.f,
                    amplitude: self.im,
                    ic: [t, w],
                })
            })
            .chain(self.probes.iter().map(|&ic| Instance {
                f: self.f,
                amplitude: self.im,
                ic,
            }))
            .collect();
        Job {
            params,
            model,
            current,
            duty,
            instances,
        }
    }

    /// The row-major cell containing (θ0, ω0), if it lies in the grid.
    pub fn cell(&self, theta0: f64, omega0: f64) -> Option<usize> {
        let idx = |a: &AxisSpec, v: f64| {
            let u = (v - a.min) / (a.max - a.min);
            (0.0..1.0)
                .contains(&u)
                .then(|| ((u * a.n as f64) as usize).min(a.n - 1))
        };
        Some(idx(&self.omega, omega0)? * self.theta.n + idx(&self.theta, theta0)?)
    }
}

/// A computed basin picture.
#[derive(Clone, Debug)]
pub struct BasinResult {
    /// The grid.
    pub grid: BasinGrid,
    /// Row-major records of the grid.
    pub records: Vec<Record>,
    /// Attractors and the attractor of each grid cell (`index` has one entry per cell; an
    /// attractor's `count` is its number of cells, its means are over cells and probes).
    pub clustering: Clustering,
    /// The record of each probe.
    pub probe_records: Vec<Record>,
    /// The attractor each probe reached.
    pub probe_attractor: Vec<usize>,
    /// The identity tolerances used.
    pub tol: IdentityTolerance,
    /// Wall time of the engine, s.
    pub engine_s: f64,
    /// Wall time of clustering (cycle recovery included), s.
    pub cluster_s: f64,
    /// Instance-steps integrated by the engine.
    pub instance_steps: u64,
    /// The engine's description.
    pub engine: String,
    /// The basin metrics, when asked for (see [`super::basin_metrics`]).
    pub metrics: Option<BasinMetrics>,
}

impl BasinResult {
    /// Share of the grid of attractor `k`.
    pub fn share(&self, k: usize) -> f64 {
        self.clustering.attractors[k].count as f64 / self.records.len().max(1) as f64
    }
}

/// Runs the basin job (built by [`BasinGrid::job`], probes included) on `engine` in one batch and
/// clusters the records of cells and probes together; every periodic attractor gets its cycle
/// recovered (for `attractors.json`).
pub fn compute(
    engine: &dyn Engine,
    job: &Job,
    plan: &Plan,
    grid: BasinGrid,
    tol: IdentityTolerance,
    progress: &dyn Progress,
) -> Result<BasinResult> {
    let expected = grid.cells() + grid.probes.len();
    if job.instances.len() != expected {
        bail!(
            "the basin job has {} instances: expected {expected} ({} cells and {} probes)",
            job.instances.len(),
            grid.cells(),
            grid.probes.len()
        );
    }
    let started = Instant::now();
    let records = run_job(engine, job, plan, progress)?;
    let engine_s = started.elapsed().as_secs_f64();
    Ok(assemble(
        job,
        plan,
        records,
        grid,
        tol,
        (engine_s, engine.describe()),
    ))
}

/// The basin picture of `records` (one per instance of `job`: cells, then probes), computed in
/// `engine_s` seconds by `engine` (as [`compute`] does after running the job; a merge of shards
/// gets the records from their tiles).
pub fn assemble(
    job: &Job,
    plan: &Plan,
    records: Vec<Record>,
    grid: BasinGrid,
    tol: IdentityTolerance,
    (engine_s, engine): (f64, String),
) -> BasinResult {
    let started = Instant::now();
    let mut clustering = cluster(&records, &tol, Cycles::All, &|i| {
        record_cycle(job, plan, &records, i)
    });
    let steps = instance_steps(job, plan, &records);
    let cells = grid.cells();
    let mut records = records;
    let probe_records = records.split_off(cells);
    let probe_attractor = clustering
        .index
        .split_off(cells)
        .into_iter()
        .map(|k| k as usize)
        .collect();
    for a in clustering.attractors.iter_mut() {
        a.count = 0;
    }
    for &k in &clustering.index {
        clustering.attractors[k as usize].count += 1;
    }
    BasinResult {
        grid,
        instance_steps: steps,
        records,
        clustering,
        probe_records,
        probe_attractor,
        tol,
        engine_s,
        cluster_s: started.elapsed().as_secs_f64(),
        engine,
        metrics: None,
    }
}

/// Twelve distinct colours (Tableau 10 with black and gold); diverged is grey, not one of them.
const ATTRACTOR_COLORS: [Rgb; 12] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [188, 189, 34],
    [23, 190, 207],
    [0, 0, 0],
    [255, 215, 0],
    [0, 0, 128],
];

/// The colour of attractor `k` (in the stable order): the twelve fixed colours, then hues spaced
/// by the golden angle; diverged attractors are grey (150, 150, 150).
pub fn attractor_color(k: usize, a: &Attractor) -> Rgb {
    if a.kind == AttractorKind::Diverged {
        return DIVERGED;
    }
    if let Some(&c) = ATTRACTOR_COLORS.get(k) {
        return c;
    }
    let h = (k as f64 * 0.618_033_988_749_895).fract() * 6.0;
    let x = 1.0 - (h % 2.0 - 1.0).abs();
    let (r, g, b) = match h as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    [r, g, b].map(|v: f64| (40.0 + 180.0 * v).round() as u8)
}

/// The legend text of an attractor: kind, mean θ and share.
pub fn legend_text(a: &Attractor, share: f64) -> String {
    let kind = match a.kind {
        AttractorKind::Periodic { period } => format!("P{period}"),
        AttractorKind::Chaotic { .. } => "chaos".into(),
        AttractorKind::Diverged => return format!("diverged {:.1}%", 100.0 * share),
    };
    format!("{kind} mean {:+.3} {:.1}%", a.mean_theta, 100.0 * share)
}

/// Most legend entries drawn (the rest are summed up in one line).
const LEGEND_ENTRIES: usize = 18;

/// Writes every output of a basin picture into `dir` (the images only when `images`);
/// `settings` (an object) goes into `meta.json`.
pub fn write_outputs(
    dir: &Path,
    job: &Job,
    plan: &Plan,
    res: &BasinResult,
    images: bool,
    settings: Value,
) -> Result<()> {
    let shape = res.grid.shape();
    let index: Vec<i32> = res.clustering.index.iter().map(|&k| k as i32).collect();
    npy::write(&dir.join("attractor.npy"), &index, &shape)?;
    npy::write(
        &dir.join("label.npy"),
        &res.records.iter().map(|r| r.label).collect::<Vec<_>>(),
        &shape,
    )?;
    npy::write(
        &dir.join("mean_theta.npy"),
        &res.records.iter().map(|r| r.mean_theta).collect::<Vec<_>>(),
        &shape,
    )?;
    npy::write(
        &dir.join("amplitude.npy"),
        &res.records.iter().map(|r| r.amplitude).collect::<Vec<_>>(),
        &shape,
    )?;

    let attractors = &res.clustering.attractors;
    let colors: Vec<Rgb> = attractors
        .iter()
        .enumerate()
        .map(|(k, a)| attractor_color(k, a))
        .collect();
    let g = &res.grid;
    if images {
        write_images(dir, job, res, &colors)?;
    }

    let list: Vec<Value> = attractors
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let rep = &job.instances[a.representative];
            json!({
                "index": k,
                "name": a.kind.name(),
                "attractor": a.kind,
                "label": a.kind.label(),
                "period": match a.kind { AttractorKind::Periodic { period } => json!(period), _ => Value::Null },
                "poincare_points": a.cycle,
                "mean_theta_rad": finite(a.mean_theta),
                "amplitude_rad": finite(a.amplitude),
                "cells": a.count,
                "share": res.share(k),
                "color": colors[k],
                "representative_ic": rep.ic,
            })
        })
        .collect();
    let probes: Vec<Value> = g
        .probes
        .iter()
        .zip(&res.probe_records)
        .zip(&res.probe_attractor)
        .map(|((ic, r), &k)| {
            json!({
                "ic": ic,
                "attractor": k,
                "label": r.label,
                "mean_theta_rad": finite(r.mean_theta),
                "cell_attractor": res.grid.cell(ic[0], ic[1]).map(|c| res.clustering.index[c]),
            })
        })
        .collect();
    let text = serde_json::to_string_pretty(&json!({
        "note": "poincare_points: the stroboscopic cycle (theta rad, omega rad/s) at t = nT, recovered by re-integrating p periods in f64 from the representative cell's final state, starting at its smallest-theta point; probes: each probe IC, the attractor its own trajectory reached, and the attractor of the grid cell containing it (null outside the grid)",
        "identity_tolerance": res.tol,
        "attractors": list,
        "probes": probes,
        "metrics": res.metrics.as_ref().map(metrics_json),
    }))? + "\n";
    io::atomic::write_atomic(&dir.join("attractors.json"), text.as_bytes())?;

    io::sidecar::write(
        &dir.join("meta.json"),
        &job.params,
        json!({
            "command": "basins",
            "settings": settings,
            "plan": plan,
            "identity_tolerance": res.tol,
            "axes": {
                "shape": shape,
                "rows": {"name": "omega0", "unit": "rad/s", "min": g.omega.min, "max": g.omega.max, "n": g.omega.n},
                "cols": {"name": "theta0", "unit": "rad", "min": g.theta.min, "max": g.theta.max, "n": g.theta.n},
                "convention": "initial conditions at cell centres MIN + (i + 1/2)(MAX - MIN)/N; row 0 = lowest omega0; basins.png has the lowest omega0 at the bottom",
            },
            "arrays": {
                "attractor.npy": "int32 attractor index per cell (see attractors.json)",
                "label.npy": "int8 label per cell: 1..10 period, 0 chaotic, -1 diverged",
                "mean_theta.npy": "float64 mean theta over the sampled window, rad",
                "amplitude.npy": "float64 (max - min)/2 of theta over the sampled window, rad",
            },
            "results": {
                "attractors": attractors.len(),
                "shares": attractors.iter().enumerate().map(|(k, a)| json!({"name": a.kind.name(), "mean_theta_rad": finite(a.mean_theta), "share": res.share(k)})).collect::<Vec<_>>(),
                "engine": res.engine,
                "engine_wall_time_s": res.engine_s,
                "cluster_wall_time_s": res.cluster_s,
                "instance_steps": res.instance_steps,
                "instance_steps_per_s": res.instance_steps as f64 / res.engine_s.max(1e-9),
            },
        }),
    )
}

/// `basins.png` (one pixel per cell) and `basins_figure.png` (axes and legend).
fn write_images(dir: &Path, job: &Job, res: &BasinResult, colors: &[Rgb]) -> Result<()> {
    let [rows, cols] = res.grid.shape();
    let attractors = &res.clustering.attractors;
    let grid = ColorGrid::from_values(rows, cols, &res.clustering.index, |k| colors[k as usize]);
    write_raw(&dir.join("basins.png"), &grid)?;
    let mut legend: Vec<(Rgb, String)> = attractors
        .iter()
        .enumerate()
        .take(LEGEND_ENTRIES)
        .map(|(k, a)| (colors[k], legend_text(a, res.share(k))))
        .collect();
    if attractors.len() > LEGEND_ENTRIES {
        let rest: f64 = (LEGEND_ENTRIES..attractors.len())
            .map(|k| res.share(k))
            .sum();
        legend.push((
            [255, 255, 255],
            format!(
                "{} more {:.1}%",
                attractors.len() - LEGEND_ENTRIES,
                100.0 * rest
            ),
        ));
    }
    let g = &res.grid;
    let fig = MapFigure {
        title: format!(
            "Basins: {} {}, f = {} Hz, I_m = {} A ({} attractors)",
            job.model.name(),
            job.current.name(),
            g.f,
            g.im,
            attractors.len()
        ),
        x_label: "θ0 (rad)".into(),
        y_label: "ω0 (rad/s)".into(),
        x_range: (g.theta.min, g.theta.max),
        y_range: (g.omega.min, g.omega.max),
        key: Key::Legend(legend),
    };
    write_figure(&dir.join("basins_figure.png"), &fig, &grid)?;
    Ok(())
}

/// The metrics in `attractors.json`, NaN as null.
fn metrics_json(m: &BasinMetrics) -> Value {
    let u = &m.uncertainty;
    json!({
        "note": "S_b, S_bb: Daza et al. 2016 (natural log, boxes of box_side x box_side cells); S_bb > ln 2 is sufficient for a fractal boundary and impossible with two attractors (a box's entropy is at most ln of the attractors in it). alpha: f(eps) ~ eps^alpha (Grebogi et al. 1983), eps in grid cells, f among boundary cells whose centre and the point moved by eps in a random direction reach different attractors; alpha near 0: intermingled basins, 1: smooth boundary. Wada: merging method (Daza et al. 2018), 3 or more attractors only",
        "box_side": m.entropy.box_side,
        "boxes": m.entropy.boxes,
        "boundary_boxes": m.entropy.boundary_boxes,
        "basin_entropy": m.entropy.s_b,
        "boundary_basin_entropy": m.entropy.s_bb,
        "ln2": std::f64::consts::LN_2,
        "fractal_by_ln2_criterion": m.entropy.fractal_by_ln2,
        "uncertainty": {
            "epsilon_cells": u.epsilon_cells,
            "uncertain_fraction": u.uncertain_fraction,
            "samples_per_epsilon": u.samples,
            "boundary_share": u.boundary_share,
            "alpha": finite(u.alpha),
            "alpha_standard_error": finite(u.alpha_error),
            "fitted_points": u.fitted_points,
        },
        "wada": m.wada,
        "instances": m.instances,
        "wall_time_s": m.wall_s,
    })
}

/// A JSON number, or null when not finite.
fn finite(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// What `magpend basins` computes (serialised, with the plan and the engine's identity, as the
/// settings of its folder).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BasinSpec {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape (sine or square: basins need a forcing period).
    pub current: CurrentKind,
    /// Duty of the square current (0.5 for the others).
    pub duty: f64,
    /// The grid of initial conditions and the probes, at (f, I_m).
    #[serde(flatten)]
    pub grid: BasinGrid,
    /// Attractor identity tolerances.
    pub tol: IdentityTolerance,
    /// The basin metrics to compute (`None`: none).
    pub metrics: Option<MetricsSpec>,
    /// Whether to write the images (`basins --metrics-only` does not): not part of the run's
    /// identity.
    #[serde(skip)]
    pub images: bool,
    /// The engine asked for, recorded in `meta.json` beside the engine that computed (`None`:
    /// not recorded).
    #[serde(skip)]
    pub engine_choice: Option<EngineChoice>,
    /// Compute only this shard of the grid's tiles into a run directory, checkpointed tile by
    /// tile (`None`: the whole picture); [`crate::products::merge::run`] assembles the shards.
    #[serde(skip)]
    pub shard: Option<Shard>,
    /// Cells per tile of a shard (`None`: the engine's preference); only with `shard`.
    #[serde(skip)]
    pub tile: Option<usize>,
}

/// Why a basin picture cannot be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "a {theta}x{omega} grid has too many cells: expected at most {} in all",
    u32::MAX
)]
pub struct TooManyCells {
    /// Cells along θ0.
    pub theta: usize,
    /// Cells along ω0.
    pub omega: usize,
}

impl BasinSpec {
    /// Instances in all: the grid's cells, the probes and the metrics' ε-runs (the length of a
    /// progress bar, and what the cost is counted for).
    pub fn instances(&self) -> u64 {
        let cells = self.grid.theta.n.saturating_mul(self.grid.omega.n);
        let alpha_runs = self.metrics.as_ref().map_or(0, |m| {
            (m.samples_for(cells) as u64).saturating_mul(m.epsilons.len() as u64)
        });
        (cells as u64)
            .saturating_add(self.grid.probes.len() as u64)
            .saturating_add(alpha_runs)
    }

    /// Instances of the run: [`Self::instances`], or the cells of the shard (the length of a
    /// progress bar).
    pub fn progress(&self, engine: &dyn Engine) -> u64 {
        match self.shard {
            Some(shard) => super::basin_shards::shard_cells(self, engine, shard),
            None => self.instances(),
        }
    }

    /// `basins --estimate`: what this picture (and its shard) would cost under `plan` on
    /// `engine` (see [`super::basin_estimate`]), checked against `max_steps`; computes a sample,
    /// writes nothing.
    pub fn estimate(
        &self,
        plan: &Plan,
        engine: &dyn Engine,
        max_steps: u64,
        observer: &dyn Observer,
    ) -> Result<Estimate, ProductError> {
        let default_choice = EngineChoice {
            backend: Backend::Cpu,
            precision: Precision::F64,
            threads: None,
            adapter: None,
        };
        let opts = basin_estimate::EstimateRun {
            tile: self.tile,
            shard: self.shard,
            choice: self.engine_choice.as_ref().unwrap_or(&default_choice),
            max_steps,
        };
        basin_estimate::estimate(self, plan, engine, &opts, observer)
    }

    /// The grid's job (probes included).
    pub fn job(&self) -> Job {
        self.grid
            .job(self.params.clone(), self.model, self.current, self.duty)
    }
}

/// What [`run`] produced.
#[derive(Debug)]
pub enum BasinReport {
    /// The whole picture is written.
    Picture(Box<BasinResult>),
    /// A shard's tiles are in the folder (assemble the shards with
    /// [`crate::products::merge::run`]).
    Shard(RunReport),
}

/// `magpend basins`: checks `spec` (current, duty, grid, shard and tile) and `plan`, checks the
/// cost of every cell, probe and metrics run (of a shard: its cells) against `dest.max_steps` and
/// the memory, claims `dest.dir` for `basins`, computes the basins on `engine` (progress to
/// `observer`) and writes their outputs; with `spec.shard`, computes only that shard's tiles into
/// a run directory (see [`super::basin_shards`]), stopping between tiles when the observer asks.
pub fn run(
    spec: &BasinSpec,
    plan: &Plan,
    engine: &dyn Engine,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<BasinReport, ProductError> {
    check(spec)?;
    driver::check_plan(plan)?;
    if let Some(shard) = spec.shard {
        return super::basin_shards::run_shard(spec, plan, engine, shard, dest, observer)
            .map(BasinReport::Shard);
    }
    if let Some(tile) = spec.tile {
        return Err(ProductError::invalid(format!(
            "--tile {tile} cuts the shards of a picture into tiles: expected --shard with it"
        )));
    }
    let g = &spec.grid;
    let total = spec.instances();
    driver::check_cost(plan, &[(g.f, total)], engine, total, dest.max_steps)?;
    let mut identity = driver::settings_of(spec);
    identity["plan"] = json!(plan);
    identity["engine"] = engine.identity();
    let out = driver::claim(dest, "basins", &identity)?;
    let job = spec.job();
    let res = compute(engine, &job, plan, g.clone(), spec.tol, observer)?;
    let res = finish(dest.dir, engine, spec, plan, &job, res, json!({}), observer)?;
    out.finish()?;
    Ok(BasinReport::Picture(Box::new(res)))
}

/// Refuses a basin spec that cannot be computed: a current without a forcing period, a duty
/// with another current than square, a grid of more cells than records can index.
pub fn check(spec: &BasinSpec) -> Result<(), ProductError> {
    if spec.current == CurrentKind::Dc {
        return Err(ProductError::invalid(format!(
            "--{}",
            super::NoForcingPeriod {
                purpose: "for basins",
            }
        )));
    }
    driver::check_duty(spec.current, spec.duty)?;
    let g = &spec.grid;
    if (g.theta.n as u64).saturating_mul(g.omega.n as u64) > u32::MAX as u64 {
        return Err(ProductError::invalid(
            TooManyCells {
                theta: g.theta.n,
                omega: g.omega.n,
            }
            .to_string(),
        ));
    }
    Ok(())
}

/// What [`run`] does once the picture is clustered: the metrics (on `engine`), then every
/// output into `dir`, with `settings` (an object) beside the grid's in `meta.json`.
#[allow(clippy::too_many_arguments)]
pub fn finish(
    dir: &Path,
    engine: &dyn Engine,
    spec: &BasinSpec,
    plan: &Plan,
    job: &Job,
    mut res: BasinResult,
    settings: Value,
    observer: &dyn Observer,
) -> Result<BasinResult> {
    let g = &spec.grid;
    if let Some(m) = &spec.metrics {
        res.metrics = Some(basin_metrics::compute(
            engine, job, plan, &res, m, observer,
        )?);
    }
    let mut all = json!({
        "model": job.model,
        "current": job.current,
        "duty": job.duty,
        "f_Hz": g.f,
        "im_A": g.im,
        "theta0_rad": g.theta,
        "omega0_rad_per_s": g.omega,
        "probes": g.probes,
        "engine": res.engine,
    });
    if let Some(choice) = &spec.engine_choice {
        crate::io::sidecar::extend(&mut all, &json!(choice));
    }
    crate::io::sidecar::extend(&mut all, &settings);
    if let Some(m) = &spec.metrics {
        all["metrics"] = json!(m);
    }
    write_outputs(dir, job, plan, &res, spec.images, all)?;
    Ok(res)
}
