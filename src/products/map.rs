//! The (f, I_m) periodicity map: records arranged as (n_Im, n_f) arrays, and its outputs.

use crate::io::{self, npy};
use crate::job::{AxisSpec, Job, Plan, Record};
use crate::model::{CurrentKind, Params, TorqueModel};
use crate::render::map_image::{write_figure, write_raw, ColorGrid, Key, MapFigure};
use crate::render::palette::{label_color, label_legend, viridis};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::Path;

/// What a map computes: physics, axes and initial condition (the job, without its instances, so
/// that run manifests stay small).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The f axis, Hz (columns).
    pub f: AxisSpec,
    /// The I_m axis, A (rows, row 0 lowest).
    pub im: AxisSpec,
    /// The initial condition of every cell, (rad, rad/s).
    pub ic: [f64; 2],
}

impl MapSpec {
    /// The job: one instance per cell, row-major.
    pub fn job(&self) -> Job {
        Job::map(self.params.clone(), self.model, self.current, self.duty, self.f, self.im, self.ic)
    }

    /// The settings recorded in `meta.json` beside the engine's.
    pub fn settings(&self) -> Value {
        json!({
            "model": self.model,
            "current": self.current,
            "duty": self.duty,
            "f_Hz": self.f,
            "im_A": self.im,
            "ic": {"theta0_rad": self.ic[0], "omega0_rad_per_s": self.ic[1]},
        })
    }
}

/// A computed map.
#[derive(Clone, Debug)]
pub struct MapResult {
    /// The f axis (columns).
    pub f: AxisSpec,
    /// The I_m axis (rows, row 0 lowest).
    pub im: AxisSpec,
    /// Row-major records, `row * n_f + col`.
    pub records: Vec<Record>,
    /// Wall time, s.
    pub wall_s: f64,
    /// Instance-steps integrated.
    pub instance_steps: u64,
    /// The engine's description.
    pub engine: String,
}

impl MapResult {
    /// The shape (n_Im, n_f).
    pub fn shape(&self) -> [usize; 2] {
        [self.im.n, self.f.n]
    }

    /// One field of every record, row-major.
    pub fn field<T>(&self, get: impl Fn(&Record) -> T) -> Vec<T> {
        self.records.iter().map(get).collect()
    }

    /// Number of cells per label value (−1..=10).
    pub fn label_counts(&self) -> Vec<(i8, usize)> {
        (-1..=10i8)
            .map(|l| (l, self.records.iter().filter(|r| r.label == l).count()))
            .collect()
    }
}

impl MapResult {
    /// The map of `spec` from its records (row-major, from any engine or from saved tiles).
    pub fn new(spec: &MapSpec, plan: &Plan, records: Vec<Record>, wall_s: f64, engine: String) -> Self {
        MapResult {
            f: spec.f,
            im: spec.im,
            instance_steps: records
                .iter()
                .enumerate()
                .map(|(i, r)| r.periods as u64 * plan.steps(spec.f.centre(i % spec.f.n)).get() as u64)
                .sum(),
            records,
            wall_s,
            engine,
        }
    }
}

/// The label name used in tables.
pub fn label_name(label: i8) -> String {
    match label {
        -1 => "diverged".into(),
        0 => "chaotic".into(),
        p => format!("period-{p}"),
    }
}

