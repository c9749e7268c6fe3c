//! Identification of a rig's parameters from measured records: nonlinear least squares on θ by
//! Levenberg–Marquardt ([`lm`]) over multiple shooting ([`shooting`]: each record cut into
//! segments with their own initial states, continuity as heavily weighted residuals), with exact
//! sensitivities from dual numbers ([`sensitivity`]), and what the records determine
//! ([`identify`]: standard errors, 95% intervals, correlations, the unidentified combinations).
//!
//! [`check`] refuses what cannot be fitted before anything is integrated; [`fit`] refuses a
//! combination the records cannot determine at the start (a decay record asked for σ), and
//! drops one that turns out undetermined at the optimum, fitting the rest again without it.

mod check;
pub mod grid;
pub mod identify;
pub mod lm;
pub mod segment;
pub mod sensitivity;
pub mod shooting;
pub mod start;

use crate::experiment::{Entry, Record};
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::model::{Current, Key, Params, TorqueModel};
pub use check::{check, MAX_SEGMENTS, MAX_STEPS_PER_PERIOD, MAX_WEIGHT};
use identify::{analyse, describe, main_names, reduced, Z95};
use nalgebra::{DMatrix, DVector};
use shooting::Shooting;

/// The encoder resolution of the paper's rig (HEDS-6140, 1000 counts per turn): 0.36°, rad.
pub const PAPER_QUANTUM: f64 = 2.0 * std::f64::consts::PI / 1000.0;
/// Default segment length, s: short enough that a chaotic record's segment follows its samples
/// from a start 25% off (three records, Table 1 start: 1 s segments stalled on 20 s records,
/// 0.5 s on 40 s ones, 0.25 s converged on both).
pub const DEFAULT_SEGMENT_SECONDS: f64 = 0.25;
/// Default continuity weight (a defect of one noise unit costs w² samples' worth).
pub const DEFAULT_CONTINUITY_WEIGHT: f64 = 100.0;
/// The fewest samples a record needs (a segment's initial state and a little more).
pub const MIN_SAMPLES: usize = 20;
/// Terms of the quantisation covariance's series (its remainder is below 0.2% of c(0)).
pub const HARMONICS: usize = 32;
/// Default length of a run of one encoder reading beyond which only its ends are fitted, s.
pub const DEFAULT_REST_SECONDS: f64 = 0.5;

/// One measured record, as the fit reads it.
#[derive(Clone, Debug)]
pub struct FitRecord {
    /// A name for messages and outputs (its file).
    pub name: String,
    /// Sample times on the drive's clock, s (sorted, distinct).
    pub t: Vec<f64>,
    /// θ at the samples, rad.
    pub theta: Vec<f64>,
    /// The coil current (a record without current: `dc` with amplitude 0).
    pub current: Current,
    /// Its frequency, Hz (sine and square).
    pub f: Option<f64>,
    /// The state (θ, ω) at the first sample, if known (else fitted).
    pub initial: Option<[f64; 2]>,
    /// The encoder's step, rad, when θ is quantised.
    pub quantum: Option<f64>,
    /// The noise level of θ, rad: q/√12 for a quantised record, else its measured noise (the
    /// unit the residuals are weighed in).
    pub noise: f64,
}

impl FitRecord {
    /// A trajectory record of an experiment as the fit reads it: the entry's name, drive and
    /// initial state; the encoder step from the record (counts per revolution or the entry's
    /// `resolution`), else read off the lattice its values lie on; a record on no lattice is
    /// weighed in its measured noise (local cubic residuals, see [`crate::experiment::smooth`]).
    pub fn from_entry(entry: &Entry, record: &Record) -> FitRecord {
        let quantum = record
            .resolution
            .or_else(|| crate::experiment::strobe::lattice_step(&record.theta));
        let noise = match quantum {
            Some(q) => q / 12f64.sqrt(),
            None => crate::experiment::strobe::window_for(record.median_interval())
                .noise(&record.t, &record.theta)
                .unwrap_or(f64::NAN),
        };
        FitRecord {
            name: entry.name.clone(),
            t: record.t.clone(),
            theta: record.theta.clone(),
            current: entry.drive.current(),
            f: entry.drive.f,
            initial: entry.ic,
            quantum,
            noise,
        }
    }
}

