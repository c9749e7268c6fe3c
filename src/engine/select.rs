//! Which engine computes: the `--backend` choice and the engine it builds.

use super::cpu::{CpuEngine, Precision};
use super::Engine;
use anyhow::Result;

/// The compute backend of a command that integrates.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The CPU engine (SIMD lanes on all cores; f64 reference or f32).
    Cpu,
}

/// Everything needed to build an engine.
#[derive(Clone, Debug)]
pub struct EngineChoice {
    /// The backend.
    pub backend: Backend,
    /// CPU precision.
    pub precision: Precision,
    /// CPU threads (`None`: all cores).
    pub threads: Option<usize>,
}

/// Builds the chosen engine.
pub fn build(choice: &EngineChoice) -> Result<Box<dyn Engine>> {
    match choice.backend {
        Backend::Cpu => Ok(Box::new(CpuEngine::new(choice.precision, choice.threads)?)),
    }
}
