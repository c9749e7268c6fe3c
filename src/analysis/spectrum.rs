//! Amplitude spectra of sampled signals and their dominant peaks.

use rustfft::{num_complex::Complex, FftPlanner};

/// A one-sided amplitude spectrum.
#[derive(Clone, Debug)]
pub struct Spectrum {
    /// Frequencies of the bins, Hz.
    pub freq: Vec<f64>,
    /// Amplitude of a sinusoid at each bin (Hann window, mean removed), signal units.
    pub amplitude: Vec<f64>,
}

/// The spectrum of `signal` sampled every `dt` seconds.
pub fn amplitude_spectrum(signal: &[f64], dt: f64) -> Spectrum {
    let n = signal.len();
    if n < 2 {
        return Spectrum {
            freq: vec![],
            amplitude: vec![],
        };
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let window: Vec<f64> = (0..n)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos())
        .collect();
    let gain: f64 = window.iter().sum();
    let mut buf: Vec<Complex<f64>> = signal
        .iter()
        .zip(&window)
        .map(|(&x, &w)| Complex::new((x - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let half = n / 2 + 1;
    let df = 1.0 / (n as f64 * dt);
    Spectrum {
        freq: (0..half).map(|k| k as f64 * df).collect(),
        amplitude: buf[..half].iter().map(|c| 2.0 * c.norm() / gain).collect(),
    }
}

/// A spectral peak.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Frequency, Hz (parabolic interpolation between bins).
    pub freq: f64,
    /// Amplitude at the peak bin.
    pub amplitude: f64,
}

/// Local maxima at least `rel` times the largest, strongest first, at most `max` of them.
pub fn dominant_peaks(s: &Spectrum, rel: f64, max: usize) -> Vec<Peak> {
    let a = &s.amplitude;
    let top = a.iter().skip(1).cloned().fold(0.0, f64::max);
    let mut peaks: Vec<Peak> = (1..a.len().saturating_sub(1))
        .filter(|&k| a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] >= rel * top && a[k] > 0.0)
        .map(|k| {
            let (l, c, r) = (a[k - 1], a[k], a[k + 1]);
            let denom = l - 2.0 * c + r;
            let shift = if denom != 0.0 {
                0.5 * (l - r) / denom
            } else {
                0.0
            };
            Peak {
                freq: s.freq[k] + shift * (s.freq[1] - s.freq[0]),
                amplitude: c,
            }
        })
        .collect();
    peaks.sort_by(|x, y| y.amplitude.total_cmp(&x.amplitude));
    peaks.truncate(max);
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_pure_tone() {
        let dt = 1e-3;
        let x: Vec<f64> = (0..8000)
            .map(|k| 0.3 * (2.0 * std::f64::consts::PI * 1.6 * k as f64 * dt).sin() + 0.1)
            .collect();
        let s = amplitude_spectrum(&x, dt);
        let p = dominant_peaks(&s, 0.1, 3);
        assert!((p[0].freq - 1.6).abs() < 0.01, "{p:?}");
        assert!((p[0].amplitude - 0.3).abs() < 0.02, "{p:?}");
    }
}
