//! `magpend compare`: each record of an experiment beside the models' simulations of the same
//! drive, as the paper's Figs 22–25, with a discrepancy per record and model:
//! `compare.json`, `compare.csv`, `compare-NAME.png` per record.
//!
//! - A **trajectory record** under a periodic drive: the record is classified
//!   ([`crate::experiment::classify`]); each model is simulated (CPU f64 reference path, the
//!   plan's steps per period) from the record's first strobe point (θ̂, ω̂ at t = n/f, phase 0)
//!   for `transient` seconds and then for as many whole periods as the record covers from there.
//!   Discrepancy: *period agreement* (the simulated strobe points get the record's own period
//!   test with the record's tolerances), *θm relative error* |θm_sim − θm_rec|/θm_rec, and the
//!   *phase-portrait distance* [`crate::experiment::portrait::distance`] between the record's
//!   (θ̂, ω̂) and the simulated (θ, ω), both every 1 ms, ω over Ω = √((C + γ)/J).
//!   Under `off` or `dc` there is no transient and no period: the simulation starts from the
//!   record's first smoothed state and runs alongside it.
//! - An **amplitude record** (`kind = "amplitude"`: θm at each I_m of a measured up-sweep at
//!   one f): each model's up-sweep ([`crate::products::sweep`], continuation up from
//!   (0.1 rad, 0), on the engine under the plan) over the record's I_m range in steps of at most
//!   `sweep_step`; discrepancy: the *θm relative error* Σ|θm_sim − θm_rec| / Σ θm_rec over the
//!   record's points (θm_sim interpolated linearly on the sweep).
//!
//! Figures in the paper's colours: measured brown, model charges black, model fitted blue.

mod outputs;
mod records;

use super::driver::{claim, Dest, ProductError};
use crate::engine::Engine;
use crate::experiment::{Data, Experiment, RecordKind};
use crate::job::cost::CostError;
use crate::job::Plan;
use crate::model::{Params, TorqueModel};
use crate::observe::Observer;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

pub use records::{AmplitudeComparison, ModelAmplitude, ModelRun, TrajectoryComparison};

/// Default simulated time before the compared window, s (periodic orbits here settle to 1e-4
/// rad in some 60–100 s).
pub const DEFAULT_TRANSIENT: f64 = 100.0;

/// Default largest I_m step of the simulated up-sweeps, A (the paper's 0.02 A).
pub const DEFAULT_SWEEP_STEP: f64 = 0.02;

/// Spacing of the dense portraits the distance is taken between, s.
pub const PORTRAIT_SPACING: f64 = 1e-3;

/// What to compare.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareSpec {
    /// The experiment file.
    pub experiment: PathBuf,
    /// The models to simulate, in order (default: the experiment's `model`, else charges and
    /// fitted).
    pub models: Option<Vec<TorqueModel>>,
    /// A parameter file in place of the experiment's (default: the experiment's, else Table 1).
    pub params: Option<PathBuf>,
    /// Only the records of these names (default: all), in the experiment's order.
    pub records: Option<Vec<String>>,
    /// Simulated time before the compared window, s.
    pub transient: f64,
    /// Largest I_m step of the simulated up-sweeps, A.
    pub sweep_step: f64,
}

/// One record's comparison.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Comparison {
    /// A trajectory record.
    Trajectory(TrajectoryComparison),
    /// An amplitude record.
    Amplitude(AmplitudeComparison),
}

impl Comparison {
    /// The record's name.
    pub fn name(&self) -> &str {
        match self {
            Comparison::Trajectory(t) => &t.name,
            Comparison::Amplitude(a) => &a.name,
        }
    }
}

/// What `compare` found.
#[derive(Clone, Debug, Serialize)]
pub struct CompareReport {
    /// Per record, in the experiment's order.
    pub records: Vec<Comparison>,
    /// The parameter set simulated.
    pub params: Params,
    /// Instance-steps integrated.
    pub instance_steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
}

fn check(spec: &CompareSpec) -> Result<(), ProductError> {
    let models = spec.models.as_deref().unwrap_or(&[]);
    if spec.models.is_some() && models.is_empty() {
        return Err(ProductError::invalid(
            "--models is empty: expected one or more of charges, fitted",
        ));
    }
    if let Some((i, m)) = models
        .iter()
        .enumerate()
        .find(|(i, m)| models[..*i].contains(m))
    {
        return Err(ProductError::invalid(format!(
            "--models names {} twice (at {}): expected each model once",
            m.name(),
            i + 1
        )));
    }
    if !(spec.transient.is_finite() && spec.transient >= 0.0) {
        return Err(ProductError::invalid(format!(
            "--transient {}: expected a time >= 0 s",
            crate::io::text::num(spec.transient)
        )));
    }
    if !(spec.sweep_step.is_finite() && spec.sweep_step > 0.0) {
        return Err(ProductError::invalid(format!(
            "--sweep-step {}: expected a current step > 0 A",
            crate::io::text::num(spec.sweep_step)
        )));
    }
    Ok(())
}

