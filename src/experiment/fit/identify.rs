//! What the records determine: the parameters' normal matrix with the segments' initial states
//! eliminated (the Schur complement, i.e. the inverse of the parameter block of (JᵀJ)⁻¹), its
//! singular directions in relative units, standard errors, intervals and correlations.
//!
//! Columns are scaled to relative changes of each parameter (∂r/∂ln p), with residuals in units
//! of the encoder's noise, so the singular values s_i of the reduced, scaled Jacobian say how
//! well each combination of relative changes is determined: σ̂ / s_i is its relative standard
//! error. A direction is *unidentified* when s_i < [`RELATIVE_THRESHOLD`] · s_max (the normal
//! matrix is near-singular: that combination moves the residuals a millionth as much as the best
//! determined one) or σ̂ / s_i > [`MAX_RELATIVE_ERROR`] (its relative standard error is above
//! 100%: the records say nothing useful about it).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Singular values below this fraction of the largest mark a near-singular normal matrix.
pub const RELATIVE_THRESHOLD: f64 = 1e-6;
/// Combinations with a relative standard error above this are unidentified.
pub const MAX_RELATIVE_ERROR: f64 = 1.0;
/// The 97.5% quantile of the normal distribution (95% two-sided intervals; the records have
/// thousands of degrees of freedom, so Student's t is the normal to 4 digits).
pub const Z95: f64 = 1.959964;

/// A combination of relative parameter changes the records do not determine.
#[derive(Clone, Debug, PartialEq)]
pub struct Unidentified {
    /// The right singular vector: one weight per fitted parameter (unit length, largest
    /// component positive).
    pub direction: Vec<f64>,
    /// Its singular value over the largest.
    pub relative_singular_value: f64,
    /// Its relative standard error σ̂ / s (infinite for a zero singular value).
    pub relative_error: f64,
}

/// The reduced normal matrix's analysis.
#[derive(Clone, Debug)]
pub struct Identifiability {
    /// The singular values of the reduced, scaled Jacobian, largest first.
    pub singular_values: Vec<f64>,
    /// The unidentified directions (empty when every parameter is determined).
    pub unidentified: Vec<Unidentified>,
    /// The covariance of the relative changes u (σ̂² S⁻¹), when every parameter is determined.
    pub covariance: Option<DMatrix<f64>>,
}

/// The Schur complement S = N_pp − N_px N_xx⁻¹ N_xp of the normal matrix `n` whose first `p`
/// unknowns are the parameters; `None` when the states' block is singular.
pub fn reduced(n: &DMatrix<f64>, p: usize) -> Option<DMatrix<f64>> {
    let m = n.nrows();
    let npp = n.view((0, 0), (p, p)).into_owned();
    if m == p {
        return Some(npp);
    }
    let npx = n.view((0, p), (p, m - p)).into_owned();
    let nxx = n.view((p, p), (m - p, m - p)).into_owned();
    let chol = nxx.cholesky()?;
    let y = chol.solve(&npx.transpose());
    let s = npp - &npx * y;
    Some((&s + s.transpose()) * 0.5)
}

/// Analyses the reduced normal matrix `s` (residuals in noise units, columns per relative change
/// of the start values) at relative changes `u` from the start, with residual variance `sigma2`
/// (in noise units: 1 when the residuals are the encoder's quantisation alone).
pub fn analyse(s: &DMatrix<f64>, u: &[f64], sigma2: f64) -> Identifiability {
    let p = s.nrows();
    // To relative changes of the current values: ∂/∂ln p_j = (1 + u_j) ∂/∂u_j.
    let d = DVector::from_fn(p, |j, _| 1.0 + u[j]);
    let scaled = DMatrix::from_fn(p, p, |i, j| s[(i, j)] * d[i] * d[j]);
    let eig = SymmetricEigen::new(scaled);
    let mut order: Vec<usize> = (0..p).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let singular: Vec<f64> = order
        .iter()
        .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
        .collect();
    let top = singular.first().copied().unwrap_or(0.0);
    let sigma = sigma2.sqrt();
    let mut unidentified = vec![];
    for (rank, &i) in order.iter().enumerate() {
        let sv = singular[rank];
        let relative = if top > 0.0 { sv / top } else { 0.0 };
        let error = if sv > 0.0 { sigma / sv } else { f64::INFINITY };
        if relative < RELATIVE_THRESHOLD || error > MAX_RELATIVE_ERROR {
            let mut v: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
            let big = v
                .iter()
                .copied()
                .fold(0.0, |m: f64, x| if x.abs() > m.abs() { x } else { m });
            if big < 0.0 {
                v.iter_mut().for_each(|x| *x = -*x);
            }
            unidentified.push(Unidentified {
                direction: v,
                relative_singular_value: relative,
                relative_error: error,
            });
        }
    }
    let covariance = if unidentified.is_empty() {
        s.clone().cholesky().map(|c| c.inverse() * sigma2)
    } else {
        None
    };
    Identifiability {
        singular_values: singular,
        unidentified,
        covariance,
    }
}

