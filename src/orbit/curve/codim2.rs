//! Codimension-two points met along a codimension-one curve of a 2-D map, as sign changes of
//! test functions of the monodromy M (μ1 the critical multiplier, μ2 the other, tr M = μ1 + μ2):
//!
//! | curve | point | test | |
//! |---|---|---|---|
//! | fold (μ1 = 1) | cusp | p·B(q, q) · (p·q) | the fold's quadratic coefficient vanishes |
//! | fold | fold–flip | tr M (μ2 + 1) | μ2 passes −1 |
//! | fold | 1:1 resonance | tr M − 2 (μ2 − 1) | μ2 passes +1 (a Neimark–Sacker curve ends here) |
//! | period doubling (μ1 = −1) | fold–flip | tr M (μ2 − 1) | μ2 passes +1 |
//! | period doubling | 1:2 resonance | tr M + 2 (μ2 + 1) | μ2 passes −1 |
//! | Neimark–Sacker (μ = e^{±iφ}) | 1:1, 1:2 resonance | tr M ∓ 2 | the pair becomes real: the curve ends |
//! | Neimark–Sacker | 1:3, 1:4 resonance | tr M + 1, tr M | φ = 2π/3, π/2 |
//!
//! q and p are the unit right and left null vectors of M − I, B(q, q) = (∂M/∂x · q) q the second
//! derivative of P^p along q; the product with p·q makes the test independent of the vectors'
//! signs (its sign is that of the normal-form coefficient). Not checked (they need third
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

/// The fold's cusp test p·B(q, q) · (p·q) (see the module documentation).
pub fn cusp_test(aux: &CurveAux) -> f64 {
    let q = eigenvector(&aux.m, 1.0);
    let p = eigenvector(&aux.m.transpose(), 1.0);
    let dq = aux.dm[0] * q[0] + aux.dm[1] * q[1];
    let b = [
        dq[(0, 0)] * q[0] + dq[(0, 1)] * q[1],
        dq[(1, 0)] * q[0] + dq[(1, 1)] * q[1],
    ];
    (p[0] * b[0] + p[1] * b[1]) * (p[0] * q[0] + p[1] * q[1])
}

/// The test functions of a curve of `kind` at a point, in the order of [`detected`].
pub fn tests(kind: BifurcationKind, aux: &CurveAux) -> Vec<f64> {
    let tr = aux.m.trace();
    detected(kind)
        .iter()
        .map(|k| match k {
            Codim2Kind::Cusp => cusp_test(aux),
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

/// Whether a located sign change of test `index` on a curve of `kind` at `aux` is that
/// codimension-two point: a cusp test's sign change next to a 1:1 resonance (where p·q vanishes)
/// is the resonance, not a cusp.
pub fn confirm(kind: BifurcationKind, index: usize, aux: &CurveAux) -> Option<Codim2Kind> {
    let k = *detected(kind).get(index)?;
    let near_11 = (aux.m.trace() - 2.0).abs() < 1e-3;
    (k != Codim2Kind::Cusp || !near_11).then_some(k)
}
