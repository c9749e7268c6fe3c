//! The synthetic records of the fit's tests and benchmark, made by `experiment::synth` (adaptive
//! Dormand–Prince on the model's vector field, not the engine's RK4) and quantised to 0.36°:
//! a free decay from 0.9 rad, a sine-driven record (3.2 Hz, 0.5 A: chaotic) and a square-driven
//! one (1.3 Hz, 0.3 A, uneven samples). Shared by `tests/fit.rs` and `examples/fit_benchmark.rs`.
#![allow(dead_code)]

use magpend::experiment::fit::{FitRecord, PAPER_QUANTUM};
use magpend::experiment::synth::{synthesize, SynthSpec};
use magpend::experiment::{Drive, DriveKind, Entry, RecordKind};
use magpend::model::{Params, TorqueModel};

/// One record to make: name, drive, state at `start − transient`, first sample time, transient.
pub struct Recipe {
    /// Its name.
    pub name: &'static str,
    /// The drive.
    pub drive: Drive,
    /// The state at `start − transient`.
    pub ic: [f64; 2],
    /// The first sample's time on the drive's clock, s.
    pub start: f64,
    /// Simulated time before it, s.
    pub transient: f64,
    /// Sample interval jitter (fraction).
    pub jitter: f64,
}

/// The three recipes: decay from 0.9 rad (off), sine 3.2 Hz 0.5 A, square 1.3 Hz 0.3 A.
pub fn recipes() -> Vec<Recipe> {
    let drive = |kind, f, im| Drive {
        kind,
        f,
        im,
        duty: 0.5,
    };
    vec![
        Recipe {
            name: "decay",
            drive: drive(DriveKind::Off, None, 0.0),
            ic: [0.9, 0.0],
            start: 0.0,
            transient: 0.0,
            jitter: 0.0,
        },
        Recipe {
            name: "sine",
            drive: drive(DriveKind::Sine, Some(3.2), 0.5),
            ic: [0.3, -0.5],
            start: 1.0007,
            transient: 1.0007,
            jitter: 0.0,
        },
        Recipe {
            name: "square",
            drive: drive(DriveKind::Square, Some(1.3), 0.3),
            ic: [-0.3, 0.5],
            start: 0.5003,
            transient: 0.5003,
            jitter: 0.3,
        },
    ]
}

/// The record of `recipe` (`seconds` long at 500 Hz) made with `truth` under `model`, as the fit
/// reads it (its state at the first sample unknown).
pub fn fit_record(truth: &Params, model: TorqueModel, recipe: &Recipe, seconds: f64) -> FitRecord {
    let spec = SynthSpec {
        model,
        drive: recipe.drive,
        ic: recipe.ic,
        start: recipe.start,
        transient: recipe.transient,
        duration: seconds,
        rate: 500.0,
        jitter: recipe.jitter,
        resolution: Some(PAPER_QUANTUM),
        noise: 0.0,
        seed: 7,
    };
    let made = synthesize(truth, &spec).expect("the synthetic record is made");
    let entry = Entry {
        name: recipe.name.into(),
        file: recipe.name.into(),
        kind: RecordKind::Trajectory,
        drive: recipe.drive,
        counts_per_rev: None,
        resolution: None,
        ic: None,
        line: 0,
    };
    FitRecord::from_entry(&entry, &made.record)
}

/// The three records, `seconds` long each.
pub fn records(truth: &Params, model: TorqueModel, seconds: f64) -> Vec<FitRecord> {
    recipes()
        .iter()
        .map(|r| fit_record(truth, model, r, seconds))
        .collect()
}
