//! Synthetic records made without the engine's RK4: Dormand–Prince 5(4) with adaptive steps at a
//! tight tolerance, landing on every sample time and every switch of the square current (the
//! current is constant within each of its steps), on the model's vector field; θ quantised to
//! the encoder step. Shared by the fit tests and the fit benchmark.
#![allow(dead_code)]

use magpend::experiment::fit::FitRecord;
use magpend::model::field::acceleration;
use magpend::model::{Coeffs, Current, CurrentKind, Params, TorqueModel};
use magpend::with_torque_law;
use std::f64::consts::PI;

/// A record to make.
#[derive(Clone, Debug)]
pub struct Recipe {
    /// Its name.
    pub name: &'static str,
    /// The current (kind, amplitude, duty).
    pub current: Current,
    /// Its frequency (sine, square), Hz.
    pub f: Option<f64>,
    /// The state at t = 0.
    pub x0: [f64; 2],
    /// First sample time, s.
    pub t_first: f64,
    /// Sample rate, Hz.
    pub rate: f64,
    /// Duration, s.
    pub seconds: f64,
    /// Jitter of the sample times as a fraction of the sample interval (0: even).
    pub jitter: f64,
}

/// The current at `t` within a step whose midpoint is `mid` (the square current by the step).
fn current(c: &Current, f: Option<f64>, t: f64, mid: f64) -> f64 {
    match (c.kind, f) {
        (CurrentKind::Sine, Some(f)) => c.amplitude * (2.0 * PI * f * t).sin(),
        (CurrentKind::Square, Some(f)) => {
            let phase = (f * mid).rem_euclid(1.0);
            if phase < c.duty {
                c.amplitude
            } else {
                0.0
            }
        }
        _ => c.amplitude,
    }
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
const B5: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Integrates from `x` at `a` to `b` (the current constant over the interval for square),
/// adaptive Dormand–Prince with tolerance `tol`; `h` is the step carried between calls.
fn advance(
    field: &dyn Fn(f64, [f64; 2]) -> [f64; 2],
    mut x: [f64; 2],
    a: f64,
    b: f64,
    h: &mut f64,
    tol: f64,
) -> [f64; 2] {
    let mut t = a;
    while t < b {
        let last = *h >= b - t;
        let step = if last { b - t } else { *h };
        let mut k = [[0.0; 2]; 7];
        for s in 0..7 {
            let mut y = x;
            for (j, kj) in k.iter().enumerate().take(s) {
                y[0] += step * A[s][j] * kj[0];
                y[1] += step * A[s][j] * kj[1];
            }
            k[s] = field(t + C[s] * step, y);
        }
        let mut y5 = x;
        let mut err = 0.0f64;
        for i in 0..2 {
            let (mut d5, mut d4) = (0.0, 0.0);
            for s in 0..7 {
                d5 += B5[s] * k[s][i];
                d4 += B4[s] * k[s][i];
            }
            y5[i] += step * d5;
            let sc = tol * (1.0 + x[i].abs().max(y5[i].abs()));
            err = err.max((step * (d5 - d4)).abs() / sc);
        }
        if err <= 1.0 {
            x = y5;
            t = if last { b } else { t + step };
        }
        let grow = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
        if !(last && err <= 1.0) {
            *h = step * grow;
        }
    }
    x
}

/// The record of `recipe` under `p` and `model`: (t, θ quantised to `quantum`, θ exact).
pub fn make(p: &Params, model: TorqueModel, recipe: &Recipe, quantum: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = (recipe.seconds * recipe.rate).round() as usize;
    let dt = 1.0 / recipe.rate;
    // Deterministic jitter (a fixed pseudo-random sequence).
    let mut seed = 0x9E3779B97F4A7C15u64;
    let mut t: Vec<f64> = (0..n)
        .map(|i| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            recipe.t_first + i as f64 * dt + recipe.jitter * dt * u
        })
        .collect();
    t[0] = recipe.t_first;
    let mut breaks: Vec<f64> = t.clone();
    if let (CurrentKind::Square, Some(f)) = (recipe.current.kind, recipe.f) {
        let end = t[n - 1];
        let mut k = 0.0;
        while k / f <= end {
            for b in [k / f, (k + recipe.current.duty) / f] {
                if b > 0.0 && b < end {
                    breaks.push(b);
                }
            }
            k += 1.0;
        }
        breaks.sort_by(f64::total_cmp);
    }
    let co = Coeffs::<f64>::new(p);
    let mut x = recipe.x0;
    let mut now = 0.0;
    let mut h = 1e-4;
    let mut exact = Vec::with_capacity(n);
    let mut next_sample = 0;
    for &b in &breaks {
        if b > now {
            let mid = 0.5 * (now + b);
            let field = |tt: f64, y: [f64; 2]| {
                let i = current(&recipe.current, recipe.f, tt, mid);
                [y[1], with_torque_law!(model, L => acceleration::<f64, L>(&co, y[0], y[1], i))]
            };
            x = advance(&field, x, now, b, &mut h, 1e-12);
            now = b;
        }
        while next_sample < n && t[next_sample] <= now {
            exact.push(x[0]);
            next_sample += 1;
        }
    }
    let quantised = exact.iter().map(|v| quantum * (v / quantum).round()).collect();
    (t, quantised, exact)
}

/// The record as the fit reads it.
pub fn fit_record(p: &Params, model: TorqueModel, recipe: &Recipe, quantum: f64) -> FitRecord {
    let (t, theta, _) = make(p, model, recipe, quantum);
    FitRecord {
        name: recipe.name.to_string(),
        t,
        theta,
        current: recipe.current,
        f: recipe.f,
        initial: None,
        quantum,
    }
}
