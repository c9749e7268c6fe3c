//! A measured record seen as the engine sees a run: its smoothed phase portrait (θ̂, ω̂), its
//! stroboscopic points at t = nT, and the noise and quantisation they carry.

use super::error::{InputError, Refusal};
use super::record::Record;
use super::smooth::{Estimate, LocalFit, MIN_SAMPLES};

/// The shortest window half-width, s. The magnet's torque (model charges) acts within
/// |θ| ≲ 0.1 rad, crossed in some 20–50 ms at the rig's speeds; on the quantised records of the
/// demo drives (0.36°, 200 Hz to 1 kHz) the fit's residual stays at the quantisation noise
/// q/√12 up to a half-width of about 20 ms and grows beyond (bias), so 20 ms is the window
/// that averages the most noise without following the motion less well than the encoder does.
pub const MIN_HALF_WIDTH: f64 = 0.02;

/// Samples the window spans on each side at the median sample interval (7 in all at least).
pub const HALF_WIDTH_SAMPLES: f64 = 3.0;

/// The differentiator's window for a record sampled every `dt` seconds (median): half-width
/// `max(3·dt, 20 ms)` — at least 7 samples, and no shorter than [`MIN_HALF_WIDTH`].
pub fn window_for(dt: f64) -> LocalFit {
    LocalFit {
        half_width: (HALF_WIDTH_SAMPLES * dt).max(MIN_HALF_WIDTH),
    }
}

/// The smoothed state at every sample that has a full window: (t, θ̂, ω̂).
pub fn portrait(record: &Record, fit: &LocalFit) -> Vec<[f64; 3]> {
    record
        .t
        .iter()
        .filter_map(|&t| {
            fit.at(&record.t, &record.theta, t)
                .map(|e| [t, e.value, e.slope])
        })
        .collect()
}

/// The stroboscopic points of a record at t = n/f.
#[derive(Clone, Debug, PartialEq)]
pub struct Strobe {
    /// The times n/f, s.
    pub t: Vec<f64>,
    /// (θ̂, ω̂) at each.
    pub points: Vec<[f64; 2]>,
    /// The largest noise gains (‖w‖, ‖v‖) over the points.
    pub gains: [f64; 2],
}

/// The stroboscopic points at every t = n/f with a full window inside `[from, record end]`;
/// a strobe time in a gap of the record (fewer than [`MIN_SAMPLES`] samples around it, or none
/// on one side) is refused naming the record line after the gap.
pub fn strobe(record: &Record, fit: &LocalFit, f: f64, from: f64) -> Result<Strobe, InputError> {
    let (t0, t1) = (record.t[0].max(from), record.t[record.len() - 1]);
    let h = fit.half_width;
    let first = ((t0 + h) * f).ceil() as i64;
    let last = ((t1 - h) * f).floor() as i64;
    let mut out = Strobe {
        t: Vec::new(),
        points: Vec::new(),
        gains: [0.0; 2],
    };
    for n in first..=last {
        let t = n as f64 / f;
        let Some(Estimate {
            value,
            slope,
            value_gain,
            slope_gain,
            ..
        }) = fit.at(&record.t, &record.theta, t)
        else {
            let k = record.t.partition_point(|&s| s <= t).min(record.len() - 1);
            return Err(InputError::new(
                record.source.clone(),
                Some(record.lines[k]),
                Refusal::TooShort,
                format!(
                    "the strobe time t = {} s falls in a gap of the record (fewer than {MIN_SAMPLES} samples within ±{} s, or none on one side): expected samples around every t = n/f",
                    crate::io::text::num(t),
                    crate::io::text::num(h)
                ),
            ));
        };
        out.t.push(t);
        out.points.push([value, slope]);
        out.gains = [out.gains[0].max(value_gain), out.gains[1].max(slope_gain)];
    }
    Ok(out)
}

/// The step of the lattice θ lies on, if it does: the smallest gap between distinct values,
/// accepted when every value is within 1% of a multiple of it (an encoder's resolution).
pub fn lattice_step(theta: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = theta.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    let step = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !step.is_finite() || v.len() < 3 {
        return None;
    }
    v.iter()
        .all(|&x| {
            let k = x / step;
            (k - k.round()).abs() < 0.01
        })
        .then_some(step)
}
