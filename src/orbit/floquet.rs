//! Floquet multipliers of a period-p orbit: the eigenvalues of its monodromy matrix M = ∂P^p/∂x,
//! their kind, the orbit's stability and Lyapunov exponents, and the test functions of its
//! codimension-one bifurcations.

use nalgebra::Matrix2;
use serde::{Deserialize, Serialize};

/// A Floquet multiplier μ = re + i·im.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Multiplier {
    /// |μ|.
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// The kind of the dominant multiplier (largest modulus).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MultiplierKind {
    /// Real and positive: leaves the unit circle at +1 (fold or branch point).
    RealPositive,
    /// Real and negative: leaves the unit circle at −1 (period doubling).
    RealNegative,
    /// A complex-conjugate pair: leaves it as a pair (Neimark–Sacker).
    ComplexPair,
}

/// The Floquet analysis of a period-p orbit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Floquet {
    /// The two multipliers, largest modulus first (a complex pair: positive imaginary part first).
    pub multipliers: [Multiplier; 2],
    /// |μ|max.
    pub max_abs: f64,
    /// The dominant multiplier's kind.
    pub kind: MultiplierKind,
    /// |μ|max < 1.
    pub stable: bool,
    /// The orbit's Lyapunov exponents ln|μ| / (pT), 1/s, in the order of the multipliers.
    pub exponents: [f64; 2],
}

impl Floquet {
    /// The analysis of monodromy `m` of an orbit of `period` periods of `period_s` seconds each.
    pub fn of(m: &Matrix2<f64>, period: usize, period_s: f64) -> Self {
        let multipliers = eigenvalues(m);
        let max_abs = multipliers[0].abs();
        let kind = if multipliers[0].im != 0.0 {
            MultiplierKind::ComplexPair
        } else if multipliers[0].re >= 0.0 {
            MultiplierKind::RealPositive
        } else {
            MultiplierKind::RealNegative
        };
        let t = period as f64 * period_s;
        Floquet {
            multipliers,
            max_abs,
            kind,
            stable: max_abs < 1.0,
            exponents: multipliers.map(|mu| mu.abs().ln() / t),
        }
    }
}

/// The eigenvalues of a real 2×2 matrix, largest modulus first, without cancellation: the
/// discriminant is formed as ((a − d)/2)² + bc, and the smaller real root as det/μ1.
pub fn eigenvalues(m: &Matrix2<f64>) -> [Multiplier; 2] {
    let (a, b, c, d) = (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    roots(
        0.5 * (a + d),
        (0.5 * (a - d)).powi(2) + b * c,
        a * d - b * c,
    )
}

/// The eigenvalues of a 2×2 matrix with trace `tr` and determinant `det` (as [`eigenvalues`]),
/// for a determinant known more accurately than the entries give it.
pub fn eigenvalues_of(tr: f64, det: f64) -> [Multiplier; 2] {
    let half_tr = 0.5 * tr;
    roots(half_tr, half_tr * half_tr - det, det)
}

/// The roots of μ² − 2 half_tr μ + det, `disc` = half_tr² − det, largest modulus first.
fn roots(half_tr: f64, disc: f64, det: f64) -> [Multiplier; 2] {
    if disc >= 0.0 {
        let root = disc.sqrt();
        let mu1 = if half_tr >= 0.0 {
            half_tr + root
        } else {
            half_tr - root
        };
        let mu2 = if mu1 != 0.0 { det / mu1 } else { 0.0 };
        let (x, y) = if mu1.abs() >= mu2.abs() {
            (mu1, mu2)
        } else {
            (mu2, mu1)
        };
        [Multiplier { re: x, im: 0.0 }, Multiplier { re: y, im: 0.0 }]
    } else {
        let im = (-disc).sqrt();
        [
            Multiplier { re: half_tr, im },
            Multiplier {
                re: half_tr,
                im: -im,
            },
        ]
    }
}

/// The test functions of a 2-D map's codimension-one bifurcations: `[det(M − I), det(M + I),
/// det M − 1]`, which vanish at a multiplier +1 (fold or branch point), a multiplier −1 (period
/// doubling), and at a complex pair on the unit circle (Neimark–Sacker; also at real multipliers
/// with product 1, a neutral saddle, which is no bifurcation).
pub fn test_functions(m: &Matrix2<f64>) -> [f64; 3] {
    let (a, b, c, d) = (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    [
        (a - 1.0) * (d - 1.0) - b * c,
        (a + 1.0) * (d + 1.0) - b * c,
        a * d - b * c - 1.0,
    ]
}

/// A unit eigenvector of `m` for the real eigenvalue `mu` (e.g. −1 at a period doubling).
pub fn eigenvector(m: &Matrix2<f64>, mu: f64) -> [f64; 2] {
    let (a, b, c, d) = (m[(0, 0)] - mu, m[(0, 1)], m[(1, 0)], m[(1, 1)] - mu);
    // A null vector of [[a, b], [c, d]] from whichever row is larger.
    let v = if a.hypot(b) >= c.hypot(d) {
        [-b, a]
    } else {
        [-d, c]
    };
    let norm = v[0].hypot(v[1]);
    if norm > 0.0 {
        [v[0] / norm, v[1] / norm]
    } else {
        [1.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_match_nalgebra() {
        for m in [
            Matrix2::new(0.3, -1.2, 0.8, 0.1),
            Matrix2::new(-0.9, 0.2, 0.05, 0.4),
            Matrix2::new(1e-3, 2.0, 3.0, 1e-4),
            Matrix2::new(-2.0, 0.0, 0.0, 0.5),
        ] {
            let ours = eigenvalues(&m);
            let mut theirs: Vec<_> = m.complex_eigenvalues().iter().copied().collect();
            theirs.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im)));
            for (o, t) in ours.iter().zip(&theirs) {
                assert!(
                    (o.re - t.re).abs() < 1e-12 && (o.im - t.im).abs() < 1e-12,
                    "{m}"
                );
            }
        }
    }

    #[test]
    fn kinds_and_tests() {
        let pd = Matrix2::new(-1.0, 0.0, 0.0, 0.2);
        let f = Floquet::of(&pd, 1, 1.0);
        assert_eq!(f.kind, MultiplierKind::RealNegative);
        assert!(test_functions(&pd)[1].abs() < 1e-15);
        let v = eigenvector(&pd, -1.0);
        assert!((v[0].abs() - 1.0).abs() < 1e-15 && v[1] == 0.0);
        let rot = Matrix2::new(0.0, -1.0, 1.0, 0.0);
        let f = Floquet::of(&rot, 2, 0.5);
        assert_eq!(f.kind, MultiplierKind::ComplexPair);
        assert!(test_functions(&rot)[2].abs() < 1e-15 && !f.stable);
    }
}
