//! Which engine computes: the backend choice and the engine it builds.
//!
//! `gpu` opens the adapter named by [`EngineChoice::adapter`] (any kind, software included) or else the best
//! adapter there is (hardware first, then Mesa's lavapipe/llvmpipe); every failure is an error.
//! `auto` opens a hardware GPU (or the named adapter) and falls back to the CPU engine when there
//! is none or when the GPU fails during the run, telling the observer ([`Event::GpuChosen`],
//! [`Event::NoGpu`], [`Event::FellBackToCpu`]).

use super::cpu::{CpuEngine, Precision};
use super::gpu::{AdapterChoice, GpuEngine};
use super::{Engine, Progress};
use crate::job::{Job, Plan, Record};
use crate::observe::{Event, Observer};
use anyhow::Result;
use std::ops::Range;
use std::sync::Mutex;

/// The compute backend of a command that integrates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// A hardware GPU when there is one (or the `--adapter` named), else the CPU engine.
    Auto,
    /// The CPU engine (SIMD lanes on all cores; f64 reference or f32).
    Cpu,
    /// The GPU engine (f32 WGSL kernels through wgpu); software adapters allowed.
    Gpu,
}

impl crate::choice::Choice for Backend {
    const ALL: &'static [Self] = &[Backend::Auto, Backend::Cpu, Backend::Gpu];

    fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Backend::Auto => {
                "A hardware GPU when there is one (or the adapter named), else the CPU engine"
            }
            Backend::Cpu => "The CPU engine (SIMD lanes on all cores; f64 reference or f32)",
            Backend::Gpu => {
                "The GPU engine (f32 WGSL kernels through wgpu); software adapters allowed"
            }
        }
    }
}

/// Everything needed to build an engine (recorded in a product's `meta.json` as the engine asked
/// for, beside the one that computed).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EngineChoice {
    /// The backend.
    pub backend: Backend,
    /// CPU precision.
    pub precision: Precision,
    /// CPU threads (`None`: all cores).
    pub threads: Option<usize>,
    /// GPU adapter by index or name (`None`: the best one the backend allows).
    pub adapter: Option<String>,
}

impl EngineChoice {
    /// Refuses a setting the backend ignores: an adapter with the CPU backend, threads with the
    /// GPU backend.
    pub fn check(&self) -> Result<()> {
        if let (Some(a), Backend::Cpu) = (&self.adapter, self.backend) {
            anyhow::bail!(
                "--adapter '{}' names a GPU adapter, which --backend cpu does not use: expected --backend gpu or auto with it",
                crate::text::truncate(a, 40)
            );
        }
        if let (Some(t), Backend::Gpu) = (self.threads, self.backend) {
            anyhow::bail!("--threads {t} sets the CPU engine's threads, which --backend gpu does not use: expected --backend cpu or auto with it");
        }
        Ok(())
    }
}

/// Builds the chosen engine after [`EngineChoice::check`]; what `auto` decided goes to
/// `observer`.
pub fn build(choice: &EngineChoice, observer: &dyn Observer) -> Result<Box<dyn Engine>> {
    choice.check()?;
    let named = choice.adapter.as_deref().map(AdapterChoice::Named);
    match choice.backend {
        Backend::Cpu => Ok(Box::new(CpuEngine::new(choice.precision, choice.threads)?)),
        Backend::Gpu => Ok(Box::new(GpuEngine::new(
            named.unwrap_or(AdapterChoice::Any),
        )?)),
        Backend::Auto => {
            let cpu = CpuEngine::new(choice.precision, choice.threads)?;
            match GpuEngine::new(named.unwrap_or(AdapterChoice::Hardware)) {
                Ok(gpu) => {
                    observer.event(&Event::GpuChosen {
                        engine: &gpu.describe(),
                    });
                    Ok(Box::new(Fallback {
                        gpu,
                        cpu,
                        failed: Mutex::new(None),
                    }))
                }
                Err(e) => {
                    observer.event(&Event::NoGpu {
                        reason: &format!("{e:#}"),
                    });
                    Ok(Box::new(cpu))
                }
            }
        }
    }
}

/// The GPU engine, falling back to the CPU engine for the rest of the job once it fails.
struct Fallback {
    gpu: GpuEngine,
    cpu: CpuEngine,
    failed: Mutex<Option<String>>,
}

impl Fallback {
    fn failure(&self) -> Option<String> {
        self.failed
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }
}

impl Engine for Fallback {
    fn describe(&self) -> String {
        match self.failure() {
            None => self.gpu.describe(),
            Some(e) => format!("{} (after GPU failure: {e})", self.cpu.describe()),
        }
    }

    fn identity(&self) -> serde_json::Value {
        self.gpu.identity()
    }

    fn tile_size(&self) -> usize {
        self.gpu.tile_size()
    }

    fn in_flight(&self) -> usize {
        self.gpu.in_flight()
    }

    fn run(
        &self,
        job: &Job,
        plan: &Plan,
        range: Range<usize>,
        progress: &dyn Progress,
    ) -> Result<Vec<Record>> {
        if self.failure().is_none() {
            match self.gpu.run(job, plan, range.clone(), progress) {
                Ok(records) => return Ok(records),
                Err(e) => {
                    let msg = format!("{e:#}");
                    progress.event(&Event::FellBackToCpu { reason: &msg });
                    *self.failed.lock().unwrap_or_else(|p| p.into_inner()) = Some(msg);
                }
            }
        }
        self.cpu.run(job, plan, range, progress)
    }
}