/// How the fit is done.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSettings {
    /// Segment length, s.
    pub segment_seconds: f64,
    /// Continuity weight w (see [`shooting`]).
    pub continuity_weight: f64,
    /// Largest RK4 step, s (the engines' rule: N = max(min_steps, ⌈T/dt_max⌉), even).
    pub dt_max: f64,
    /// Least steps per forcing period.
    pub min_steps: u32,
    /// A run of one reading longer than this (the pendulum at rest, or moving within one
    /// encoder count) keeps only its first and last sample, s (see [`thin_rests`]).
    pub rest_seconds: f64,
    /// The iteration's stopping rules.
    pub lm: lm::Settings,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            segment_seconds: DEFAULT_SEGMENT_SECONDS,
            continuity_weight: DEFAULT_CONTINUITY_WEIGHT,
            dt_max: DEFAULT_DT_MAX,
            min_steps: DEFAULT_MIN_STEPS,
            rest_seconds: DEFAULT_REST_SECONDS,
            lm: lm::Settings::default(),
        }
    }
}

/// Why a fit is refused or failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    /// A value or combination refused before anything is integrated.
    #[error("{0}")]
    Invalid(String),
    /// The records cannot determine a combination of the asked parameters.
    #[error("the records cannot identify {names}: the combination {combination} is undetermined (relative standard error {error}); remove {first} from the fitted parameters or add a record that moves it")]
    Unidentified {
        /// The parameters with most weight in the combination.
        names: String,
        /// The first of them.
        first: String,
        /// The combination of relative changes.
        combination: String,
        /// Its relative standard error, as text.
        error: String,
    },
    /// The model cannot be integrated from the start.
    #[error("the start set diverges on record {record}: expected a start the pendulum can be integrated from")]
    Diverged {
        /// The record.
        record: String,
    },
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The key.
    pub key: Key,
    /// Its start value.
    pub start: f64,
    /// Its fitted value (the start value when not identified).
    pub value: f64,
    /// Standard error, when identified: from the sandwich N⁻¹ M N⁻¹ with M the scores'
    /// covariance under the encoder's quantisation ([`shooting::Shooting::score_covariance`]).
    pub standard_error: Option<f64>,
    /// The standard error σ̂² (JᵀJ)⁻¹ would give, the residuals taken as independent.
    pub independent_error: Option<f64>,
    /// 95% interval, when identified.
    pub interval: Option<(f64, f64)>,
    /// Whether the records determine it.
    pub identified: bool,
}

/// An undetermined combination found at the optimum (its main parameters were not fitted).
#[derive(Clone, Debug, PartialEq)]
pub struct Undetermined {
    /// The combination, e.g. `0.71 ln k − 0.71 ln Q`.
    pub combination: String,
    /// The parameters held at their start values because of it.
    pub held: Vec<Key>,
    /// Its relative standard error.
    pub relative_error: f64,
}

/// How one record is fitted.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordFit {
    /// The record's name.
    pub name: String,
    /// Its samples.
    pub samples: usize,
    /// The samples fitted (runs of one reading reduced to their ends, see [`thin_rests`]).
    pub fitted_samples: usize,
    /// Its segments.
    pub segments: usize,
    /// RMS of θ_model − θ, rad.
    pub rms: f64,
    /// The noise level the residuals are weighed in (q/√12 for a quantised record), rad.
    pub noise: f64,
    /// The largest continuity defects, (θ rad, ω rad/s).
    pub max_defect: [f64; 2],
    /// θ_model at the samples, rad.
    pub model: Vec<f64>,
}

/// What a fit found.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// The fitted set (fitted values in, everything else the start's).
    pub params: Params,
    /// One per asked key, in the asked order.
    pub estimates: Vec<Estimate>,
    /// Keys of the correlation matrix (the identified ones).
    pub correlated: Vec<Key>,
    /// Their correlation matrix.
    pub correlation: DMatrix<f64>,
    /// Combinations found undetermined at the optimum.
    pub undetermined: Vec<Undetermined>,
    /// Singular values of the reduced, scaled Jacobian at the optimum over the largest.
    pub singular_values: Vec<f64>,
    /// Per record.
    pub records: Vec<RecordFit>,
    /// Residual standard deviation over the noise level (1: the residuals are quantisation).
    pub sigma_ratio: f64,
    /// Iterations done (all passes).
    pub iterations: u32,
    /// Evaluations of residuals and Jacobian.
    pub evaluations: u32,
    /// Why the last pass stopped.
    pub stop: lm::Stop,
    /// The cost after each accepted step of the last pass.
    pub history: Vec<f64>,
    /// The segment length used, s.
    pub segment_seconds: f64,
    /// RK4 steps integrated (an evaluation on D directions counts once per step).
    pub steps: u64,
}

