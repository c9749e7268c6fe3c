//! Codimension-two points met along a codimension-one curve of a 2-D map, as sign changes of
//! test functions of the monodromy M (μ1 the critical multiplier, μ2 the other, tr M = μ1 + μ2):
//!
//! | curve | point | test | |
//! |---|---|---|---|
//! | fold (μ1 = 1) | cusp | p·B(q, q) · (p·q) · (q·x') | the fold's quadratic coefficient vanishes |
//! | fold | fold–flip | tr M (μ2 + 1) | μ2 passes −1 |
//! | fold | 1:1 resonance | tr M − 2 (μ2 − 1) | μ2 passes +1 (a Neimark–Sacker curve ends here) |
//! | period doubling (μ1 = −1) | fold–flip | tr M (μ2 − 1) | μ2 passes +1 |
//! | period doubling | 1:2 resonance | tr M + 2 (μ2 + 1) | μ2 passes −1 |
//! | Neimark–Sacker (μ = e^{±iφ}) | 1:1, 1:2 resonance | tr M ∓ 2 | the pair becomes real: the curve ends |
//! | Neimark–Sacker | 1:3, 1:4 resonance | tr M + 1, tr M | φ = 2π/3, π/2 |
//!
//! q and p are the unit right and left null vectors of M − I, B(q, q) = (∂M/∂x · q) q the second
//! derivative of P^p along q, x' the state part of the curve's tangent (oriented along the run).
//! The normal-form coefficient p·B(q, q)/(p·q) changes sign with q; the products with p·q and
//! q·x' make the test independent of the null vectors' signs, so it changes sign at a cusp (where
//! x' ∥ q) and also where x' ⟂ q, which [`confirm`] tells apart. Not checked (they need third
//! derivatives of P^p): the degenerate period doubling (generalised flip, the cubic coefficient
//! vanishes) and the degenerate Neimark–Sacker point (Chenciner, the first Lyapunov coefficient
//! vanishes).

use super::super::floquet::eigenvector;
use super::super::BifurcationKind;
use super::residual::CurveAux;
use serde::{Deserialize, Serialize};

/// A codimension-two point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Codim2Kind {
    /// The fold's quadratic coefficient vanishes: two fold curves meet in a cusp.
    #[serde(rename = "cusp")]
    Cusp,
    /// Multipliers +1 and −1: a fold curve meets a period-doubling curve.
    #[serde(rename = "fold-flip")]
    FoldFlip,
    /// Both multipliers +1.
    #[serde(rename = "resonance-1:1")]
    Resonance11,
    /// Both multipliers −1.
    #[serde(rename = "resonance-1:2")]
    Resonance12,
    /// A pair e^{±2πi/3} on the unit circle.
    #[serde(rename = "resonance-1:3")]
    Resonance13,
    /// A pair ±i on the unit circle.
    #[serde(rename = "resonance-1:4")]
    Resonance14,
}

impl Codim2Kind {
    /// The name in curves.json.
    pub fn name(self) -> &'static str {
        match self {
            Codim2Kind::Cusp => "cusp",
            Codim2Kind::FoldFlip => "fold-flip",
            Codim2Kind::Resonance11 => "resonance-1:1",
            Codim2Kind::Resonance12 => "resonance-1:2",
            Codim2Kind::Resonance13 => "resonance-1:3",
            Codim2Kind::Resonance14 => "resonance-1:4",
        }
    }
}

/// The codimension-two points looked for, by curve kind (curves.json's `codim2_checked`).
pub const CHECKED: [(&str, &str); 6] = [
    ("cusp", "fold curves: sign of the quadratic normal-form coefficient p·B(q,q)"),
    ("fold-flip", "fold curves: the other multiplier passes -1; period-doubling curves: it passes +1"),
    ("resonance-1:1", "fold curves: the other multiplier passes +1; Neimark-Sacker curves: the pair becomes real at +1 (the curve ends)"),
    ("resonance-1:2", "period-doubling curves: the other multiplier passes -1; Neimark-Sacker curves: the pair becomes real at -1 (the curve ends)"),
    ("resonance-1:3", "Neimark-Sacker curves: tr M = -1"),
    ("resonance-1:4", "Neimark-Sacker curves: tr M = 0"),
];

/// The codimension-two points not looked for, and why (curves.json's `codim2_not_checked`).
pub const NOT_CHECKED: [(&str, &str); 2] = [
    ("generalised-flip", "degenerate period doubling (cubic normal-form coefficient 0): needs third derivatives of P^p"),
    ("chenciner", "degenerate Neimark-Sacker point (first Lyapunov coefficient 0): needs third derivatives of P^p"),
];

