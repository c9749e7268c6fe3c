//! `magpend map` as one call: [`MapRun`] (the map and the modes of the run: ensemble, several
//! initial conditions per cell, Floquet refinement, curves drawn over it, shard and tiles) and
//! [`run`] (checks, memory and cost, folder claim, the tiled or in-memory computation, outputs).

use super::EstimateRun;
use super::{check_memory, run_in_dir, shard_cells, DirOutcome, DirRun, FloquetSummary};
use super::{Ensemble, MapSummary, RunReport, SpecError, DEFAULT_MIN_CONFIDENCE, DEFAULT_PERTURB};
use super::{MapError, MapSpec};
use crate::engine::cpu::Precision;
use crate::engine::select::{Backend, EngineChoice};
use crate::engine::Engine;
use crate::job::{Plan, Shard};
use crate::observe::Observer;
use crate::orbit::NewtonSettings;
use crate::products::driver::{self, Dest, ProductError};
use crate::products::estimate::Estimate;
use crate::products::multistability;
use crate::products::overlay::{self, MapOverlay};
use serde::Serialize;
use serde_json::{json, Value};
use std::path::PathBuf;

/// What `magpend map` computes: the map and the modes of its run. Serialised with the plan and
/// the engine's identity, it is the settings of an in-memory (`ics > 1`) map's folder; a tiled
/// map's identity is its run manifest ([`super::manifest`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapRun {
    /// Physics, axes and initial condition (its ensemble is the one of `ensemble` and
    /// `perturb` when `ensemble` is given).
    pub map: MapSpec,
    /// K runs per cell around the initial condition on a circle of radius `perturb`
    /// ([`Ensemble::circle`]), through the usual tiles (`None`: the map's own ensemble, usually
    /// none).
    pub ensemble: Option<usize>,
    /// Radius of the ensemble's offsets, rad (θ0) and rad/s (ω0).
    pub perturb: f64,
    /// Ensemble maps: cells whose confidence is below this are marked uncertain.
    pub min_confidence: f64,
    /// Initial conditions per cell: K > 1 is a multistability map, computed in memory (no
    /// tiles, resume or shard; see [`multistability`]).
    pub ics: usize,
    /// Refine every periodic cell by Newton–shooting and write its Floquet multipliers (a whole
    /// single-IC map only).
    pub floquet: bool,
    /// A curves.json of `magpend curves` to draw over the figures (a whole single-IC map only).
    pub overlay: Option<PathBuf>,
    /// The part of the map this run computes.
    pub shard: Shard,
    /// Cells per tile (`None`: the engine's preference).
    pub tile: Option<usize>,
    /// The engine asked for, recorded in `meta.json` beside the engine that computed (`None`:
    /// not recorded).
    #[serde(skip)]
    pub engine_choice: Option<EngineChoice>,
}

/// What [`run`] produced.
#[derive(Clone, Debug)]
pub enum MapReport {
    /// A shard's tiles are in the folder (assemble the shards with [`super::merge`]).
    Shard(RunReport),
    /// The whole map is written, with what the modes added.
    Map {
        /// The tiles computed and resumed.
        run: RunReport,
        /// The map's summary (shape, label counts, rate, ensemble).
        summary: MapSummary,
        /// The Floquet refinement (`floquet`).
        floquet: Option<FloquetSummary>,
        /// The curves drawn over the figures (`overlay`).
        overlay: Option<MapOverlay>,
    },
    /// A multistability map (`ics > 1`): the first initial condition's map and the attractor
    /// counts are written.
    Multistability(MapSummary),
}

impl MapRun {
    /// The run of `map` with the defaults of `magpend map`: one initial condition per cell, no
    /// ensemble, Floquet or overlay, the whole map in the engine's tiles.
    pub fn new(map: MapSpec) -> Self {
        MapRun {
            map,
            ensemble: None,
            perturb: DEFAULT_PERTURB,
            min_confidence: DEFAULT_MIN_CONFIDENCE,
            ics: 1,
            floquet: false,
            overlay: None,
            shard: Shard::ALL,
            tile: None,
            engine_choice: None,
        }
    }