/// The start set the fit works from: σ, ε given directly when either is fitted.
pub fn start_set(start: &Params, keys: &[Key]) -> Params {
    if keys.iter().any(|k| k.is_direct_charge()) {
        start.with_direct_charges()
    } else {
        start.clone()
    }
}

/// The record with every run of one reading longer than `rest_seconds` reduced to its first and
/// last sample.
///
/// While the pendulum rests (or moves within one count) the encoder gives the same reading for
/// as long as it stays there: the error of those samples is one number, not hundreds of
/// independent ones, and fitted as independent samples it biases the parameters that set where
/// and how the motion dies out (a 10 s decay from 0.9 rad, at rest after about 6 s: β and Mc
/// 2.3 and 2.6 standard errors off the truth with every sample, 1.1 and 0.9 with 8 s of it).
pub fn thin_rests(r: &FitRecord, rest_seconds: f64) -> FitRecord {
    let n = r.t.len();
    let mut keep = vec![true; n];
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && r.theta[j + 1] == r.theta[i] {
            j += 1;
        }
        if r.t[j] - r.t[i] > rest_seconds {
            keep[i + 1..j].iter_mut().for_each(|k| *k = false);
        }
        i = j + 1;
    }
    let pick = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(x, _)| *x)
            .collect()
    };
    FitRecord {
        t: pick(&r.t),
        theta: pick(&r.theta),
        ..r.clone()
    }
}

/// RK4 steps one evaluation of the records costs (every record once, start to end).
pub fn steps_per_evaluation(records: &[FitRecord], settings: &FitSettings) -> u64 {
    records
        .iter()
        .map(|r| {
            let g = grid::Grid::new(&r.current, r.f, settings.dt_max, settings.min_steps);
            let (a, b) = (r.t[0], r.t[r.t.len() - 1]);
            (g.position(b) - g.position(a)).ceil() as u64 + 2
        })
        .sum()
}