/// The kinds the tests of a curve of `kind` detect, in the order of [`tests`].
pub fn detected(kind: BifurcationKind) -> &'static [Codim2Kind] {
    match kind {
        BifurcationKind::Fold => &[
            Codim2Kind::Cusp,
            Codim2Kind::FoldFlip,
            Codim2Kind::Resonance11,
        ],
        BifurcationKind::PeriodDoubling => &[Codim2Kind::FoldFlip, Codim2Kind::Resonance12],
        BifurcationKind::NeimarkSacker => &[
            Codim2Kind::Resonance11,
            Codim2Kind::Resonance12,
            Codim2Kind::Resonance13,
            Codim2Kind::Resonance14,
        ],
        BifurcationKind::BranchPoint => &[],
    }
}

/// The fold's cusp test p·B(q, q) · (p·q) · (q·x') with x' the state part of the tangent, rad
/// and rad/s (see the module documentation).
pub fn cusp_test(aux: &CurveAux, x_tangent: [f64; 2]) -> f64 {
    let q = eigenvector(&aux.m, 1.0);
    let p = eigenvector(&aux.m.transpose(), 1.0);
    let dq = aux.dm[0] * q[0] + aux.dm[1] * q[1];
    let b = [
        dq[(0, 0)] * q[0] + dq[(0, 1)] * q[1],
        dq[(1, 0)] * q[0] + dq[(1, 1)] * q[1],
    ];
    (p[0] * b[0] + p[1] * b[1]) * (p[0] * q[0] + p[1] * q[1]) * along(q, x_tangent)
}

/// q·x'/|x'| (0 when x' vanishes).
fn along(q: [f64; 2], x: [f64; 2]) -> f64 {
    let n = x[0].hypot(x[1]);
    if n > 0.0 {
        (q[0] * x[0] + q[1] * x[1]) / n
    } else {
        0.0
    }
}

/// Least |q·x'|/|x'| at a located cusp-test sign change for it to be a cusp (below: x' ⟂ q).
const CUSP_ALONG: f64 = 1e-2;

/// The test functions of a curve of `kind` at a point with tangent state part `x_tangent` (rad,
/// rad/s), in the order of [`detected`].
pub fn tests(kind: BifurcationKind, aux: &CurveAux, x_tangent: [f64; 2]) -> Vec<f64> {
    let tr = aux.m.trace();
    detected(kind)
        .iter()
        .map(|k| match k {
            Codim2Kind::Cusp => cusp_test(aux, x_tangent),
            Codim2Kind::FoldFlip => tr,
            Codim2Kind::Resonance11 => tr - 2.0,
            Codim2Kind::Resonance12 => tr + 2.0,
            Codim2Kind::Resonance13 => tr + 1.0,
            Codim2Kind::Resonance14 => tr,
        })
        .collect()
}

/// Whether a curve of `kind` ends at the sign change of its test `index` (a Neimark–Sacker curve
/// at a 1:1 or 1:2 resonance: beyond, the multipliers are real with product 1, a neutral saddle).
pub fn ends_curve(kind: BifurcationKind, index: usize) -> Option<String> {
    let k = *detected(kind).get(index)?;
    (kind == BifurcationKind::NeimarkSacker
        && matches!(k, Codim2Kind::Resonance11 | Codim2Kind::Resonance12))
    .then(|| {
        format!(
            "{}: the pair of multipliers becomes real (beyond lies a neutral saddle, no bifurcation)",
            k.name()
        )
    })
}

