//! Trajectories on the CPU f64 reference path: one recorded step by step (what
//! `products::trajectory` writes), and stroboscopic points re-integrated from a record's final
//! state (the cycle recovery that attractor identity and sweeps pass to `classify`).

use crate::integrate::StepsPerPeriod;
use crate::job::{Instance, Job, Plan};
use crate::model::{Coeffs, Current, Driven, Params, TorqueModel};
use crate::record::Record;
use crate::with_torque_law;

/// What to integrate and what to keep.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct TrajectorySpec {
    /// Torque model.
    pub model: TorqueModel,
    /// Coil current.
    pub current: Current,
    /// Forcing frequency, Hz (for `dc`, the stroboscopic sampling frequency).
    pub f: f64,
    /// Initial (θ, ω), rad and rad/s.
    pub ic: [f64; 2],
    /// Periods integrated before recording (a fixed count: [`crate::job::Transient`] is how a
    /// plan decides its transient, of which this is the `Fixed` kind).
    pub transient_periods: u64,
    /// Periods recorded.
    pub periods: u64,
    /// Steps per period.
    pub n: StepsPerPeriod,
}

/// A recorded trajectory: every step of the recorded window, and its stroboscopic points.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    /// Time of each sample, s (from the start of the integration).
    pub t: Vec<f64>,
    /// θ, rad.
    pub theta: Vec<f64>,
    /// ω = θ', rad/s.
    pub omega: Vec<f64>,
    /// Coil current at each sample, A.
    pub current: Vec<f64>,
    /// Stroboscopic points (t, θ, ω) at t = nT, n over the recorded window.
    pub poincare: Vec<[f64; 3]>,
    /// The time step, s.
    pub dt: f64,
    /// Whether the state became non-finite (recording stops there).
    pub diverged: bool,
}

/// Integrates `spec` in f64 and records the window after the transient.
pub fn simulate(params: &Params, spec: &TrajectorySpec) -> Trajectory {
    with_torque_law!(spec.model, L => run::<L>(params, spec))
}

fn run<L: crate::model::TorqueLaw>(params: &Params, spec: &TrajectorySpec) -> Trajectory {
    let sys = Driven::<f64, L>::new(Coeffs::new(params), spec.current, spec.f, spec.n);
    let n = spec.n.get();
    let period = 1.0 / spec.f;
    let mut x = spec.ic;
    for _ in 0..spec.transient_periods {
        x = sys.periods(x, 1);
        if !x[0].is_finite() || !x[1].is_finite() {
            return Trajectory {
                dt: sys.h,
                diverged: true,
                ..Default::default()
            };
        }
    }
    let cap = (spec.periods as usize) * n as usize + 1;
    let mut tr = Trajectory {
        t: Vec::with_capacity(cap),
        theta: Vec::with_capacity(cap),
        omega: Vec::with_capacity(cap),
        current: Vec::with_capacity(cap),
        poincare: Vec::with_capacity(spec.periods as usize + 1),
        dt: sys.h,
        diverged: false,
    };
    let push = |tr: &mut Trajectory, p: u64, k: u32, x: [f64; 2]| {
        let t = (p as f64 + k as f64 / n as f64) * period;
        tr.t.push(t);
        tr.theta.push(x[0]);
        tr.omega.push(x[1]);
        tr.current.push(spec.current.stage_values(k % n, n)[0]);
    };
    for p in spec.transient_periods..spec.transient_periods + spec.periods {
        tr.poincare.push([p as f64 * period, x[0], x[1]]);
        for k in 0..n {
            push(&mut tr, p, k, x);
            x = sys.step(&x, k);
            if !x[0].is_finite() || !x[1].is_finite() {
                tr.diverged = true;
                return tr;
            }
        }
    }
    let end = spec.transient_periods + spec.periods;
    push(&mut tr, end, 0, x);
    tr.poincare.push([end as f64 * period, x[0], x[1]]);
    tr
}

/// `count` stroboscopic points `x_0 = start, x_1 = P(start), …` of `instance` under `job` and the
/// plan's steps per period, integrated on the CPU f64 reference path from the start of a period.
pub fn strobe_points(
    job: &Job,
    plan: &Plan,
    instance: &Instance,
    start: [f64; 2],
    count: usize,
) -> Vec<[f64; 2]> {
    let current = Current {
        kind: job.current,
        amplitude: instance.amplitude,
        duty: job.duty,
    };
    let n = plan.steps(instance.f);
    with_torque_law!(job.model, L => {
        let sys = Driven::<f64, L>::new(Coeffs::new(&job.params), current, instance.f, n);
        let mut x = start;
        (0..count)
            .map(|k| {
                if k > 0 {
                    x = sys.periods(x, 1);
                }
                x
            })
            .collect()
    })
}

/// The cycle of record `i` of `job` (its p stroboscopic points from its final state), recovered
/// with [`strobe_points`]; empty for a record that is not periodic. This is the `cycle_of` that
/// [`crate::classify::attractor::cluster`] takes.
pub fn record_cycle(job: &Job, plan: &Plan, records: &[Record], i: usize) -> Vec<[f64; 2]> {
    let r = &records[i];
    if !r.is_periodic() {
        return Vec::new();
    }
    strobe_points(
        job,
        plan,
        &job.instances[i],
        r.final_state,
        r.label as usize,
    )
}
