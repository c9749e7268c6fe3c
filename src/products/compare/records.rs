//! One record against the models: what is simulated for it (prepared before anything runs, so
//! the cost is known) and the discrepancies.

use super::{CompareSpec, PORTRAIT_SPACING};
use crate::classify::detect_period;
use crate::engine::Engine;
use crate::experiment::classify::{classify, Classification};
use crate::experiment::portrait::distance;
use crate::experiment::smooth::LocalFit;
use crate::experiment::strobe::{portrait, window_for};
use crate::experiment::{
    AmplitudeRecord, Data, Drive, DriveKind, Entry, InputError, Record, RecordKind, Refusal,
};
use crate::integrate::StepsPerPeriod;
use crate::job::cost::{periods_at, steps_per_period};
use crate::job::{Job, Plan};
use crate::model::{Params, TorqueModel};
use crate::observe::Observer;
use crate::products::driver::ProductError;
use crate::products::sweep::{self, Direction, SweepAxis, SweepSpec};
use crate::record::Tolerance;
use crate::trajectory::{simulate, TrajectorySpec};
use serde::Serialize;

/// A trajectory record ready to simulate.
pub(super) struct TrajectoryPlan {
    pub record: Record,
    /// The record's classification (periodic drives only).
    pub class: Option<Classification>,
    /// The differentiator.
    pub fit: LocalFit,
    /// Where the simulation starts: time (s) and (θ̂, ω̂).
    pub start_t: f64,
    pub start: [f64; 2],
    /// The simulation's frequency (the drive's; 1 Hz of pure bookkeeping for off and dc).
    pub f: f64,
    pub transient: u64,
    pub periods: u64,
    pub n: StepsPerPeriod,
}

/// What a record needs simulated.
pub(super) enum Work {
    Trajectory(Box<TrajectoryPlan>),
    Amplitude {
        record: AmplitudeRecord,
        grid: Vec<f64>,
    },
}

/// A record with what it needs simulated.
pub(super) struct Prepared {
    pub entry: Entry,
    pub digest: String,
    pub work: Work,
}

impl Prepared {
    pub fn kind(&self) -> RecordKind {
        self.entry.kind
    }

    /// Instance-steps of one model's simulation (at most, for a sweep's adaptive transients).
    pub fn steps(&self, plan: &Plan) -> u64 {
        match &self.work {
            Work::Trajectory(t) => (t.transient + t.periods).saturating_mul(t.n.get() as u64),
            Work::Amplitude { grid, .. } => {
                let f = self.entry.drive.f.unwrap_or(1.0);
                let per = periods_at(plan, f).unwrap_or(u64::MAX);
                per.saturating_mul(plan.steps(f).get() as u64)
                    .saturating_mul(grid.len() as u64)
            }
        }
    }

    /// Bytes of one simulated trajectory (every step of the window: t, θ, ω, i).
    pub fn memory(&self, _plan: &Plan) -> u64 {
        match &self.work {
            Work::Trajectory(t) => (t.periods * t.n.get() as u64 + 1).saturating_mul(32),
            Work::Amplitude { grid, .. } => grid.len() as u64 * 256,
        }
    }
}

fn invalid(e: impl std::fmt::Display) -> ProductError {
    ProductError::invalid(e.to_string())
}

