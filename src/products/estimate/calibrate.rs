//! A backend's speed on this machine, measured by short runs of the job's own instances (see
//! [`super`]).

use crate::engine::cpu::Precision;
use crate::engine::select::{self, Backend, EngineChoice};
use crate::engine::{instance_steps, Engine};
use crate::job::{Job, Plan, Transient};
use crate::observe::{Counter, Event, Observer};
use serde::Serialize;
use std::time::Instant;

/// A calibration run lasts at least this long (s), so that its rate is measured, not its start.
pub const CALIBRATION_S: f64 = 0.5;
/// Most periods a calibration run integrates.
const CALIBRATION_MAX_PERIODS: u32 = 1 << 16;

/// A backend's measured speed on this machine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rate {
    /// The engine measured.
    pub engine: String,
    /// Instances of the calibration run (one tile of the engine).
    pub instances: usize,
    /// Periods each integrated (fixed transient).
    pub periods: u32,
    /// Their forcing frequency, Hz.
    pub f: f64,
    /// Instance-steps integrated.
    pub steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
}

impl Rate {
    /// Instance-steps per second.
    pub fn per_s(&self) -> f64 {
        self.steps as f64 / self.wall_s.max(1e-9)
    }

    /// Seconds for `steps` instance-steps at this rate.
    pub fn seconds(&self, steps: u64) -> f64 {
        steps as f64 / self.per_s()
    }
}

/// Instances of the first calibration run (at most the engine's tile).
const CALIBRATION_FIRST: usize = 1024;

/// Measures `engine` on `batch(m)` (m instances of the job at one frequency) under `plan` with a
/// fixed transient: a warm-up instance first (a GPU compiles its pipelines), then runs that grow
/// until one lasts `CALIBRATION_S` (0.5 s): first in instances, up to the engine's tile (a GPU is only
/// busy with many), then in periods.
pub fn calibrate(
    engine: &dyn Engine,
    batch: &dyn Fn(usize) -> Job,
    plan: &Plan,
) -> anyhow::Result<Rate> {
    let fixed = |periods: u32| Plan {
        transient: Transient::Fixed {
            periods: periods - 2,
        },
        samples: 2,
        ..*plan
    };
    let quiet = Counter::default();
    let tile = engine.tile_size().max(1);
    let mut m = tile.min(CALIBRATION_FIRST);
    let mut job = batch(m);
    engine.run(&job, &fixed(2), 0..1, &quiet)?;
    let mut periods = 2u32;
    loop {
        let p = fixed(periods);
        let started = Instant::now();
        let records = engine.run(&job, &p, 0..job.instances.len(), &quiet)?;
        let wall_s = started.elapsed().as_secs_f64();
        if wall_s >= CALIBRATION_S || (m == tile && periods >= CALIBRATION_MAX_PERIODS) {
            return Ok(Rate {
                engine: engine.describe(),
                instances: job.instances.len(),
                periods,
                f: job.instances[0].f,
                steps: instance_steps(&job, &p, &records),
                wall_s,
            });
        }
        let grow = (1.3 * CALIBRATION_S / wall_s.max(1e-4)).clamp(2.0, 64.0);
        if m < tile {
            m = ((m as f64 * grow).ceil() as usize).min(tile);
            job = batch(m);
        } else {
            periods = ((periods as f64 * grow).ceil() as u32).min(CALIBRATION_MAX_PERIODS);
        }
    }
}

/// A backend of this machine and its calibration (or why it could not be opened or measured).
#[derive(Clone, Debug, Serialize)]
pub struct BackendTime {
    /// `cpu f64`, `cpu f32` or `gpu`.
    pub backend: String,
    /// Whether the job is to run on it (the engine of the command).
    pub selected: bool,
    /// The measurement, or the reason there is none.
    pub rate: Result<Rate, String>,
}

/// Calibrates every backend of this machine on `batch` under `plan`: the CPU engine in f64 and
/// f32 (with `choice`'s threads) and the GPU engine (with `choice`'s adapter, software ones too),
/// reusing `selected` (the command's engine) for the backend it is. Each stage is told to
/// `observer` as a note.
pub fn calibrate_backends(
    selected: &dyn Engine,
    choice: &EngineChoice,
    batch: &dyn Fn(usize) -> Job,
    plan: &Plan,
    observer: &dyn Observer,
) -> Vec<BackendTime> {
    let candidates = [
        ("cpu f64", Backend::Cpu, Precision::F64),
        ("cpu f32", Backend::Cpu, Precision::F32),
        ("gpu", Backend::Gpu, Precision::F32),
    ];
    let quiet = Counter::default();
    candidates
        .iter()
        .map(|&(name, backend, precision)| {
            let choice = EngineChoice {
                backend,
                precision,
                threads: choice.threads,
                adapter: choice.adapter.clone(),
            };
            let is_selected = identity_of(&choice) == selected.identity();
            observer.event(&Event::Note {
                text: &format!("estimate: calibrating {name}"),
            });
            let rate = if is_selected {
                calibrate(selected, batch, plan)
            } else {
                select::build(&choice, &quiet).and_then(|e| calibrate(e.as_ref(), batch, plan))
            };
            BackendTime {
                backend: name.to_string(),
                selected: is_selected,
                rate: rate.map_err(|e| crate::io::text::truncate(&format!("{e:#}"), 160)),
            }
        })
        .collect()
}

/// The identity the engine of `choice` (cpu or gpu) records in manifests.
fn identity_of(choice: &EngineChoice) -> serde_json::Value {
    match choice.backend {
        Backend::Cpu => serde_json::json!({"backend": "cpu", "precision": choice.precision}),
        _ => serde_json::json!({"backend": "gpu", "precision": "f32"}),
    }
}