/// Writes every output of a map into `dir`; `settings` (an object) goes into `meta.json`.
pub fn write_outputs(dir: &Path, job: &Job, plan: &Plan, map: &MapResult, settings: Value) -> Result<()> {
    let shape = map.shape();
    let (rows, cols) = (shape[0], shape[1]);
    npy::write(&dir.join("label.npy"), &map.field(|r| r.label), &shape)?;
    npy::write(&dir.join("mean_theta.npy"), &map.field(|r| r.mean_theta), &shape)?;
    npy::write(&dir.join("amplitude.npy"), &map.field(|r| r.amplitude), &shape)?;
    npy::write(&dir.join("periods.npy"), &map.field(|r| r.periods), &shape)?;
    let flat2 = |get: &dyn Fn(&Record) -> [f64; 2]| map.records.iter().flat_map(get).collect::<Vec<f64>>();
    npy::write(&dir.join("final_state.npy"), &flat2(&|r| r.final_state), &[rows, cols, 2])?;
    npy::write(&dir.join("poincare.npy"), &flat2(&|r| r.poincare), &[rows, cols, 2])?;
    if plan.lyapunov {
        npy::write(&dir.join("lyapunov.npy"), &map.field(|r| r.lyapunov), &shape)?;
    }

    let total = map.records.len() as f64;
    io::csv::write_rows(
        &dir.join("summary.csv"),
        &["label", "name", "cells", "share"],
        map.label_counts()
            .into_iter()
            .filter(|&(_, n)| n > 0)
            .map(|(l, n)| vec![l.to_string(), label_name(l), n.to_string(), format!("{:.6}", n as f64 / total)]),
    )?;

    let labels = ColorGrid::from_values(rows, cols, &map.field(|r| r.label), label_color);
    write_raw(&dir.join("map.png"), &labels)?;
    let title = format!(
        "model {}, {} current{}",
        job.model.name(),
        job.current.name(),
        if job.current == crate::model::CurrentKind::Square { format!(" (duty {})", job.duty) } else { String::new() }
    );
    let base = MapFigure {
        title: format!("Periodicity: {title}"),
        x_label: "f (Hz)".into(),
        y_label: "I_m (A)".into(),
        x_range: (map.f.min, map.f.max),
        y_range: (map.im.min, map.im.max),
        key: Key::Legend(label_legend().into_iter().map(|(c, s)| (c, s.to_string())).collect()),
    };
    write_figure(&dir.join("figure.png"), &base, &labels)?;

    let periods = map.field(|r| r.periods as f64);
    write_continuous(dir, "periods.png", &base, rows, cols, &periods, "Periods integrated", "periods")?;
    if plan.lyapunov {
        let lyap = map.field(|r| r.lyapunov);
        write_continuous(dir, "lyapunov.png", &base, rows, cols, &lyap, "Largest Lyapunov exponent", "λ (1/s)")?;
    }

    let counts: Value = map
        .label_counts()
        .into_iter()
        .filter(|&(_, n)| n > 0)
        .map(|(l, n)| (label_name(l), json!(n)))
        .collect::<serde_json::Map<_, _>>()
        .into();
    io::sidecar::write(
        &dir.join("meta.json"),
        &job.params,
        json!({
            "command": "map",
            "settings": settings,
            "plan": plan,
            "axes": {
                "shape": shape,
                "rows": {"name": "I_m", "unit": "A", "min": map.im.min, "max": map.im.max, "n": map.im.n},
                "cols": {"name": "f", "unit": "Hz", "min": map.f.min, "max": map.f.max, "n": map.f.n},
                "convention": "values at cell centres MIN + (i + 1/2)(MAX - MIN)/N; row 0 = lowest I_m; map.png has the lowest I_m at the bottom",
            },
            "labels": {"1..10": "period", "0": "chaotic (no period <= 10)", "-1": "diverged"},
            "palette": {"period-1": "cyan", "period-2": "red", "period-3": "magenta", "period-4": "green", "period-5..10": "black", "chaotic": "blue", "diverged": "grey (150,150,150)", "pending": "white"},
            "results": {
                "counts": counts,
                "engine": map.engine,
                "wall_time_s": map.wall_s,
                "instance_steps": map.instance_steps,
                "instance_steps_per_s": map.instance_steps as f64 / map.wall_s.max(1e-9),
            },
        }),
    )
}

#[allow(clippy::too_many_arguments)]
fn write_continuous(dir: &Path, name: &str, base: &MapFigure, rows: usize, cols: usize, values: &[f64], what: &str, unit: &str) -> Result<()> {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo, if hi > lo { hi } else { lo + 1.0 }) } else { (0.0, 1.0) };
    let grid = ColorGrid::from_values(rows, cols, values, |v| viridis((v - lo) / (hi - lo)));
    let fig = MapFigure {
        title: format!("{what}: {}", base.title.trim_start_matches("Periodicity: ")),
        key: Key::ColorBar { min: lo, max: hi, label: unit.to_string() },
        ..base.clone()
    };
    write_figure(&dir.join(name), &fig, &grid)
}