/// Prepares `entry` (its data read as `data`) under `spec` and `plan`: classification, start
/// state, periods, sweep grid — everything but the integration.
pub(super) fn prepare(
    entry: &Entry,
    data: &Data,
    spec: &CompareSpec,
    plan: &Plan,
) -> Result<Prepared, ProductError> {
    let bytes = std::fs::read(&entry.file).map_err(|e| {
        ProductError::invalid(format!(
            "{}: cannot read the record: {e}",
            entry.file.display()
        ))
    })?;
    let digest = crate::products::classify::digest(&bytes);
    let drive = entry.drive;
    let work = match data {
        Data::Trajectory(record) => {
            let periodic = matches!(drive.kind, DriveKind::Sine | DriveKind::Square);
            let (class, fit, start_t, start, f, transient, periods) = if periodic {
                let f = drive.f.unwrap_or(1.0);
                let c = classify(record, f, 0.0, None).map_err(invalid)?;
                let t0 = c.strobe_t[0];
                let periods = (((record.t[record.len() - 1] - t0) * f).floor() as u64).max(1);
                let transient = (spec.transient * f).ceil() as u64;
                let (fit, start) = (c.fit, c.strobe[0]);
                (Some(c), fit, t0, start, f, transient, periods)
            } else {
                let fit = window_for(record.median_interval());
                let first = portrait(record, &fit);
                let Some(p) = first.first() else {
                    return Err(invalid(InputError::new(
                        record.source.clone(),
                        record.lines.last().copied(),
                        Refusal::TooShort,
                        format!(
                            "no sample has {} samples within ±{} s: compare needs a full differentiator window",
                            crate::experiment::smooth::MIN_SAMPLES,
                            crate::io::text::num(fit.half_width)
                        ),
                    )));
                };
                let span = record.t[record.len() - 1] - p[0];
                (
                    None,
                    fit,
                    p[0],
                    [p[1], p[2]],
                    1.0,
                    0,
                    span.ceil().max(1.0) as u64,
                )
            };
            let n = steps_per_period(f, plan.dt_max, plan.min_steps)?;
            Work::Trajectory(Box::new(TrajectoryPlan {
                record: record.clone(),
                class,
                fit,
                start_t,
                start,
                f,
                transient,
                periods,
                n,
            }))
        }
        Data::Amplitude(record) => {
            let (lo, hi) = (record.im[0], record.im[record.im.len() - 1]);
            let n = (((hi - lo) / spec.sweep_step).ceil() as usize + 1).min(1_000_000);
            let grid = if n < 2 {
                vec![lo]
            } else {
                (0..n)
                    .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
                    .collect()
            };
            steps_per_period(drive.f.unwrap_or(1.0), plan.dt_max, plan.min_steps)?;
            Work::Amplitude {
                record: record.clone(),
                grid,
            }
        }
    };
    Ok(Prepared {
        entry: entry.clone(),
        digest,
        work,
    })
}

/// What the record shows.
#[derive(Clone, Debug, Serialize)]
pub struct Measured {
    /// Period 1..=10 or 0 (chaotic) under a periodic drive.
    pub label: Option<i8>,
    /// θm: half the range of θ̂ over the compared window, rad.
    pub theta_m: f64,
    /// Mean θ̂, rad.
    pub mean_theta: f64,
    /// The record's period-test tolerances.
    pub tol: Option<Tolerance>,
    /// The measured noise σ̂, rad.
    pub noise: Option<f64>,
    /// The encoder's step, rad, where known.
    pub resolution: Option<f64>,
    /// The dense smoothed portrait (θ̂, ω̂), every [`PORTRAIT_SPACING`].
    #[serde(skip)]
    pub portrait: Vec<[f64; 2]>,
}

/// One model's simulation of a trajectory record.
#[derive(Clone, Debug, Serialize)]
pub struct ModelRun {
    /// The model.
    pub model: TorqueModel,
    /// The simulated period at the record's tolerances (periodic drives).
    pub label: Option<i8>,
    /// Whether it is the record's period.
    pub period_agrees: Option<bool>,
    /// θm of the simulation, rad.
    pub theta_m: f64,
    /// |θm_sim − θm_rec| / θm_rec.
    pub theta_m_rel_error: f64,
    /// Mean θ of the simulation, rad.
    pub mean_theta: f64,
    /// The phase-portrait distance to the record, rad.
    pub portrait_distance: f64,
    /// Whether the simulation diverged.
    pub diverged: bool,
    /// The dense simulated portrait (θ, ω).
    #[serde(skip)]
    pub portrait: Vec<[f64; 2]>,
}

