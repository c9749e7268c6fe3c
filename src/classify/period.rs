//! Period detection on stroboscopic samples x_n = (θ(nT), ω(nT)).

/// The largest period reported; anything longer counts as chaos (the paper folds period > 10 into chaos).
pub const MAX_PERIOD: usize = 10;

/// Label of an instance with no period p ≤ 10.
pub const CHAOTIC: i8 = 0;
/// Label of an instance whose state became non-finite or left the sane bound.
pub const DIVERGED: i8 = -1;

/// Absolute tolerances for "the same stroboscopic point".
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerance {
    /// On θ, rad.
    pub theta: f64,
    /// On ω, rad/s.
    pub omega: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            theta: 1e-4,
            omega: 1e-3,
        }
    }
}

/// The smallest p in 1..=10 such that every sampled x_n and x_{n+p} agree within `tol`
/// (θ and ω separately); `None` when no such p exists or there are fewer than `2p` samples for it.
///
/// `samples` are chronological. The test is pair by pair at lag p, so a drift slower than the
/// tolerance per period passes it: such an orbit is converging onto the cycle it is labelled with.
pub fn detect_period(samples: &[[f64; 2]], tol: Tolerance) -> Option<u8> {
    (1..=MAX_PERIOD).find_map(|p| {
        if samples.len() < 2 * p {
            return None;
        }
        let periodic = samples.windows(p + 1).all(|w| {
            (w[p][0] - w[0][0]).abs() < tol.theta && (w[p][1] - w[0][1]).abs() < tol.omega
        });
        periodic.then_some(p as u8)
    })
}

/// The canonical point of a p-cycle: the sample with the smallest θ among the last p (ties by ω),
/// the same whatever the phase at which the cycle was sampled.
pub fn canonical_point(samples: &[[f64; 2]], p: usize) -> [f64; 2] {
    let p = p.max(1).min(samples.len());
    samples[samples.len() - p..]
        .iter()
        .copied()
        .min_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])))
        .unwrap_or([f64::NAN; 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn needs_two_full_cycles() {
        let s = [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]];
        assert_eq!(detect_period(&s, Tolerance::default()), None);
    }
}
