//! Synthetic records: what a rig would have measured if the model were true, for testing a
//! pipeline (classify, compare, fit) against a known answer.
//!
//! The integrator is deliberately *not* the engine's: an adaptive Dormand–Prince 5(4) pair
//! ([`DormandPrince`], error per step controlled in the mixed absolute/relative norm, step size
//! by the usual 0.9·err^(−1/5) rule) on the model's vector field ([`crate::model::field::rhs`]),
//! on a continuous clock, stepping exactly onto every sample time and every switch of a square
//! current (so no step straddles a discontinuity). Only the vector field is shared with the
//! engine; its RK4, step rule and integer clock are not used. Samples may be uneven (jitter),
//! θ may get Gaussian noise and is then quantised to the encoder's step. Every record made here
//! says so in its comment lines (`# synthetic: ...`), and so do the files written from it.

use super::file::{Drive, DriveKind};
use super::record::{AmplitudeRecord, Record};
use crate::model::params::ChargeGeometry;
use crate::model::{Coeffs, Params, TorqueLaw, TorqueModel};
use crate::with_torque_law;

/// Why a synthetic record was not made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SynthError {
    /// A setting out of range.
    #[error("{0}")]
    Invalid(String),
    /// The state became non-finite.
    #[error("the synthetic trajectory diverged at t = {t} s")]
    Diverged {
        /// Where, s.
        t: f64,
    },
    /// More steps than [`MAX_STEPS`].
    #[error("the synthetic trajectory needs more than {MAX_STEPS} integrator steps: expected a shorter record or a looser tolerance")]
    TooLong,
}

/// Most accepted-or-rejected steps one synthetic record may take.
pub const MAX_STEPS: u64 = 200_000_000;

/// The Dormand–Prince 5(4) pair with its step control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DormandPrince {
    /// Relative tolerance per step.
    pub rtol: f64,
    /// Absolute tolerance per step (rad, rad/s).
    pub atol: f64,
    /// Largest step, s.
    pub h_max: f64,
}

impl Default for DormandPrince {
    /// rtol 1e-11, atol 1e-12, steps of at most 1 ms: far below the encoder's resolution and the
    /// engine's own error.
    fn default() -> Self {
        DormandPrince {
            rtol: 1e-11,
            atol: 1e-12,
            h_max: 1e-3,
        }
    }
}

const A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
/// The 5th-order weights minus the 4th-order ones: the local error estimate.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The integrator's running state: where it is and the step it will try next.
#[derive(Clone, Copy, Debug)]
pub struct Integration {
    /// Time, s.
    pub t: f64,
    /// State (θ, ω).
    pub x: [f64; 2],
    /// Next step to try, s.
    pub h: f64,
    /// Steps taken (accepted and rejected).
    pub steps: u64,
}

impl DormandPrince {
    /// Advances `s` to exactly `t_end` under `field(t, x)`, which must be smooth on
    /// `[s.t, t_end]` (the last step is cut to land on `t_end`).
    pub fn advance(
        &self,
        field: &dyn Fn(f64, &[f64; 2]) -> [f64; 2],
        s: &mut Integration,
        t_end: f64,
    ) -> Result<(), SynthError> {
        while s.t < t_end {
            if s.steps >= MAX_STEPS {
                return Err(SynthError::TooLong);
            }
            let h = s.h.min(self.h_max).min(t_end - s.t);
            let mut k = [[0.0; 2]; 7];
            k[0] = field(s.t, &s.x);
            for i in 1..7 {
                let mut y = s.x;
                for (j, kj) in k.iter().enumerate().take(i) {
                    y[0] += h * A[i - 1][j] * kj[0];
                    y[1] += h * A[i - 1][j] * kj[1];
                }
                k[i] = field(s.t + C[i] * h, &y);
            }
            // The 5th-order solution is the last stage's argument (FSAL row of A).
            let mut y5 = s.x;
            for (j, kj) in k.iter().enumerate().take(6) {
                y5[0] += h * A[5][j] * kj[0];
                y5[1] += h * A[5][j] * kj[1];
            }
            let mut err: f64 = 0.0;
            for d in 0..2 {
                let e: f64 = (0..7).map(|i| E[i] * k[i][d]).sum::<f64>() * h;
                let scale = self.atol + self.rtol * s.x[d].abs().max(y5[d].abs());
                err = err.max((e / scale).abs());
            }
            s.steps += 1;
            if !err.is_finite() || !y5.iter().all(|v| v.is_finite()) {
                if h < 1e-14 {
                    return Err(SynthError::Diverged { t: s.t });
                }
                s.h = h * 0.1;
                continue;
            }
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                // The last step to t_end lands on it exactly (no round-off in the sum).
                s.t = if h == t_end - s.t { t_end } else { s.t + h };
                s.x = y5;
            }
            s.h = h * factor;
        }
        Ok(())
    }
}