/// The records of `exp` that `spec` selects, with their data, in the experiment's order.
fn select(
    spec: &CompareSpec,
    exp: &Experiment,
) -> Result<Vec<(crate::experiment::Entry, Data)>, ProductError> {
    if let Some(names) = &spec.records {
        if let Some(n) = names
            .iter()
            .find(|n| !exp.records.iter().any(|e| &e.name == *n))
        {
            let all: Vec<&str> = exp.records.iter().map(|e| e.name.as_str()).collect();
            return Err(ProductError::invalid(format!(
                "--records names '{}', which {} has not: expected some of {}",
                crate::io::text::truncate(n, 40),
                exp.path.display(),
                all.join(", ")
            )));
        }
    }
    exp.records
        .iter()
        .filter(|e| spec.records.as_ref().is_none_or(|n| n.contains(&e.name)))
        .map(|e| {
            let data = e
                .load()
                .map_err(|err| ProductError::invalid(err.to_string()))?;
            Ok((e.clone(), data))
        })
        .collect()
}

/// Compares the records of `spec`'s experiment with the models on `engine` under `plan` and
/// writes `compare.json`, `compare.csv` and a `compare-NAME.png` per record into `dest`.
pub fn run(
    spec: &CompareSpec,
    plan: &Plan,
    engine: &dyn Engine,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<CompareReport, ProductError> {
    check(spec)?;
    let started = Instant::now();
    let exp =
        Experiment::read(&spec.experiment).map_err(|e| ProductError::invalid(e.to_string()))?;
    let params = match &spec.params {
        Some(p) => Params::from_file(p),
        None => exp.load_params(),
    }
    .map_err(|e| ProductError::invalid(e.to_string()))?;
    let models: Vec<TorqueModel> = match (&spec.models, exp.model) {
        (Some(m), _) => m.clone(),
        (None, Some(m)) => vec![m],
        (None, None) => TorqueModel::ALL.to_vec(),
    };
    let chosen = select(spec, &exp)?;
    let prepared = chosen
        .iter()
        .map(|(e, d)| records::prepare(e, d, spec, plan))
        .collect::<Result<Vec<_>, _>>()?;
    let steps: u64 = prepared
        .iter()
        .map(|p| p.steps(plan))
        .fold(0u64, u64::saturating_add)
        .saturating_mul(models.len() as u64);
    if steps > dest.max_steps {
        return Err(CostError::TooManySteps {
            steps,
            limit: dest.max_steps,
        }
        .into());
    }
    let bytes: u64 = prepared.iter().map(|p| p.memory(plan)).max().unwrap_or(0);
    if let Some(available) = crate::job::cost::available_memory() {
        if bytes > available / 2 {
            return Err(CostError::TooMuchMemory {
                what: "a simulated trajectory",
                need: bytes,
                available,
            }
            .into());
        }
    }
    let mut settings = serde_json::to_value(spec).map_err(anyhow::Error::from)?;
    settings["models"] = serde_json::to_value(&models).map_err(anyhow::Error::from)?;
    settings["params"] = serde_json::to_value(&params).map_err(anyhow::Error::from)?;
    settings["plan"] = serde_json::to_value(plan).map_err(anyhow::Error::from)?;
    settings["engine"] = engine.identity();
    settings["record_digests"] = serde_json::json!(prepared
        .iter()
        .map(|p| p.digest.clone())
        .collect::<Vec<_>>());
    let out = claim(dest, "compare", &settings)?;
    let mut results = Vec::with_capacity(prepared.len());
    let mut done_steps = 0u64;
    for (k, p) in prepared.iter().enumerate() {
        if observer.stop_requested() {
            return Err(ProductError::Interrupted {
                done: k,
                total: prepared.len(),
                unit: "records",
            });
        }
        let (c, s) = records::compare(p, &params, &models, plan, engine, observer)?;
        done_steps += s;
        results.push(c);
    }
    let report = CompareReport {
        records: results,
        params,
        instance_steps: done_steps,
        wall_s: started.elapsed().as_secs_f64(),
    };
    let kinds: Vec<RecordKind> = prepared.iter().map(|p| p.kind()).collect();
    outputs::write(dest.dir, spec, &report, &prepared, &kinds, settings)?;
    out.finish()?;
    Ok(report)
}
