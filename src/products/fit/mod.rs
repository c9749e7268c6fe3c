//! `magpend fit`: the rig's parameters identified from the trajectory records of an experiment
//! with their uncertainty ([`crate::experiment::fit`]: Levenberg–Marquardt on θ over multiple
//! shooting, exact sensitivities from dual numbers, standard errors under the encoder's
//! quantisation): `params.toml` (a complete parameter file `--params` accepts: the fitted values
//! in, everything else the start's), `fit.json` (estimates, standard errors, 95% intervals,
//! correlations, residuals per record, iterations, convergence), `fit.csv` (one row per
//! parameter), `fit.png` (measured and fitted θ(t) per record beside the residuals) and
//! `meta.json` (every setting).
//!
//! Amplitude records (`kind = "amplitude"`) carry no trajectory and are left out of the fit
//! (named in the report). The fit integrates on its own step clock in dual numbers on the CPU
//! (RK4 at the engines' step rule, see [`crate::experiment::fit::grid`]), not on an engine: `run`
//! takes no plan and no engine; its step rule is in the spec.

mod outputs;

use super::driver::{claim, Dest, ProductError};
use crate::experiment::fit::{self, FitError, FitRecord, FitResult, FitSettings};
use crate::experiment::{Data, Experiment, RecordKind};
use crate::job::cost::CostError;
use crate::model::{Key, Params, TorqueModel};
use crate::observe::Observer;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// What to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSpec {
    /// The experiment file.
    pub experiment: PathBuf,
    /// The parameters to identify (any of the parameter file's keys the model uses).
    pub keys: Vec<Key>,
    /// The model (default: the experiment's `model`, else charges).
    pub model: Option<TorqueModel>,
    /// The start set in place of the experiment's (default: the experiment's, else Table 1).
    pub params: Option<PathBuf>,
    /// Only the records of these names (default: every trajectory record).
    pub records: Option<Vec<String>>,
    /// Only each record's first `seconds` of samples (default: all of it), s.
    pub seconds: Option<f64>,
    /// How the fit is done (segment length, continuity weight, step rule, stopping rules).
    pub settings: FitSettings,
}

impl FitSpec {
    /// A spec of `keys` on `experiment` with the default settings.
    pub fn new(experiment: PathBuf, keys: Vec<Key>) -> Self {
        FitSpec {
            experiment,
            keys,
            model: None,
            params: None,
            records: None,
            seconds: None,
            settings: FitSettings::default(),
        }
    }
}

/// What `fit` found.
#[derive(Clone, Debug)]
pub struct FitReport {
    /// The fit: estimates, correlations, residuals per record, convergence.
    pub result: FitResult,
    /// The model fitted.
    pub model: TorqueModel,
    /// The start set.
    pub start: Params,
    /// Names of the records fitted.
    pub fitted: Vec<String>,
    /// Names of the amplitude records left out.
    pub left_out: Vec<String>,
    /// Names of the fitted records that declare themselves synthetic.
    pub synthetic: Vec<String>,
    /// Wall time, s.
    pub wall_s: f64,
}

/// The most evaluations the cost bound counts per continuity stage: the iterations and as many
/// again for refused trials, plus the start.
fn evaluations_bound(settings: &FitSettings) -> u64 {
    2 * settings.lm.max_iterations as u64 + 1
}

fn check(spec: &FitSpec) -> Result<(), ProductError> {
    if let Some(s) = spec.seconds.filter(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(ProductError::invalid(format!(
            "--seconds {}: expected a time > 0 s",
            crate::io::text::num(s)
        )));
    }
    if spec.settings.lm.max_iterations == 0 {
        return Err(ProductError::invalid(
            "--max-iterations 0: expected at least 1 iteration",
        ));
    }
    Ok(())
}

/// The trajectory records the spec selects, as the fit reads them (each cut to `seconds`), the
/// amplitude records left out, the synthetic ones and each file's digest.
struct Selected {
    records: Vec<FitRecord>,
    left_out: Vec<String>,
    synthetic: Vec<String>,
    digests: Vec<String>,
}