/// A small deterministic generator (SplitMix64) for jitter and noise.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// A uniform value in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal value (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// A synthetic trajectory record to make.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SynthSpec {
    /// The torque model that makes it.
    pub model: TorqueModel,
    /// The drive, on the record's clock.
    pub drive: Drive,
    /// The state at `start − transient`, (rad, rad/s).
    pub ic: [f64; 2],
    /// Time of the first sample on the drive's clock, s.
    pub start: f64,
    /// Simulated time before the first sample, s.
    pub transient: f64,
    /// Time from the first sample to the last, s.
    pub duration: f64,
    /// Mean sample rate, Hz.
    pub rate: f64,
    /// Each sample interval is `(1 + jitter·u)/rate` with u uniform in [−1, 1) (0: even).
    pub jitter: f64,
    /// The encoder's step, rad: θ is rounded to the nearest multiple (none: not quantised).
    pub resolution: Option<f64>,
    /// Standard deviation of Gaussian noise added to θ before quantisation, rad.
    pub noise: f64,
    /// Seed of the jitter and the noise.
    pub seed: u64,
}

/// A synthetic record with the exact trajectory at its samples.
#[derive(Clone, Debug)]
pub struct Synthetic {
    /// The record as a rig would give it (quantised, noisy, labelled synthetic).
    pub record: Record,
    /// The exact θ at each sample, rad.
    pub theta: Vec<f64>,
    /// The exact ω at each sample, rad/s.
    pub omega: Vec<f64>,
    /// Integrator steps taken.
    pub steps: u64,
}

fn check(spec: &SynthSpec) -> Result<(), SynthError> {
    let bad = |what: &str, v: f64, expected: &str| {
        Err(SynthError::Invalid(format!(
            "{what} = {}: expected {expected}",
            crate::io::text::num(v)
        )))
    };
    if !(spec.rate.is_finite() && spec.rate > 0.0) {
        return bad("rate", spec.rate, "a sample rate > 0 Hz");
    }
    if !(spec.duration.is_finite() && spec.duration > 0.0) {
        return bad("duration", spec.duration, "a time > 0 s");
    }
    if !(spec.transient.is_finite() && spec.transient >= 0.0) {
        return bad("transient", spec.transient, "a time >= 0 s");
    }
    if !(0.0..1.0).contains(&spec.jitter) {
        return bad("jitter", spec.jitter, "a fraction in [0, 1)");
    }
    if !(spec.noise.is_finite() && spec.noise >= 0.0) {
        return bad("noise", spec.noise, "a standard deviation >= 0 rad");
    }
    if let Some(q) = spec.resolution {
        if !(q.is_finite() && q > 0.0) {
            return bad("resolution", q, "an encoder step > 0 rad");
        }
    }
    if matches!(spec.drive.kind, DriveKind::Sine | DriveKind::Square) && spec.drive.f.is_none() {
        return Err(SynthError::Invalid(format!(
            "a {} drive without f: expected a frequency",
            spec.drive.kind.name()
        )));
    }
    Ok(())
}

/// The times in `(a, b)` at which the drive's current jumps (square: each period's start and
/// its switch off).
fn switches(drive: &Drive, a: f64, b: f64) -> Vec<f64> {
    let (DriveKind::Square, Some(f)) = (drive.kind, drive.f) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut n = (a * f).floor() - 1.0;
    while n / f < b {
        for t in [n / f, (n + drive.duty) / f] {
            if t > a && t < b {
                out.push(t);
            }
        }
        n += 1.0;
    }
    out
}

/// Integrates `drive` under `law` from `s` through the sorted `times`, calling `visit(k, x)` at
/// each; square-current switches in between are stepped onto, each piece with its own current.
fn run_law<L: TorqueLaw>(
    co: &Coeffs<f64>,
    drive: &Drive,
    dp: &DormandPrince,
    s: &mut Integration,
    times: &[f64],
    mut visit: impl FnMut(usize, [f64; 2]),
) -> Result<(), SynthError> {
    let mut stops: Vec<(f64, Option<usize>)> = times
        .iter()
        .enumerate()
        .map(|(k, &t)| (t, Some(k)))
        .collect();
    let end = times.last().copied().unwrap_or(s.t);
    stops.extend(switches(drive, s.t, end).into_iter().map(|t| (t, None)));
    stops.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (t, k) in stops {
        if t > s.t {
            // The current of the piece [s.t, t]: its value at the middle (constant for square).
            let mid = 0.5 * (s.t + t);
            let square = drive.kind == DriveKind::Square;
            let level = drive.at(mid);
            let field = |tt: f64, x: &[f64; 2]| {
                let i = if square { level } else { drive.at(tt) };
                crate::model::field::rhs::<f64, L>(co, x, i)
            };
            dp.advance(&field, s, t)?;
        }
        if let Some(k) = k {
            visit(k, s.x);
        }
    }
    Ok(())
}