    /// The map to compute (with its ensemble), checked: a map ([`MapSpec::check`]), the
    /// ensemble's radius and confidence threshold, a duty only with the square current.
    pub fn spec(&self) -> Result<MapSpec, ProductError> {
        let mut spec = self.map.clone();
        if let Some(k) = self.ensemble {
            spec.ensemble = Ensemble::circle(k, self.perturb);
        }
        spec.check()?;
        if !(self.perturb.is_finite() && self.perturb >= 0.0) {
            return Err(ProductError::invalid(format!(
                "--perturb {} is invalid: expected a size >= 0 (rad, rad/s)",
                self.perturb
            )));
        }
        if !(0.0..=1.0).contains(&self.min_confidence) {
            return Err(ProductError::invalid(format!(
                "--min-confidence {} is out of range: expected a share in [0, 1]",
                self.min_confidence
            )));
        }
        if self.ensemble.is_none()
            && (self.perturb != DEFAULT_PERTURB || self.min_confidence != DEFAULT_MIN_CONFIDENCE)
        {
            return Err(ProductError::invalid(
                "--perturb and --min-confidence set an ensemble map's offsets and threshold: expected --ensemble K with them",
            ));
        }
        driver::check_duty(spec.current, spec.duty)?;
        Ok(spec)
    }

    /// Refuses the modes that do not combine: several initial conditions per cell with an
    /// ensemble, tiles, resume or a shard; Floquet or curves with a part of the map or several
    /// initial conditions (Floquet: nor with an ensemble).
    fn check_modes(&self, resume: bool) -> Result<(), ProductError> {
        Shard::parse(&format!("{}/{}", self.shard.index, self.shard.count))
            .map_err(|e| ProductError::invalid(format!("--shard: {e}")))?;
        if self.tile == Some(0) {
            return Err(ProductError::invalid(
                "--tile 0: expected at least 1 cell per tile",
            ));
        }
        if self.ics == 0 {
            return Err(ProductError::invalid(
                "--ics 0: expected at least 1 initial condition per cell",
            ));
        }
        if self.ics > 1 && self.ensemble.is_some() {
            return Err(ProductError::invalid(
                "--ics and --ensemble are two kinds of multi-IC map: expected one of them",
            ));
        }
        if self.ics > 1 && (self.shard != Shard::ALL || resume || self.tile.is_some()) {
            return Err(ProductError::invalid(format!(
                "--ics {} maps are computed in memory: expected no --shard, --resume or --tile with them",
                self.ics
            )));
        }
        let ensemble = self.ensemble.is_some() || !self.map.ensemble.is_ordinary();
        if self.floquet && (self.ics > 1 || ensemble || self.shard != Shard::ALL) {
            return Err(ProductError::invalid("--floquet refines the cells of a whole single-IC map: expected --ics 1 and no --ensemble or --shard with it"));
        }
        if self.overlay.is_some() && (self.ics > 1 || self.shard != Shard::ALL) {
            return Err(ProductError::invalid("--overlay draws over the figures of a whole single-IC map: expected --ics 1 and no --shard with it"));
        }
        Ok(())
    }

    /// Instances the run computes (a shard's share of the map, K per cell): the length of a
    /// progress bar, and its unit (`cells`, or `instances` when a cell has several).
    pub fn progress(&self, engine: &dyn Engine) -> Result<(u64, &'static str), ProductError> {
        let spec = self.spec()?;
        self.check_modes(false)?;
        if self.ics > 1 {
            return Ok(((spec.cells() * self.ics) as u64, "instances"));
        }
        let k = spec.members() as u64;
        let cells = shard_cells(&spec, engine, self.tile, self.shard);
        Ok((cells * k, if k > 1 { "instances" } else { "cells" }))
    }

    /// `map --estimate`: what this run would cost under `plan` on `engine` (see
    /// [`super::estimate`]), checked against `max_steps`; computes a sample, writes nothing.
    pub fn estimate(
        &self,
        plan: &Plan,
        engine: &dyn Engine,
        max_steps: u64,
        observer: &dyn Observer,
    ) -> Result<Estimate, ProductError> {
        let spec = self.spec()?;
        let default_choice = EngineChoice {
            backend: Backend::Cpu,
            precision: Precision::F64,
            threads: None,
            adapter: None,
        };
        let opts = EstimateRun {
            tile: self.tile,
            shard: self.shard,
            choice: self.engine_choice.as_ref().unwrap_or(&default_choice),
            max_steps,
            ics: self.ics,
            floquet: self.floquet,
        };
        super::estimate(&spec, plan, engine, &opts, observer)
    }

