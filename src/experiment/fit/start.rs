//! The segments' starting states from the records: θ and ω at each segment's first step from a
//! local cubic least-squares fit to the samples within ±[`HALF_WINDOW`] of it (at least
//! [`MIN_POINTS`] samples, the nearest ones), which averages the quantisation out (ω to about
//! 0.02 rad/s at 500 Hz and 0.36°). The fit only needs a start near the truth: the states are
//! unknowns of the least squares.

use super::shooting::Shooting;
use nalgebra::{Matrix4, Vector4};

/// Half width of the window around a segment's start, s.
pub const HALF_WINDOW: f64 = 0.02;
/// Fewest samples in the window.
pub const MIN_POINTS: usize = 9;

/// Each segment's starting state: given for a record's first when the record gives it, else from
/// the samples.
pub fn states(problem: &Shooting<'_>) -> Vec<[f64; 2]> {
    problem
        .segments
        .iter()
        .map(|seg| {
            let rec = &problem.records[seg.record];
            if seg.index == 0 {
                if let Some(x) = rec.initial {
                    return x;
                }
            }
            let t0 = problem.grids[seg.record].time(seg.start);
            local_cubic(&rec.t, &rec.theta, t0)
        })
        .collect()
}

/// θ and θ' at `t0` from a cubic least-squares fit to the samples near it.
pub fn local_cubic(t: &[f64], theta: &[f64], t0: f64) -> [f64; 2] {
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
    let mut a = Matrix4::<f64>::zeros();
    let mut b = Vector4::<f64>::zeros();
    for i in lo..hi {
        let x = (t[i] - t0) / scale;
        let row = Vector4::new(1.0, x, x * x, x * x * x);
        a += row * row.transpose();
        b += row * theta[i];
    }
    match a.cholesky() {
        Some(c) => {
            let coef = c.solve(&b);
            [coef[0], coef[1] / scale]
        }
        None => [theta[i0.min(theta.len() - 1)], 0.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_recovered_at_the_window_centre_and_edge() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 / 500.0).collect();
        let th: Vec<f64> = t.iter().map(|x| 0.3 - 2.0 * x + 5.0 * x * x * x).collect();
        for t0 in [0.0, 0.1, 0.3985] {
            let [a, b] = local_cubic(&t, &th, t0);
            assert!((a - (0.3 - 2.0 * t0 + 5.0 * t0.powi(3))).abs() < 1e-10, "{t0}");
            assert!((b - (-2.0 + 15.0 * t0 * t0)).abs() < 1e-8, "{t0}");
        }
    }
}
