//! The segments' starting states from the records, in two stages:
//! 1. θ and ω at each segment's first step from a local cubic least-squares fit to the samples
//!    within ±[`HALF_WINDOW`] of it (at least [`MIN_POINTS`] samples, the nearest ones), which
//!    averages the quantisation out to ω within about 0.05–0.2 rad/s at 500 Hz and 0.36° (a
//!    chaotic record's trajectory, λ ≈ 1.4 1/s, turns that into θ errors of tenths of a radian
//!    over a 2 s segment, far outside the region where the least squares is nearly linear);
//! 2. each segment's state alone fitted to the segment's samples with the start parameters, over
//!    windows growing from [`FIRST_WINDOW`] s by doubling to the whole segment, each window's fit
//!    starting from the last (the trajectory follows the samples a little further each time).
//!
//! The states stay unknowns of the joint least squares: this only starts them near the data.

use super::grid::Segment;
use super::lm::{self, Linear};
use super::segment::integrate;
use super::shooting::Shooting;
use crate::integrate::Dual;
use crate::model::{Coeffs, TorqueLaw};
use crate::with_torque_law;
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};
use rayon::prelude::*;

/// The first window of the states' own fit, s.
pub const FIRST_WINDOW: f64 = 0.125;

/// Half width of the window around a segment's start, s.
pub const HALF_WINDOW: f64 = 0.02;
/// Fewest samples in the window.
pub const MIN_POINTS: usize = 9;
/// The window may widen to this many half widths to find its samples (at 500 Hz it never
/// needs to); beyond, the start has no samples near it.
pub const FAR: f64 = 5.0;

/// Each segment's starting state: given for a record's first when the record gives it, else from
/// the samples (both stages above); a segment with no samples near its start (a gap in the
/// record, or a rest reduced to its ends) starts where the one before it ends.
pub fn states(problem: &Shooting<'_>) -> Vec<[f64; 2]> {
    let co = Coeffs::<Dual<2>>::new(problem.start);
    let from_data: Vec<Option<[f64; 2]>> = (0..problem.segments.len())
        .into_par_iter()
        .map(|s| {
            let seg = &problem.segments[s];
            let rec = &problem.records[seg.record];
            if seg.index == 0 {
                if let Some(x) = rec.initial {
                    return Some(x);
                }
            }
            let t0 = problem.grids[seg.record].time(seg.start);
            let x = local_cubic(&rec.t, &rec.theta, t0)?;
            Some(with_torque_law!(problem.model, L => grow::<L>(problem, &co, s, x)))
        })
        .collect();
    let plain = Coeffs::<f64>::new(problem.start);
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(from_data.len());
    for (s, x) in from_data.into_iter().enumerate() {
        let x = x.unwrap_or_else(|| {
            let seg = &problem.segments[s];
            let before = (seg.index > 0).then(|| s - 1);
            before
                .and_then(|b| {
                    let prev = &problem.segments[b];
                    with_torque_law!(problem.model, L => integrate::<f64, L>(
                        &plain, &problem.grids[prev.record], prev, &problem.places[prev.record],
                        out[b], |v| v, |_, _| {},
                    ))
                })
                .unwrap_or([
                    problem.records[seg.record].theta[seg
                        .samples
                        .start
                        .min(problem.records[seg.record].theta.len() - 1)],
                    0.0,
                ])
        });
        out.push(x);
    }
    out
}

/// Stage 2 for segment `s` from `x`.
fn grow<L: TorqueLaw>(
    problem: &Shooting<'_>,
    co: &Coeffs<Dual<2>>,
    s: usize,
    mut x: [f64; 2],
) -> [f64; 2] {
    let seg = &problem.segments[s];
    let h = problem.grids[seg.record].h();
    let at = &problem.places[seg.record];
    let mut window = FIRST_WINDOW;
    loop {
        let steps = ((window / h).round() as u32).min(seg.steps);
        let end = seg.start + steps as i64;
        let last = seg.samples.start + at[seg.samples.clone()].partition_point(|p| p.step < end);
        let part = Segment {
            steps,
            samples: seg.samples.start..last,
            ..seg.clone()
        };
        if part.samples.len() >= 4 {
            let fit = StateFit::<L> {
                problem,
                co,
                seg: part,
                law: std::marker::PhantomData,
            };
            let settings = lm::Settings {
                max_iterations: 20,
                ..lm::Settings::default()
            };
            if let Some(out) =
                lm::minimise(&fit, DVector::from_vec(x.to_vec()), &settings, |_, _| true)
            {
                x = [out.z[0], out.z[1]];
            }
        }
        if steps == seg.steps {
            return x;
        }
        window *= 2.0;
    }
}

