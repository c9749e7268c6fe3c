//! The per-instance record every engine produces.

/// What one instance's run yields.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    /// Period 1..=10, 0 chaotic (no period ≤ 10), −1 diverged.
    pub label: i8,
    /// Mean θ over the sampled window, rad (the paper's θ0: one-sided orbits have θ0 ≠ 0).
    pub mean_theta: f64,
    /// (max θ − min θ)/2 over the sampled window, rad (the paper's θm).
    pub amplitude: f64,
    /// Largest Lyapunov exponent over the sampled window, 1/s (NaN unless asked for).
    pub lyapunov: f64,
    /// Periods integrated in all (transient and window).
    pub periods: u32,
    /// The state at the end, (θ, ω).
    pub final_state: [f64; 2],
    /// A canonical Poincaré point of the cycle (smallest-θ sample of the last p), (θ, ω).
    pub poincare: [f64; 2],
}
