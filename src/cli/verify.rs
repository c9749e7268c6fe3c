//! `magpend verify`: the GPU-vs-CPU cross-check on this machine's GPU (the same code as
//! `tests/gpu_vs_cpu.rs`): per function, short trajectories, and paper-plane maps with their
//! agreement table and confusion matrices.

use super::common::ParamArgs;
use super::parse;
use crate::engine::cpu::{CpuEngine, Precision};
use crate::engine::gpu::verify::{self, check_functions, check_map, check_trajectories, report};
use crate::engine::gpu::{AdapterChoice, GpuEngine};
use crate::job::Transient;
use crate::model::{CurrentKind, TorqueModel};
use anyhow::{bail, Result};
use clap::Args;

/// Arguments of `magpend verify`.
#[derive(Args, Debug)]
pub struct VerifyCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// GPU adapter: an index or part of a name from `magpend devices` (default: the best one).
    #[arg(long, value_name = "NAME|INDEX")]
    adapter: Option<String>,
    /// Cells per axis of each paper-plane map (0: skip the maps).
    #[arg(long, value_name = "N", default_value_t = 48)]
    n: usize,
    /// Most simulated time per map instance, seconds (the maps' shortened plan; the map command's default is 300).
    #[arg(long, value_name = "SECONDS", default_value_t = 120.0, value_parser = parse::positive, allow_negative_numbers = true)]
    max_time: f64,
    /// Most periods per map instance (the map command's default is 3000).
    #[arg(long, value_name = "PERIODS", default_value_t = 600, value_parser = parse::count, allow_negative_numbers = true)]
    max_periods: u32,
    /// Only this torque model's maps (default: both).
    #[arg(long, value_enum)]
    model: Option<TorqueModel>,
    /// Only this current's maps (default: sine and square).
    #[arg(long, value_enum)]
    current: Option<CurrentKind>,
    /// CPU threads of the reference engines, f64 and f32 (default: all cores).
    #[arg(long, value_name = "N", value_parser = parse::count)]
    threads: Option<u32>,
}

impl VerifyCmd {
    /// Runs the checks, prints the table; an error when any check fails.
    pub fn run(&self) -> Result<()> {
        let params = self.params.load()?;
        let gpu = GpuEngine::new(
            self.adapter
                .as_deref()
                .map_or(AdapterChoice::Any, AdapterChoice::Named),
        )?;
        println!("GPU: {}", crate::engine::Engine::describe(&gpu));
        let functions = check_functions(&gpu, &params, 4096, 1)?;
        let trajectories = check_trajectories(&gpu, &params, 64, 3, 2)?;
        let mut maps = Vec::new();
        if self.n > 0 {
            let threads = self.threads.map(|t| t as usize);
            let cpu = CpuEngine::new(Precision::F64, threads)?;
            let cpu32 = CpuEngine::new(Precision::F32, threads)?;
            let mut plan = verify::check_plan();
            if let Transient::Adaptive {
                max_periods,
                max_time,
                ..
            } = &mut plan.transient
            {
                *max_periods = self.max_periods.max(plan.samples);
                *max_time = self.max_time;
            }
            if self.current == Some(CurrentKind::Dc) {
                bail!("--current dc has no forcing period to map: expected sine or square");
            }
            let models = [TorqueModel::Charges, TorqueModel::Fitted];
            let currents = [CurrentKind::Sine, CurrentKind::Square];
            for &model in models
                .iter()
                .filter(|&&m| self.model.is_none_or(|x| x == m))
            {
                for &current in currents
                    .iter()
                    .filter(|&&c| self.current.is_none_or(|x| x == c))
                {
                    eprintln!(
                        "map {} {} ({}x{})...",
                        model.name(),
                        current.name(),
                        self.n,
                        self.n
                    );
                    maps.push(check_map(
                        &gpu, &cpu, &cpu32, &params, model, current, self.n, &plan,
                    )?);
                }
            }
        }
        print!("{}", report(&functions, Some(&trajectories), &maps));
        let bad_functions = functions
            .iter()
            .filter(|f| f.max_rel_err >= verify::FUNCTION_TOLERANCE)
            .count();
        let bad_maps = maps.iter().filter(|m| !m.meets_reachable_targets()).count();
        if bad_functions > 0
            || trajectories.max_theta_err >= verify::TRAJECTORY_TOLERANCE
            || bad_maps > 0
        {
            bail!("the GPU disagrees with the CPU engine ({bad_functions} function groups, {bad_maps} maps, trajectories {:.2e} rad)", trajectories.max_theta_err);
        }
        println!("all checks passed");
        Ok(())
    }
}