/// Fits `keys` of `start` under `model` to `records` (checked by [`check`]); `proceed(iteration,
/// cost)` is told of each iteration and may stop the run.
pub fn fit(
    start: &Params,
    model: TorqueModel,
    keys: &[Key],
    records: &[FitRecord],
    settings: &FitSettings,
    mut proceed: impl FnMut(u32, f64) -> bool,
) -> Result<FitResult, FitError> {
    check(start, model, keys, records, settings)?;
    let full = records;
    let thinned: Vec<FitRecord> = records
        .iter()
        .map(|r| thin_rests(r, settings.rest_seconds))
        .collect();
    let records = &thinned[..];
    let set = start_set(start, keys);
    let mut active: Vec<Key> = keys.to_vec();
    let mut undetermined = vec![];
    let mut iterations = 0;
    let mut evaluations = 0;
    let mut steps = 0;
    // States carried from pass to pass, and the parameters reached.
    let mut states: Option<Vec<[f64; 2]>> = None;
    let mut reached = set.clone();
    let mut pass = 0;
    loop {
        pass += 1;
        let base = reached.clone();
        let mut problem = Shooting::new(&base, model, &active, records, settings);
        let first = states.take().unwrap_or_else(|| start::states(&problem));
        let mut z0 = problem.start_point(&first);
        let at0 = problem
            .linearise(z0.as_slice())
            .ok_or_else(|| diverged(&problem, &z0))?;
        steps += problem.steps();
        evaluations += 1;
        if pass == 1 {
            refuse_unidentified(&problem, &at0)?;
        }
        // The continuity weight raised in stages to its value, each stage from the last's end.
        let stages = continuity_stages(settings.continuity_weight, pass == 1);
        let mut out = None;
        for &w in &stages {
            problem.weight = w;
            let lin = Linearised(&problem);
            let o = lm::minimise(&lin, z0.clone(), &settings.lm, |i, c| {
                proceed(iterations + i, c)
            })
            .ok_or_else(|| diverged(&problem, &z0))?;
            iterations += o.iterations;
            evaluations += o.evaluations;
            steps += problem.steps() * o.evaluations as u64;
            z0 = o.z.clone();
            let stop = o.stop;
            out = Some(o);
            if stop == lm::Stop::Interrupted {
                break;
            }
        }
        let out = out.expect("at least one stage");
        let z = out.z.as_slice();
        let fitted = problem.params(z).expect("accepted points are valid sets");
        let prediction = problem
            .predict(z)
            .ok_or_else(|| diverged(&problem, &out.z))?;
        let (data_cost, n_data) = data_cost(&problem, &prediction);
        let dof = (n_data as f64 - problem.unknowns() as f64
            + 2.0 * (problem.segments.len() - records.len()) as f64)
            .max(1.0);
        let sigma2 = 2.0 * data_cost / dof;
        let s = reduced(&out.at.jtj, active.len())
            .ok_or_else(|| FitError::Invalid("the segments' states are not determined by the records: expected records with samples in every segment".into()))?;
        let u: Vec<f64> = z[..active.len()].to_vec();
        let id = analyse(&s, &u, sigma2);
        if !id.unidentified.is_empty() && out.stop != lm::Stop::Interrupted {
            let names: Vec<&str> = active.iter().map(|k| k.name()).collect();
            let mut held = vec![];
            for un in &id.unidentified {
                let main = main_names(&un.direction, &names);
                let keys_held: Vec<Key> = main
                    .iter()
                    .filter_map(|n| Key::from_name(n))
                    .filter(|k| !held.contains(k))
                    .collect();
                held.extend(keys_held.iter().copied());
                undetermined.push(Undetermined {
                    combination: describe(&un.direction, &names),
                    held: keys_held,
                    relative_error: un.relative_error,
                });
            }
            // Continue from the states reached, the held keys back at their start values.
            let mut next = fitted.clone();
            for &k in &held {
                next.set(k, set.get(k).expect("checked")).expect("checked");
            }
            reached = next;
            states = Some(
                (0..problem.segments.len())
                    .map(|s| problem.state(z, s))
                    .collect(),
            );
            active.retain(|k| !held.contains(k));
            if active.is_empty() {
                return Err(unidentified_error(&undetermined[0]));
            }
            continue;
        }
        // The parameters' covariance with the quantisation's correlations (plus any noise in
        // excess of it).
        let scores = problem
            .score_covariance(z, HARMONICS, sigma2 - 1.0)
            .ok_or_else(|| diverged(&problem, &out.z))?;
        evaluations += 1;
        steps += problem.steps();
        let quantised = identify::sandwich(&out.at.jtj, &scores, active.len());
        // The model at every sample of the records as given (the same segments: thinning keeps
        // each record's first and last sample).
        let whole = Shooting::new(&base, model, &active, full, settings);
        let all = whole.predict(z).ok_or_else(|| diverged(&whole, &out.z))?;
        return Ok(assemble(
            &whole,
            &set,
            keys,
            fitted,
            &out,
            &all,
            &id,
            quantised.as_ref(),
            sigma2,
            undetermined,
            (iterations, evaluations, steps),
            settings,
        ));
    }
}

/// The continuity weights of the stages: from a hundredth of `weight` up by tenfold steps (the
/// first pass; a later pass continues at `weight`).
///
/// With a weak continuity each segment follows its own samples from its own state, and the
/// parameters are drawn to what the segments agree on; raising the weight then joins the
/// segments into one trajectory per record. Started at full weight, a chaotic record (sine 0.5 A
/// at 3.2 Hz, 20 s) stalled in a local minimum with residuals 40 times the noise.
fn continuity_stages(weight: f64, first: bool) -> Vec<f64> {
    if first {
        vec![weight / 100.0, weight / 10.0, weight]
    } else {
        vec![weight]
    }
}

/// The problem as LM sees it.
struct Linearised<'a, 'b>(&'a Shooting<'b>);

impl lm::Problem for Linearised<'_, '_> {
    fn linearise(&self, z: &DVector<f64>) -> Option<lm::Linear> {
        self.0.linearise(z.as_slice())
    }
}

fn diverged(problem: &Shooting<'_>, z: &DVector<f64>) -> FitError {
    let r = problem.first_divergent(z.as_slice()).unwrap_or(0);
    FitError::Diverged {
        record: problem.records[r].name.clone(),
    }
}

