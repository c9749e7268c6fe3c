//! The smoothing differentiator of measured records: a local least-squares cubic on uneven
//! samples (Savitzky–Golay generalised to any sample times), evaluated anywhere.
//!
//! At a time t_c, the samples with |t_i − t_c| ≤ h are fitted by p(u) = c0 + c1 u + c2 u² + c3 u³
//! with u = (t_i − t_c)/h; θ̂(t_c) = c0 and ω̂(t_c) = c1/h. Both are linear in the samples,
//! θ̂ = Σ w_i θ_i and ω̂ = Σ v_i θ_i, so white noise of standard deviation σ on θ gives θ̂ and
//! ω̂ the standard deviations σ‖w‖ and σ‖v‖ ([`Estimate::value_gain`], [`Estimate::slope_gain`]),
//! read off the inverse normal matrix. On even samples at a sample time this is exactly the
//! Savitzky–Golay cubic filter and its first derivative.

use nalgebra::{Matrix4, Vector4};

/// Degree of the local polynomial.
pub const DEGREE: usize = 3;

/// Least samples in a window (more than the polynomial's coefficients, so noise can be seen).
pub const MIN_SAMPLES: usize = 7;

/// A local cubic fit over a window of half-width `half_width` seconds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LocalFit {
    /// Half-width h of the window, s.
    pub half_width: f64,
}

/// θ̂ and ω̂ at one time, with the noise gains of the estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// θ̂, rad.
    pub value: f64,
    /// ω̂ = dθ̂/dt, rad/s.
    pub slope: f64,
    /// ‖w‖: standard deviation of θ̂ per unit of white noise on the samples.
    pub value_gain: f64,
    /// ‖v‖: standard deviation of ω̂ per unit of white noise, 1/s.
    pub slope_gain: f64,
    /// Samples in the window.
    pub samples: usize,
}

impl LocalFit {
    /// The fit at `tc` of samples `(t, y)` (t ascending); `None` when the window holds fewer
    /// than [`MIN_SAMPLES`] samples or none on one side of `tc`.
    pub fn at(&self, t: &[f64], y: &[f64], tc: f64) -> Option<Estimate> {
        let h = self.half_width;
        let lo = t.partition_point(|&s| s < tc - h);
        let hi = t.partition_point(|&s| s <= tc + h);
        if hi - lo < MIN_SAMPLES || t[lo] > tc || t[hi - 1] < tc {
            return None;
        }
        let mut g = Matrix4::<f64>::zeros();
        let mut b = Vector4::<f64>::zeros();
        for i in lo..hi {
            let u = (t[i] - tc) / h;
            let p = Vector4::new(1.0, u, u * u, u * u * u);
            g += p * p.transpose();
            b += p * y[i];
        }
        let inv = g.try_inverse()?;
        let c = inv * b;
        Some(Estimate {
            value: c[0],
            slope: c[1] / h,
            value_gain: inv[(0, 0)].max(0.0).sqrt(),
            slope_gain: inv[(1, 1)].max(0.0).sqrt() / h,
            samples: hi - lo,
        })
    }

    /// The standard deviation of white noise on `y`, estimated from the residual of each sample
    /// against the fit centred on it, each corrected for its leverage: σ̂² = mean(r_i²/(1 − ‖w_i‖²)).
    /// Samples without a full window are left out; `None` when none has one.
    pub fn noise(&self, t: &[f64], y: &[f64]) -> Option<f64> {
        let (mut sum, mut count) = (0.0, 0usize);
        for (&ti, &yi) in t.iter().zip(y) {
            let Some(e) = self.at(t, y, ti) else {
                continue;
            };
            let leverage = e.value_gain * e.value_gain;
            if leverage < 1.0 - 1e-9 {
                sum += (yi - e.value).powi(2) / (1.0 - leverage);
                count += 1;
            }
        }
        (count > 0).then(|| (sum / count as f64).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_reproduced_with_its_derivative_on_uneven_samples() {
        let t: Vec<f64> = (0..40)
            .map(|k| k as f64 * 0.01 + 0.003 * ((k * 7) % 5) as f64)
            .collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&s| 1.0 - 2.0 * s + 3.0 * s * s - 4.0 * s * s * s)
            .collect();
        let fit = LocalFit { half_width: 0.05 };
        let e = fit.at(&t, &y, 0.2137).unwrap();
        let s: f64 = 0.2137;
        assert!((e.value - (1.0 - 2.0 * s + 3.0 * s * s - 4.0 * s.powi(3))).abs() < 1e-12);
        assert!((e.slope - (-2.0 + 6.0 * s - 12.0 * s * s)).abs() < 1e-10);
        assert!(fit.noise(&t, &y).unwrap() < 1e-12);
        assert!(fit.at(&t, &y, 0.0).is_none(), "no samples before t = 0");
    }

    #[test]
    fn even_samples_at_a_sample_give_savitzky_golay_gains() {
        // The 7-point cubic Savitzky–Golay smoothing weights are (−2, 3, 6, 7, 6, 3, −2)/21.
        let t: Vec<f64> = (0..7).map(|k| k as f64).collect();
        let e = LocalFit { half_width: 3.0 }.at(&t, &[0.0; 7], 3.0).unwrap();
        let sg: f64 = [-2.0f64, 3.0, 6.0, 7.0, 6.0, 3.0, -2.0]
            .iter()
            .map(|w| (w / 21.0).powi(2))
            .sum();
        assert!((e.value_gain - sg.sqrt()).abs() < 1e-12, "{}", e.value_gain);
    }
}
