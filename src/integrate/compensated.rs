//! Compensated (Kahan) summation of the state's increments.
//!
//! In f32 the rounding of `x + Δx` to the state's precision (about 6e-8 rad per step at |θ| ≈ 1)
//! dominates the error of a long integration; carrying each rounding error in a compensation term
//! and feeding it back into the next increment removes most of it at the cost of three additions.

use super::real::Real;

/// `x + d`, where `comp` holds the rounding error left by the previous additions to `x` (start
/// it at zero); `comp` is updated with this addition's error.
#[inline(always)]
pub fn compensated_add<R: Real>(x: R, d: R, comp: &mut R) -> R {
    let y = d - *comp;
    let t = x + y;
    *comp = (t - x) - y;
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adding 1e-4 a million times to 1 in f32: the plain sum drifts by ~1e-2, the compensated
    /// sum stays within a few ulp of 101.
    #[test]
    fn compensated_sum_keeps_small_increments() {
        let (mut plain, mut kahan, mut comp) = (1.0f32, 1.0f32, 0.0f32);
        for _ in 0..1_000_000 {
            plain += 1e-4;
            kahan = compensated_add(kahan, 1e-4, &mut comp);
        }
        let exact = 1.0 + 1e6 * (1e-4f32 as f64);
        assert!((plain as f64 - exact).abs() > 1e-2, "plain {plain}");
        assert!((kahan as f64 - exact).abs() < 1e-5, "compensated {kahan}");
    }
}