    /// How the tiled driver runs this map into `dest`.
    fn dir_run<'a>(&self, dest: &Dest<'a>) -> DirRun<'a> {
        DirRun {
            dir: dest.dir,
            tile: self.tile,
            shard: self.shard,
            resume: dest.resume,
            settings: self.engine_settings(),
            min_confidence: self.min_confidence,
            floquet: self.floquet.then(NewtonSettings::default),
        }
    }

    /// The engine asked for, as `meta.json` records it beside the map's settings.
    fn engine_settings(&self) -> Value {
        self.engine_choice
            .as_ref()
            .map_or_else(|| json!({}), |c| json!(c))
    }
}

impl From<SpecError> for ProductError {
    fn from(e: SpecError) -> Self {
        ProductError::Invalid(match e {
            SpecError::FrequencyNotPositive { min } => {
                format!("--f minimum {min} is invalid: expected frequencies > 0 Hz")
            }
            SpecError::NoForcingPeriod => {
                "--current dc has no forcing period to map: expected sine or square".into()
            }
            other => other.to_string(),
        })
    }
}

impl From<MapError> for ProductError {
    fn from(e: MapError) -> Self {
        match e {
            MapError::Spec(s) => s.into(),
            MapError::TooLarge { .. } => {
                ProductError::Invalid(format!("{e}: reduce N in --f or --im"))
            }
            MapError::NotSameJob { .. }
            | MapError::OtherSharding { .. }
            | MapError::NotAMap { .. }
            | MapError::MissingTiles { .. } => ProductError::Invalid(e.to_string()),
            // The run directory's refusals and an interruption keep their type (the CLI adds
            // what to type); an engine or file failure is a failure.
            other => ProductError::Failed(other.into()),
        }
    }
}

/// `magpend map`: checks `spec` (the map, its modes and how they combine) and `plan`, checks the
/// memory and the cost of every instance to its last period against `dest.max_steps`, claims
/// `dest.dir` for `map` (`map --ics` for a multistability map) and computes:
///
/// - `ics == 1`: tile by tile into the folder's run directory, resuming the tiles it holds
///   (`dest.resume`: only continue a run already there), asking `observer` for a stop between
///   tiles; the whole map then has its outputs written, refined by Newton–shooting (`floquet`)
///   and drawn over with curves (`overlay`); a shard leaves its tiles for [`super::merge`];
/// - `ics > 1`: every cell from K initial conditions in one in-memory job
///   ([`multistability::run_map`]).
pub fn run(
    spec: &MapRun,
    plan: &Plan,
    engine: &dyn Engine,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<MapReport, ProductError> {
    let map = spec.spec()?;
    driver::check_plan(plan)?;
    spec.check_modes(dest.resume)?;
    // Read before the map is computed, so that a bad file fails at once.
    let curves = match &spec.overlay {
        Some(path) => Some((
            path,
            overlay::read_curves(path).map_err(driver::invalid_input)?,
        )),
        None => None,
    };
    check_memory(&map, spec.ics * map.members())?;
    // A shard computes about 1/n of the cells.
    let shards = spec.shard.count as u64;
    let members = (spec.ics as u64).saturating_mul(map.members() as u64);
    let per_f = (map.im.n as u64).saturating_mul(members).div_ceil(shards);
    let groups: Vec<(f64, u64)> = map.f.centres().into_iter().map(|f| (f, per_f)).collect();
    let kept = (map.cells() as u64).saturating_mul(members);
    driver::check_cost(plan, &groups, engine, kept, dest.max_steps)?;
    if spec.ics > 1 {
        let mut identity = driver::settings_of(spec);
        identity["plan"] = json!(plan);
        identity["engine"] = engine.identity();
        let out = driver::claim(dest, "map --ics", &identity)?;
        let (summary, _) = multistability::run_map(
            dest.dir,
            &map,
            plan,
            engine,
            spec.ics,
            spec.engine_settings(),
            observer,
        )?;
        out.finish()?;
        return Ok(MapReport::Multistability(summary));
    }
    // A tiled map's identity is its manifest (a resumed run compares it).
    let out = driver::claim(dest, "map", &Value::Null)?;
    let outcome = run_in_dir(&map, plan, engine, &spec.dir_run(dest), observer)?;
    let report = match outcome {
        DirOutcome::Shard(run) => MapReport::Shard(run),
        DirOutcome::Map(run, summary, floquet) => {
            let overlay = match &curves {
                Some((path, list)) => Some(overlay::draw_in_place(dest.dir, path, list)?),
                None => None,
            };
            MapReport::Map {
                run,
                summary,
                floquet,
                overlay,
            }
        }
    };
    out.finish()?;
    Ok(report)
}