/// One segment's state fitted alone, the parameters fixed.
struct StateFit<'a, 'b, L> {
    problem: &'a Shooting<'b>,
    co: &'a Coeffs<Dual<2>>,
    seg: Segment,
    law: std::marker::PhantomData<L>,
}

impl<L: TorqueLaw> lm::Problem for StateFit<'_, '_, L> {
    fn linearise(&self, z: &DVector<f64>) -> Option<Linear> {
        let rec = &self.problem.records[self.seg.record];
        let inv = 1.0 / self.problem.noise(self.seg.record);
        let x0 = [Dual::variable(z[0], 0), Dual::variable(z[1], 1)];
        let mut jtj = DMatrix::zeros(2, 2);
        let mut jtr = DVector::zeros(2);
        let mut cost = 0.0;
        integrate::<Dual<2>, L>(
            self.co,
            &self.problem.grids[self.seg.record],
            &self.seg,
            &self.problem.places[self.seg.record],
            x0,
            |v| v.re,
            |i, v| {
                let r = (v.re - rec.theta[i]) * inv;
                cost += 0.5 * r * r;
                for a in 0..2 {
                    jtr[a] += v.d[a] * inv * r;
                    for b in 0..2 {
                        jtj[(a, b)] += v.d[a] * v.d[b] * inv * inv;
                    }
                }
            },
        )?;
        Some(Linear { cost, jtj, jtr })
    }
}

/// θ and θ' at `t0` from a cubic least-squares fit to the samples near it; `None` when fewer
/// than [`MIN_POINTS`] samples lie within [`FAR`] windows of it.
pub fn local_cubic(t: &[f64], theta: &[f64], t0: f64) -> Option<[f64; 2]> {
    let i0 = t.partition_point(|&x| x < t0);
    let (mut lo, mut hi) = (i0, i0);
    while lo > 0 && t0 - t[lo - 1] <= HALF_WINDOW {
        lo -= 1;
    }
    while hi < t.len() && t[hi] - t0 <= HALF_WINDOW {
        hi += 1;
    }
    while hi - lo < MIN_POINTS.min(t.len()) {
        let left = lo > 0 && (hi >= t.len() || t0 - t[lo - 1] < t[hi] - t0);
        if left {
            lo -= 1;
        } else {
            hi += 1;
        }
    }
    let scale = t[lo..hi]
        .iter()
        .map(|x| (x - t0).abs())
        .fold(1e-12, f64::max);
    if hi - lo < MIN_POINTS || scale > FAR * HALF_WINDOW {
        return None;
    }
    let mut a = Matrix4::<f64>::zeros();
    let mut b = Vector4::<f64>::zeros();
    for i in lo..hi {
        let x = (t[i] - t0) / scale;
        let row = Vector4::new(1.0, x, x * x, x * x * x);
        a += row * row.transpose();
        b += row * theta[i];
    }
    let coef = a.cholesky()?.solve(&b);
    Some([coef[0], coef[1] / scale])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_recovered_at_the_window_centre_and_edge() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 / 500.0).collect();
        let th: Vec<f64> = t.iter().map(|x| 0.3 - 2.0 * x + 5.0 * x * x * x).collect();
        for t0 in [0.0, 0.1, 0.3985] {
            let [a, b] = local_cubic(&t, &th, t0).unwrap();
            assert!(
                (a - (0.3 - 2.0 * t0 + 5.0 * t0.powi(3))).abs() < 1e-10,
                "{t0}"
            );
            assert!((b - (-2.0 + 15.0 * t0 * t0)).abs() < 1e-8, "{t0}");
        }
    }
}