/// Whether a located sign change of test `index` on a curve of `kind` at `aux` (tangent state
/// part `x_tangent`) is that codimension-two point: a cusp test's sign change where x' ⟂ q is
/// none, and one next to a 1:1 resonance (where p·q vanishes) is the resonance.
pub fn confirm(
    kind: BifurcationKind,
    index: usize,
    aux: &CurveAux,
    x_tangent: [f64; 2],
) -> Option<Codim2Kind> {
    let k = *detected(kind).get(index)?;
    if k != Codim2Kind::Cusp {
        return Some(k);
    }
    let near_11 = (aux.m.trace() - 2.0).abs() < 1e-3;
    let q = eigenvector(&aux.m, 1.0);
    (!near_11 && along(q, x_tangent).abs() > CUSP_ALONG).then_some(k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    fn aux(m: Matrix2<f64>, dm_theta: Matrix2<f64>) -> CurveAux {
        CurveAux {
            m,
            det: m.determinant(),
            dm: [
                dm_theta,
                Matrix2::zeros(),
                Matrix2::zeros(),
                Matrix2::zeros(),
            ],
            cycle: vec![],
        }
    }

    /// The cusp test has the sign of the fold's quadratic coefficient whatever the orientation of
    /// the state axes (the null vectors' signs drop out) and vanishes with it.
    #[test]
    fn cusp_test_follows_the_quadratic_coefficient() {
        // M = diag(1, 0.5): q = p = e_θ, B(q, q) = (∂M/∂θ q) q = (2a, 0).
        let m = Matrix2::new(1.0, 0.0, 0.0, 0.5);
        for a in [1.0, -0.5, 0.0] {
            let dm = Matrix2::new(2.0 * a, 0.0, 0.3, -0.7);
            let x = [0.6, 0.8];
            let t = cusp_test(&aux(m, dm), x);
            assert!((t - 2.0 * a * 0.6).abs() < 1e-12, "a = {a}: {t}");
            // The same map in the coordinates (−θ, ω): M is unchanged, ∂M/∂θ changes sign, the
            // tangent's θ too: the test is the same, whichever signs the null vectors take.
            let s = Matrix2::new(-1.0, 0.0, 0.0, 1.0);
            let mm = s * m * s;
            let dmm = -(s * dm * s);
            assert!((cusp_test(&aux(mm, dmm), [-x[0], x[1]]) - t).abs() < 1e-12);
            // Where the tangent is normal to q, the test vanishes but no cusp is confirmed.
            assert_eq!(cusp_test(&aux(m, dm), [0.0, 1.0]), 0.0);
            assert_eq!(
                confirm(BifurcationKind::Fold, 0, &aux(m, dm), [0.0, 1.0]),
                None
            );
            assert_eq!(
                confirm(BifurcationKind::Fold, 0, &aux(m, dm), x),
                Some(Codim2Kind::Cusp)
            );
        }
    }

    /// Each test vanishes where its multipliers are met.
    #[test]
    fn tests_vanish_at_their_points() {
        let with = |mu: [f64; 2]| aux(Matrix2::new(mu[0], 0.0, 0.0, mu[1]), Matrix2::zeros());
        // Fold curve: fold-flip at μ2 = −1, 1:1 at μ2 = +1.
        assert!(tests(BifurcationKind::Fold, &with([1.0, -1.0]), [1.0, 0.0])[1].abs() < 1e-15);
        assert!(tests(BifurcationKind::Fold, &with([1.0, 1.0]), [1.0, 0.0])[2].abs() < 1e-15);
        // Period-doubling curve: fold-flip at μ2 = +1, 1:2 at μ2 = −1.
        assert!(
            tests(
                BifurcationKind::PeriodDoubling,
                &with([-1.0, 1.0]),
                [1.0, 0.0]
            )[0]
            .abs()
                < 1e-15
        );
        assert!(
            tests(
                BifurcationKind::PeriodDoubling,
                &with([-1.0, -1.0]),
                [1.0, 0.0]
            )[1]
            .abs()
                < 1e-15
        );
        // Neimark–Sacker curve: rotations by 2π/3 and π/2 on the unit circle.
        for (k, phi) in [
            (2, 2.0 * std::f64::consts::PI / 3.0),
            (3, std::f64::consts::FRAC_PI_2),
        ] {
            let rot = Matrix2::new(phi.cos(), -phi.sin(), phi.sin(), phi.cos());
            let t = tests(
                BifurcationKind::NeimarkSacker,
                &aux(rot, Matrix2::zeros()),
                [1.0, 0.0],
            );
            assert!(t[k].abs() < 1e-15, "{k}: {t:?}");
        }
        // The Neimark–Sacker curve ends at 1:1 and 1:2, nowhere else.
        assert!(ends_curve(BifurcationKind::NeimarkSacker, 0).is_some());
        assert!(ends_curve(BifurcationKind::NeimarkSacker, 1).is_some());
        assert!(ends_curve(BifurcationKind::NeimarkSacker, 2).is_none());
        assert!(ends_curve(BifurcationKind::Fold, 2).is_none());
        // A cusp sign change next to a 1:1 resonance is the resonance.
        let near = with([1.0, 1.0 + 1e-4]);
        assert_eq!(confirm(BifurcationKind::Fold, 0, &near, [1.0, 0.0]), None);
        assert_eq!(
            confirm(BifurcationKind::Fold, 2, &near, [1.0, 0.0]),
            Some(Codim2Kind::Resonance11)
        );
    }
}