/// Integrates `model` under `drive` with `params` from state `x0` at `t0` through the sorted
/// `times` (each ≥ t0), returning the exact state at each (the synthetic truth, no noise).
pub fn states_at(
    params: &Params,
    model: TorqueModel,
    drive: &Drive,
    t0: f64,
    x0: [f64; 2],
    times: &[f64],
    dp: &DormandPrince,
) -> Result<(Vec<[f64; 2]>, u64), SynthError> {
    let co = Coeffs::<f64>::new(params);
    let mut s = Integration {
        t: t0,
        x: x0,
        h: 1e-4,
        steps: 0,
    };
    let mut out = vec![[0.0; 2]; times.len()];
    with_torque_law!(model, L => run_law::<L>(&co, drive, dp, &mut s, times, |k, x| out[k] = x))?;
    Ok((out, s.steps))
}

/// Makes the synthetic record of `spec` with `params`.
pub fn synthesize(params: &Params, spec: &SynthSpec) -> Result<Synthetic, SynthError> {
    check(spec)?;
    let mut rng = Rng::new(spec.seed);
    let mut t = vec![spec.start];
    let end = spec.start + spec.duration;
    loop {
        let dt = (1.0 + spec.jitter * (2.0 * rng.uniform() - 1.0)) / spec.rate;
        let next = t[t.len() - 1] + dt;
        if next > end + 1e-12 {
            break;
        }
        t.push(next);
    }
    let dp = DormandPrince::default();
    let (states, steps) = states_at(
        params,
        spec.model,
        &spec.drive,
        spec.start - spec.transient,
        spec.ic,
        &t,
        &dp,
    )?;
    let theta: Vec<f64> = states.iter().map(|x| x[0]).collect();
    let omega: Vec<f64> = states.iter().map(|x| x[1]).collect();
    let mut out = Synthetic {
        record: Record {
            source: "synthetic".into(),
            lines: (0..t.len()).collect(),
            t,
            theta: Vec::new(),
            current: None,
            resolution: spec.resolution,
            comments: describe(params, spec),
        },
        theta,
        omega,
        steps,
    };
    out.record.theta = out.measure(spec.noise, spec.resolution, &mut rng);
    Ok(out)
}

impl Synthetic {
    /// θ as an encoder of step `resolution` (rad; none: not quantised) would read the exact θ
    /// with Gaussian noise of standard deviation `noise` (rad) added first.
    pub fn measure(&self, noise: f64, resolution: Option<f64>, rng: &mut Rng) -> Vec<f64> {
        self.theta
            .iter()
            .map(|&th| {
                let v = th + noise * rng.normal();
                resolution.map_or(v, |q| (v / q).round() * q)
            })
            .collect()
    }

    /// The same samples measured again with another noise, resolution and seed (the comment
    /// line of the measurement says so).
    pub fn remeasured(&self, noise: f64, resolution: Option<f64>, seed: u64) -> Record {
        let mut r = self.record.clone();
        r.theta = self.measure(noise, resolution, &mut Rng::new(seed));
        r.resolution = resolution;
        r.comments.retain(|c| !c.contains("mean sample rate"));
        r.comments.push(format!(
            "synthetic: re-measured with noise {noise} rad, quantised to {} rad, seed {seed}",
            resolution.map_or("none".into(), |q| format!("{q:.6e}"))
        ));
        r
    }
}

/// The comment lines of a synthetic record: that it is synthetic, how and from what.
fn describe(params: &Params, spec: &SynthSpec) -> Vec<String> {
    let d = &spec.drive;
    let f = d.f.map_or("-".into(), |f| format!("{f} Hz"));
    vec![
        "synthetic: NOT MEASURED. Made by magpend::experiment::synth (adaptive Dormand-Prince 5(4), rtol 1e-11) to test a pipeline.".into(),
        format!(
            "synthetic: model {}, current {} f = {f} I_m = {} A duty = {}, from (theta, omega) = ({}, {}) at t = {} s",
            spec.model.name(),
            d.kind.name(),
            d.im,
            d.duty,
            spec.ic[0],
            spec.ic[1],
            spec.start - spec.transient
        ),
        format!(
            "synthetic: parameter set '{}': J = {} beta = {} C = {} gamma = {} Mc = {} Ms = {} vs = {} chi = {} a = {} b = {} sigma = {} epsilon = {}",
            params.name, params.j, params.beta, params.c, params.gamma, params.mc, params.ms,
            params.vs, params.chi, params.a, params.b, params.sigma(), params.epsilon()
        ),
        format!(
            "synthetic: {} Hz mean sample rate (jitter {}), noise {} rad, quantised to {} rad, seed {}",
            spec.rate,
            spec.jitter,
            spec.noise,
            spec.resolution.map_or("none".into(), |q| format!("{q:.6e}")),
            spec.seed
        ),
    ]
}