/// The parameters' block of the sandwich covariance N⁻¹ B N⁻¹ (N the full normal matrix, B the
/// scores' autocorrelation-consistent "meat"), for the first `p` unknowns; `None` when N is
/// singular.
pub fn sandwich(n: &DMatrix<f64>, b: &DMatrix<f64>, p: usize) -> Option<DMatrix<f64>> {
    let chol = n.clone().cholesky()?;
    let m = n.nrows();
    // X = N⁻¹ E_p (the first p columns of N⁻¹); the block is Xᵀ B X.
    let e = DMatrix::from_fn(m, p, |i, j| if i == j { 1.0 } else { 0.0 });
    let x = chol.solve(&e);
    let c = x.transpose() * b * &x;
    Some((&c + c.transpose()) * 0.5)
}

/// The combination `direction` in words: `1.00 ln sigma − 0.71 ln k`, terms above 0.05 in
/// magnitude, largest first.
pub fn describe(direction: &[f64], names: &[&str]) -> String {
    let mut terms: Vec<(f64, &str)> = direction
        .iter()
        .zip(names)
        .filter(|(w, _)| w.abs() >= 0.05)
        .map(|(w, n)| (*w, *n))
        .collect();
    terms.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
    let mut out = String::new();
    for (k, (w, n)) in terms.iter().enumerate() {
        let sign = if *w < 0.0 { "−" } else { "+" };
        if k == 0 {
            if *w < 0.0 {
                out.push('−');
            }
        } else {
            out.push_str(&format!(" {sign} "));
        }
        out.push_str(&format!("{:.2} ln {n}", w.abs()));
    }
    out
}

/// The names of the parameters with a weight of at least 0.3 in `direction`, largest first.
pub fn main_names<'a>(direction: &[f64], names: &[&'a str]) -> Vec<&'a str> {
    let mut terms: Vec<(f64, &str)> = direction
        .iter()
        .zip(names)
        .filter(|(w, _)| w.abs() >= 0.3)
        .map(|(w, n)| (w.abs(), *n))
        .collect();
    terms.sort_by(|a, b| b.0.total_cmp(&a.0));
    terms.into_iter().map(|(_, n)| n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parameter_with_no_effect_and_a_product_pair_are_named() {
        // Three parameters: the first well determined, the second and third enter only as
        // their product (columns equal), with two states eliminated.
        let j = DMatrix::from_row_slice(
            4,
            5,
            &[
                1.0, 2.0, 2.0, 1.0, 0.0, //
                3.0, 1.0, 1.0, 0.0, 1.0, //
                0.5, 4.0, 4.0, 1.0, 1.0, //
                2.0, 0.0, 0.0, 0.0, 2.0,
            ],
        );
        let n = j.transpose() * &j;
        let s = reduced(&n, 3).unwrap();
        let id = analyse(&s, &[0.0; 3], 1e-4);
        assert_eq!(id.unidentified.len(), 1, "{:?}", id.singular_values);
        let v = &id.unidentified[0].direction;
        assert!(v[0].abs() < 1e-9 && (v[1] + v[2]).abs() < 1e-9, "{v:?}");
        assert_eq!(describe(v, &["a", "b", "c"]), "0.71 ln b − 0.71 ln c");
        assert!(id.covariance.is_none());
    }

    #[test]
    fn covariance_is_the_inverse_of_the_reduced_normal_matrix() {
        let j = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 1.0, 0.0, 2.0, 1.0, 1.0, 1.0, 0.0]);
        let n = j.transpose() * &j;
        let s = reduced(&n, 2).unwrap();
        let full = n.clone().try_inverse().unwrap();
        let id = analyse(&s, &[0.0; 2], 0.01);
        let c = id.covariance.unwrap();
        for a in 0..2 {
            for b in 0..2 {
                assert!((c[(a, b)] - 0.01 * full[(a, b)]).abs() < 1e-12);
            }
        }
    }
}