/// A trajectory record against the models.
#[derive(Clone, Debug, Serialize)]
pub struct TrajectoryComparison {
    /// The record's name.
    pub name: String,
    /// Its file.
    pub file: String,
    /// Whether it declares itself synthetic.
    pub synthetic: bool,
    /// Its drive.
    pub drive: Drive,
    /// Where the simulations start: time (s) and (θ̂, ω̂) of the record there.
    pub start: [f64; 3],
    /// Simulated periods before the compared window.
    pub transient_periods: u64,
    /// Periods compared.
    pub periods: u64,
    /// Ω of the distance, rad/s.
    pub omega_scale: f64,
    /// What the record shows.
    pub measured: Measured,
    /// Per model.
    pub models: Vec<ModelRun>,
}

/// One model's up-sweep.
#[derive(Clone, Debug, Serialize)]
pub struct ModelAmplitude {
    /// The model.
    pub model: TorqueModel,
    /// Σ|θm_sim − θm_rec| / Σ θm_rec over the record's points.
    pub theta_m_rel_error: f64,
    /// The largest |θm_sim − θm_rec|, rad.
    pub theta_m_max_error: f64,
    /// θm_sim at the record's points, rad.
    pub theta_m_at_record: Vec<f64>,
    /// The sweep (I_m, θm) at every grid point.
    #[serde(skip)]
    pub sweep: Vec<(f64, f64)>,
}

/// An amplitude record against the models.
#[derive(Clone, Debug, Serialize)]
pub struct AmplitudeComparison {
    /// The record's name.
    pub name: String,
    /// Its file.
    pub file: String,
    /// Whether it declares itself synthetic.
    pub synthetic: bool,
    /// Its drive (I_m per point).
    pub drive: Drive,
    /// The record's I_m, A.
    pub im: Vec<f64>,
    /// The record's θm, rad.
    pub theta_m: Vec<f64>,
    /// The sweep's grid points.
    pub grid_points: usize,
    /// Per model.
    pub models: Vec<ModelAmplitude>,
}

/// The record's (θ̂, ω̂) every [`PORTRAIT_SPACING`] from `from` on.
fn dense_record(record: &Record, fit: &LocalFit, from: f64) -> Vec<[f64; 2]> {
    let end = record.t[record.len() - 1];
    let n = ((end - from) / PORTRAIT_SPACING).floor() as usize;
    (0..=n)
        .filter_map(|k| {
            fit.at(&record.t, &record.theta, from + k as f64 * PORTRAIT_SPACING)
                .map(|e| [e.value, e.slope])
        })
        .collect()
}

fn range_half(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
    for x in v {
        lo = lo.min(x);
        hi = hi.max(x);
        sum += x;
        n += 1;
    }
    (0.5 * (hi - lo), sum / n.max(1) as f64)
}