/// ½ Σ r² of the samples alone (noise units) and their number.
fn data_cost(problem: &Shooting<'_>, pr: &shooting::Prediction) -> (f64, usize) {
    let mut cost = 0.0;
    let mut n = 0;
    for (r, rec) in problem.records.iter().enumerate() {
        let inv = 1.0 / problem.noise(r);
        for (m, y) in pr.theta[r].iter().zip(&rec.theta) {
            let e = (m - y) * inv;
            cost += 0.5 * e * e;
        }
        n += rec.theta.len();
    }
    (cost, n)
}

/// Refuses a start whose Jacobian leaves a combination undetermined even at the noise level.
fn refuse_unidentified(problem: &Shooting<'_>, at: &lm::Linear) -> Result<(), FitError> {
    let p = problem.keys.len();
    let Some(s) = reduced(&at.jtj, p) else {
        return Ok(());
    };
    let id = analyse(&s, &vec![0.0; p], 1.0);
    let names: Vec<&str> = problem.keys.iter().map(|k| k.name()).collect();
    match id.unidentified.first() {
        None => Ok(()),
        Some(un) => Err(unidentified_error(&Undetermined {
            combination: describe(&un.direction, &names),
            held: main_names(&un.direction, &names)
                .iter()
                .filter_map(|n| Key::from_name(n))
                .collect(),
            relative_error: un.relative_error,
        })),
    }
}

fn unidentified_error(un: &Undetermined) -> FitError {
    let names: Vec<&str> = un.held.iter().map(|k| k.name()).collect();
    FitError::Unidentified {
        names: names.join(", "),
        first: names.first().copied().unwrap_or("it").to_string(),
        combination: un.combination.clone(),
        error: if un.relative_error.is_finite() {
            format!("{:.3}", un.relative_error)
        } else {
            "infinite".to_string()
        },
    }
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    problem: &Shooting<'_>,
    set: &Params,
    keys: &[Key],
    fitted: Params,
    out: &lm::Outcome,
    prediction: &shooting::Prediction,
    id: &identify::Identifiability,
    quantised: Option<&DMatrix<f64>>,
    sigma2: f64,
    undetermined: Vec<Undetermined>,
    (iterations, evaluations, steps): (u32, u32, u64),
    settings: &FitSettings,
) -> FitResult {
    let active = problem.keys;
    let cov = id.covariance.as_ref().and(quantised);
    let estimates = keys
        .iter()
        .map(|&k| {
            let start = set.get(k).expect("checked");
            let value = fitted.get(k).expect("checked");
            match (active.iter().position(|&a| a == k), cov, &id.covariance) {
                (Some(j), Some(c), Some(white)) => {
                    let scale = problem.scale[j].abs();
                    let se = scale * c[(j, j)].max(0.0).sqrt();
                    Estimate {
                        key: k,
                        start,
                        value,
                        standard_error: Some(se),
                        independent_error: Some(scale * white[(j, j)].max(0.0).sqrt()),
                        interval: Some((value - Z95 * se, value + Z95 * se)),
                        identified: true,
                    }
                }
                _ => Estimate {
                    key: k,
                    start,
                    value: start,
                    standard_error: None,
                    independent_error: None,
                    interval: None,
                    identified: false,
                },
            }
        })
        .collect();
    let p = active.len();
    let correlation = match cov {
        Some(c) => DMatrix::from_fn(p, p, |i, j| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt()),
        None => DMatrix::zeros(0, 0),
    };
    let top = id.singular_values.first().copied().unwrap_or(1.0);
    let records = problem
        .records
        .iter()
        .enumerate()
        .map(|(r, rec)| {
            let model = prediction.theta[r].clone();
            let ss: f64 = model
                .iter()
                .zip(&rec.theta)
                .map(|(m, y)| (m - y) * (m - y))
                .sum();
            RecordFit {
                name: rec.name.clone(),
                samples: rec.theta.len(),
                fitted_samples: thin_rests(rec, settings.rest_seconds).t.len(),
                segments: problem.segments.iter().filter(|s| s.record == r).count(),
                rms: (ss / rec.theta.len() as f64).sqrt(),
                noise: problem.noise(r),
                max_defect: prediction.defects[r],
                model,
            }
        })
        .collect();
    FitResult {
        params: fitted,
        estimates,
        correlated: active.to_vec(),
        correlation,
        undetermined,
        singular_values: id.singular_values.iter().map(|s| s / top).collect(),
        records,
        sigma_ratio: sigma2.sqrt(),
        iterations,
        evaluations,
        stop: out.stop,
        history: out.history.clone(),
        segment_seconds: settings.segment_seconds,
        steps,
    }
}
