//! The period of a measured record, decided as the engine decides it, with tolerances that come
//! from the record: its encoder's resolution and its measured noise.
//!
//! 1. θ̂, ω̂ from the local cubic ([`super::smooth`]) over the window [`window_for`] the
//!    record's median sample interval gives;
//! 2. the stroboscopic points (θ̂, ω̂) at every t = n/f with a full window after `skip`;
//! 3. the noise σ̂ of θ from the fit's residuals (white noise and quantisation alike), and its
//!    standard deviation in a strobe point, σ̂·‖w‖ on θ̂ and σ̂·‖v‖ on ω̂;
//! 4. the tolerances: [`NOISE_SIGMAS`]·√2 times those (the difference of two points), at least
//!    one encoder step on θ (quantisation alone can move a strobe point by up to half a step
//!    either way) and at least the engine's own tolerances;
//! 5. the period: [`crate::classify::detect_period`] on the points with those tolerances — the
//!    engine's test (the smallest p ≤ 10 with every x_n, x_{n+p} within tolerance), 0 (chaotic)
//!    when there is none.

use super::error::InputError;
use super::record::Record;
use super::smooth::LocalFit;
use super::strobe::{lattice_step, portrait, strobe, window_for};
use crate::classify::detect_period;
use crate::record::{Tolerance, CHAOTIC, MAX_PERIOD};
use serde::Serialize;

/// Standard deviations of the difference of two strobe points that the tolerance allows: the
/// chance that one of some 60 pairs of a periodic record's points differs more by Gaussian
/// noise is about 3e-5.
pub const NOISE_SIGMAS: f64 = 5.0;

/// Strobe points a record must give: two full cycles of the longest period detected, and one.
pub const MIN_STROBE_POINTS: usize = 2 * MAX_PERIOD + 1;

/// Where the encoder's resolution came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ResolutionFrom {
    /// The record's counts per revolution or the experiment file's `resolution`.
    Given,
    /// The lattice the record's θ values lie on ([`lattice_step`]).
    Lattice,
    /// Unknown: θ is not quantised, or not on one lattice.
    None,
}

/// A record's classification and everything that decided it.
#[derive(Clone, Debug, Serialize)]
pub struct Classification {
    /// Period 1..=10, or 0 (chaotic: no period ≤ 10).
    pub label: i8,
    /// The tolerances of the period test.
    pub tol: Tolerance,
    /// σ̂, the noise of θ about the local fits, rad.
    pub noise: f64,
    /// The encoder's step, rad, where known.
    pub resolution: Option<f64>,
    /// Where it came from.
    pub resolution_from: ResolutionFrom,
    /// The differentiator.
    pub fit: LocalFit,
    /// The median sample interval, s.
    pub sample_interval: f64,
    /// The largest standard deviation of a strobe point's (θ̂, ω̂) from σ̂.
    pub strobe_sd: [f64; 2],
    /// The strobe times n/f, s.
    pub strobe_t: Vec<f64>,
    /// The strobe points (θ̂, ω̂).
    pub strobe: Vec<[f64; 2]>,
    /// Half the range of θ̂ from the first strobe time to the last, rad (the paper's θm).
    pub theta_m: f64,
    /// The mean of θ̂ over the same whole periods, rad.
    pub mean_theta: f64,
}

/// Classifies `record` under forcing frequency `f` (Hz), leaving out its first `skip` seconds;
/// `half_width` overrides the differentiator's window (s).
pub fn classify(
    record: &Record,
    f: f64,
    skip: f64,
    half_width: Option<f64>,
) -> Result<Classification, InputError> {
    let dt = record.median_interval();
    let fit = half_width.map_or_else(|| window_for(dt), |h| LocalFit { half_width: h });
    let h = fit.half_width;
    let what = || {
        format!(
            "classify at f = {} Hz ({MIN_STROBE_POINTS} strobe points after {} s, window ±{} s)",
            crate::io::text::num(f),
            crate::io::text::num(skip),
            crate::io::text::num(h)
        )
    };
    let need = skip + MIN_STROBE_POINTS as f64 / f + 2.0 * h;
    record.require(need, 2 * super::smooth::MIN_SAMPLES, &what())?;
    let from = record.t[0] + skip;
    let st = strobe(record, &fit, f, from)?;
    if st.points.len() < MIN_STROBE_POINTS {
        // Enough time in all, but the strobe times fell unluckily: ask for one more period.
        record.require(need + 1.0 / f, usize::MAX, &what())?;
    }
    let noise = fit.noise(&record.t, &record.theta).unwrap_or(0.0);
    let (resolution, resolution_from) = match record.resolution {
        Some(q) => (Some(q), ResolutionFrom::Given),
        None => match lattice_step(&record.theta) {
            Some(q) => (Some(q), ResolutionFrom::Lattice),
            None => (None, ResolutionFrom::None),
        },
    };
    let sd = [noise * st.gains[0], noise * st.gains[1]];
    let engine = Tolerance::default();
    let spread = NOISE_SIGMAS * std::f64::consts::SQRT_2;
    let tol = Tolerance {
        theta: (spread * sd[0])
            .max(resolution.unwrap_or(0.0))
            .max(engine.theta),
        omega: (spread * sd[1]).max(engine.omega),
    };
    let label = detect_period(&st.points, tol).map_or(CHAOTIC, |p| p as i8);
    let (t_lo, t_hi) = (st.t[0], st.t[st.t.len() - 1]);
    let smooth: Vec<f64> = portrait(record, &fit)
        .into_iter()
        .filter(|p| p[0] >= t_lo && p[0] <= t_hi)
        .map(|p| p[1])
        .collect();
    let (lo, hi) = smooth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    Ok(Classification {
        label,
        tol,
        noise,
        resolution,
        resolution_from,
        fit,
        sample_interval: dt,
        strobe_sd: sd,
        strobe_t: st.t,
        strobe: st.points,
        theta_m: 0.5 * (hi - lo),
        mean_theta: smooth.iter().sum::<f64>() / smooth.len().max(1) as f64,
    })
}