/// Simulates `p` with every model and measures the discrepancies; returns the comparison and
/// the instance-steps integrated.
pub(super) fn compare(
    p: &Prepared,
    params: &Params,
    models: &[TorqueModel],
    plan: &Plan,
    engine: &dyn Engine,
    observer: &dyn Observer,
) -> Result<(super::Comparison, u64), ProductError> {
    let e = &p.entry;
    match &p.work {
        Work::Trajectory(t) => {
            let omega_scale = ((params.c + params.gamma) / params.j).sqrt();
            let dense = dense_record(&t.record, &t.fit, t.start_t);
            let (theta_m, mean_theta) = match &t.class {
                Some(c) => (c.theta_m, c.mean_theta),
                None => range_half(dense.iter().map(|x| x[0])),
            };
            let measured = Measured {
                label: t.class.as_ref().map(|c| c.label),
                theta_m,
                mean_theta,
                tol: t.class.as_ref().map(|c| c.tol),
                noise: t.class.as_ref().map(|c| c.noise),
                resolution: t.class.as_ref().and_then(|c| c.resolution),
                portrait: dense,
            };
            let mut steps = 0;
            let mut runs = Vec::new();
            for &model in models {
                let spec = TrajectorySpec {
                    model,
                    current: e.drive.current(),
                    f: t.f,
                    ic: t.start,
                    transient_periods: t.transient,
                    periods: t.periods,
                    n: t.n,
                };
                let tr = simulate(params, &spec);
                let s = (t.transient + t.periods) * t.n.get() as u64;
                steps += s;
                observer.done(1, s);
                let stride = ((PORTRAIT_SPACING / tr.dt).round() as usize).max(1);
                let sim: Vec<[f64; 2]> = (0..tr.theta.len())
                    .step_by(stride)
                    .map(|i| [tr.theta[i], tr.omega[i]])
                    .collect();
                let label = t.class.as_ref().map(|c| {
                    let strobe: Vec<[f64; 2]> = tr.poincare.iter().map(|q| [q[1], q[2]]).collect();
                    detect_period(&strobe, c.tol).map_or(0, |p| p as i8)
                });
                let (sim_m, sim_mean) = range_half(tr.theta.iter().copied());
                runs.push(ModelRun {
                    model,
                    label: if tr.diverged { Some(-1) } else { label },
                    period_agrees: label
                        .zip(measured.label)
                        .map(|(a, b)| a == b && !tr.diverged),
                    theta_m: sim_m,
                    theta_m_rel_error: (sim_m - measured.theta_m).abs() / measured.theta_m,
                    mean_theta: sim_mean,
                    portrait_distance: distance(&measured.portrait, &sim, omega_scale),
                    diverged: tr.diverged,
                    portrait: sim,
                });
            }
            let start = [t.start_t, t.start[0], t.start[1]];
            Ok((
                super::Comparison::Trajectory(TrajectoryComparison {
                    name: e.name.clone(),
                    file: e.file.display().to_string(),
                    synthetic: t.record.is_synthetic(),
                    drive: e.drive,
                    start,
                    transient_periods: t.transient,
                    periods: t.periods,
                    omega_scale,
                    measured,
                    models: runs,
                }),
                steps,
            ))
        }
        Work::Amplitude { record, grid } => {
            let f = e.drive.f.unwrap_or(1.0);
            let mut steps = 0;
            let mut runs = Vec::new();
            for &model in models {
                let base = Job {
                    params: params.clone(),
                    model,
                    current: e.drive.current().kind,
                    duty: e.drive.duty,
                    instances: Vec::new(),
                };
                let spec = SweepSpec {
                    axis: SweepAxis::Im,
                    values: grid.clone(),
                    fixed: vec![f],
                    ic: [0.1, 0.0],
                    direction: Direction::Up,
                };
                let res = sweep::compute(engine, &base, plan, &spec, observer)?;
                steps += res.instance_steps;
                let curve: Vec<(f64, f64)> = grid
                    .iter()
                    .zip(&res.branches[0].records)
                    .map(|(&i, r)| (i, r.amplitude))
                    .collect();
                let at: Vec<f64> = record.im.iter().map(|&i| interpolate(&curve, i)).collect();
                let diff: Vec<f64> = at
                    .iter()
                    .zip(&record.theta_m)
                    .map(|(s, m)| (s - m).abs())
                    .collect();
                runs.push(ModelAmplitude {
                    model,
                    theta_m_rel_error: diff.iter().sum::<f64>()
                        / record.theta_m.iter().sum::<f64>(),
                    theta_m_max_error: diff.iter().cloned().fold(0.0, f64::max),
                    theta_m_at_record: at,
                    sweep: curve,
                });
            }
            Ok((
                super::Comparison::Amplitude(AmplitudeComparison {
                    name: e.name.clone(),
                    file: e.file.display().to_string(),
                    synthetic: record.is_synthetic(),
                    drive: e.drive,
                    im: record.im.clone(),
                    theta_m: record.theta_m.clone(),
                    grid_points: grid.len(),
                    models: runs,
                }),
                steps,
            ))
        }
    }
}

/// `curve` (ascending x) at `x`, linearly, held at its ends.
fn interpolate(curve: &[(f64, f64)], x: f64) -> f64 {
    let k = curve.partition_point(|p| p.0 < x);
    if k == 0 {
        return curve[0].1;
    }
    if k >= curve.len() {
        return curve[curve.len() - 1].1;
    }
    let (a, b) = (curve[k - 1], curve[k]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}