/// A synthetic amplitude record: an up-sweep at `drive`'s frequency over `ims` (ascending),
/// each point starting from the previous point's final state (the first from `ic`), integrated
/// `transient` s and then sampled at `rate` Hz for `window` s; θm = (max − min)/2 of the
/// sampled θ after noise and quantisation (as a rig measures it).
#[allow(clippy::too_many_arguments)]
pub fn upsweep(
    params: &Params,
    model: TorqueModel,
    drive: &Drive,
    ims: &[f64],
    ic: [f64; 2],
    transient: f64,
    window: f64,
    rate: f64,
    resolution: Option<f64>,
    noise: f64,
    seed: u64,
) -> Result<AmplitudeRecord, SynthError> {
    let mut x = ic;
    let mut theta_m = Vec::with_capacity(ims.len());
    let mut seed = seed;
    for &im in ims {
        let spec = SynthSpec {
            model,
            drive: drive.with_im(im),
            ic: x,
            start: transient,
            transient,
            duration: window,
            rate,
            jitter: 0.0,
            resolution,
            noise,
            seed,
        };
        let s = synthesize(params, &spec)?;
        let th = &s.record.theta;
        let (lo, hi) = th
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        theta_m.push(0.5 * (hi - lo));
        // Continue from the last exact state, at the start of a period (whole periods only).
        let last = s.theta.len() - 1;
        x = [s.theta[last], s.omega[last]];
        let (f, end) = (drive.f.unwrap_or(1.0), s.record.t[last]);
        let whole = (end * f - 1e-9).ceil() / f;
        if whole > end {
            let (xs, _) = states_at(
                params,
                model,
                &drive.with_im(im),
                end,
                x,
                &[whole],
                &DormandPrince::default(),
            )?;
            x = xs[0];
        }
        seed = seed.wrapping_add(1);
    }
    let mut comments = vec![
        "synthetic: NOT MEASURED. Made by magpend::experiment::synth (adaptive Dormand-Prince 5(4), rtol 1e-11) to test a pipeline.".to_string(),
        format!(
            "synthetic: up-sweep, model {}, current {} f = {} Hz duty = {}, each point {transient} s of transient then {window} s at {rate} Hz",
            model.name(),
            drive.kind.name(),
            drive.f.unwrap_or(f64::NAN),
            drive.duty
        ),
    ];
    comments.push(format!(
        "synthetic: parameter set '{}', noise {noise} rad, quantised to {} rad",
        params.name,
        resolution.map_or("none".into(), |q| format!("{q:.6e}"))
    ));
    Ok(AmplitudeRecord {
        source: "synthetic".into(),
        im: ims.to_vec(),
        theta_m,
        comments,
    })
}

/// The parameter set the demo experiment's synthetic records are made with (the "rig" whose
/// parameters `fit` should find): Table 1 with damping β ×1.25, Coulomb friction Mc ×0.8,
/// σ ×1.08, ε ×0.93 (given directly) and, for model fitted, a ×1.10, b ×0.95.
pub fn demo_truth() -> Params {
    let p = Params::paper();
    Params {
        name: "synthetic-rig (Table 1 with beta x1.25, Mc x0.8, sigma x1.08, epsilon x0.93, a x1.10, b x0.95)".into(),
        beta: p.beta * 1.25,
        mc: p.mc * 0.8,
        a: p.a * 1.10,
        b: p.b * 0.95,
        charges: ChargeGeometry::Direct {
            sigma: p.sigma() * 1.08,
            epsilon: p.epsilon() * 0.93,
        },
        ..p
    }
}

/// A parameter set as a TOML file `--params` accepts (σ and ε given directly), with `header`
/// as its leading comment lines.
pub fn params_toml(p: &Params, header: &[&str]) -> String {
    let mut s: String = header.iter().map(|h| format!("# {h}\n")).collect();
    s += &format!(
        "name = {:?}\n\nJ = {:e}\nbeta = {:e}\nC = {:e}\ngamma = {:e}\nMc = {:e}\nMs = {:e}\nvs = {:e}\nchi = {:e}\n\na = {:e}\nb = {:e}\n\nsigma = {:e}\nepsilon = {:e}\n",
        p.name, p.j, p.beta, p.c, p.gamma, p.mc, p.ms, p.vs, p.chi, p.a, p.b, p.sigma(), p.epsilon()
    );
    s
}