fn select(spec: &FitSpec, exp: &Experiment) -> Result<Selected, ProductError> {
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
    let mut out = Selected {
        records: vec![],
        left_out: vec![],
        synthetic: vec![],
        digests: vec![],
    };
    let chosen = exp
        .records
        .iter()
        .filter(|e| spec.records.as_ref().is_none_or(|n| n.contains(&e.name)));
    for e in chosen {
        if e.kind == RecordKind::Amplitude {
            out.left_out.push(e.name.clone());
            continue;
        }
        let bytes = std::fs::read(&e.file).map_err(|err| {
            ProductError::invalid(format!(
                "{}: cannot read the record: {err}",
                e.file.display()
            ))
        })?;
        let Data::Trajectory(mut record) = e
            .load()
            .map_err(|err| ProductError::invalid(err.to_string()))?
        else {
            unreachable!("a trajectory entry loads a trajectory record");
        };
        if let Some(s) = spec.seconds {
            let end = record.t[0] + s;
            let n = record.t.partition_point(|&t| t <= end);
            record.t.truncate(n);
            record.theta.truncate(n);
            record.lines.truncate(n);
            if let Some(i) = &mut record.current {
                i.truncate(n);
            }
        }
        let what = format!(
            "fit (at least {} samples{})",
            fit::MIN_SAMPLES,
            spec.seconds
                .map_or(String::new(), |s| format!(" within --seconds {s}"))
        );
        record
            .require(0.0, fit::MIN_SAMPLES, &what)
            .map_err(|err| ProductError::invalid(err.to_string()))?;
        if record.is_synthetic() {
            out.synthetic.push(e.name.clone());
        }
        out.digests.push(crate::products::classify::digest(&bytes));
        out.records.push(FitRecord::from_entry(e, &record));
    }
    if out.records.is_empty() {
        return Err(ProductError::invalid(format!(
            "{} has no trajectory record{}: expected a [[record]] of theta(t) to fit",
            exp.path.display(),
            if spec.records.is_some() {
                " among --records"
            } else {
                ""
            }
        )));
    }
    Ok(out)
}

/// Fits `spec`'s keys to its experiment's trajectory records and writes `params.toml`,
/// `fit.json`, `fit.csv`, `fit.png` and `meta.json` into `dest`.
pub fn run(
    spec: &FitSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<FitReport, ProductError> {
    check(spec)?;
    let started = Instant::now();
    let exp =
        Experiment::read(&spec.experiment).map_err(|e| ProductError::invalid(e.to_string()))?;
    let start = match &spec.params {
        Some(p) => Params::from_file(p),
        None => exp.load_params(),
    }
    .map_err(|e| ProductError::invalid(e.to_string()))?;
    let model = spec.model.or(exp.model).unwrap_or(TorqueModel::Charges);
    let sel = select(spec, &exp)?;
    let s = &spec.settings;
    fit::check(&start, model, &spec.keys, &sel.records, s).map_err(fit_error)?;
    // RK4 steps over every record once, on 2 + p directions (the state and the keys), for each
    // continuity stage's evaluations.
    let per_evaluation = fit::steps_per_evaluation(&sel.records, s);
    let steps = per_evaluation
        .saturating_mul(2 + spec.keys.len() as u64)
        .saturating_mul(3 * evaluations_bound(s) + 2);
    if steps > dest.max_steps {
        return Err(CostError::TooManySteps {
            steps,
            limit: dest.max_steps,
        }
        .into());
    }
    let keys: Vec<&str> = spec.keys.iter().map(|k| k.name()).collect();
    let settings = json!({
        "experiment": spec.experiment,
        "fit": keys,
        "model": model.name(),
        "start": start,
        "records": sel.records.iter().map(|r| &r.name).collect::<Vec<_>>(),
        "record_digests": sel.digests,
        "seconds": spec.seconds,
        "segment_s": s.segment_seconds,
        "continuity_weight": s.continuity_weight,
        "dt_max_s": s.dt_max,
        "min_steps": s.min_steps,
        "rest_s": s.rest_seconds,
        "max_iterations": s.lm.max_iterations,
        "gradient_tolerance": s.lm.gradient,
        "cost_tolerance": s.lm.cost,
    });
    let out = claim(dest, "fit", &settings)?;
    let mut last = 0u32;
    let result = fit::fit(&start, model, &spec.keys, &sel.records, s, |i, _cost| {
        if i > last {
            observer.done(
                (i - last) as u64,
                per_evaluation.saturating_mul((i - last) as u64),
            );
            last = i;
        }
        !observer.stop_requested()
    })
    .map_err(fit_error)?;
    if result.stop == fit::lm::Stop::Interrupted {
        return Err(ProductError::Interrupted {
            done: result.iterations as usize,
            total: 3 * s.lm.max_iterations as usize,
            unit: "iterations",
        });
    }
    let report = FitReport {
        result,
        model,
        start,
        fitted: sel.records.iter().map(|r| r.name.clone()).collect(),
        left_out: sel.left_out,
        synthetic: sel.synthetic,
        wall_s: started.elapsed().as_secs_f64(),
    };
    outputs::write(dest.dir, spec, &report, &sel.records, settings)?;
    out.finish()?;
    Ok(report)
}

/// The fit's refusals as the product's: what the records cannot determine is the caller's
/// input, like a bad value.
fn fit_error(e: FitError) -> ProductError {
    ProductError::invalid(e.to_string())
}
