//! Arguments shared by the commands: parameter set, the point or the plane of (f, I_m), model,
//! current, step size, plan and engine. Each turns into the library's values; the checks are the
//! library's ([`crate::products::driver`]), so the CLI, the explorer and Python refuse alike.

use super::parse;
use super::progress::Lines;
use crate::classify::Tolerance;
use crate::engine::cpu::Precision;
use crate::engine::select::{self, Backend, EngineChoice};
use crate::engine::Engine;
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::integrate::StepsPerPeriod;
use crate::job::plan::{self, Plan, Transient};
use crate::job::{flags, AxisSpec};
use crate::model::{Current, CurrentKind, Params, TorqueModel};
use crate::products::driver;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// The parameter set: Table 1 unless `--params` names a TOML file.
#[derive(Args, Debug, Clone)]
pub struct ParamArgs {
    /// Parameter set as TOML (see assets/params/paper.toml); default: the paper's Table 1.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

impl ParamArgs {
    /// Loads the set.
    pub fn load(&self) -> Result<Params> {
        Ok(match &self.params {
            Some(path) => Params::from_file(path)?,
            None => Params::paper(),
        })
    }
}

/// The point (f, I_m) of a command at one point of the plane: one declaration and one set of
/// defaults ([`crate::job::DEFAULT_F`], [`crate::job::DEFAULT_IM`]; `basins` keeps 0.17 A, the
/// current of the paper's Fig 20b basins, through `mut_arg`).
#[derive(Args, Debug, Clone)]
pub struct PointArgs {
    /// Forcing frequency f, Hz (> 0).
    #[arg(long = "f", value_name = "HZ", default_value_t = crate::job::DEFAULT_F, value_parser = parse::positive, allow_negative_numbers = true)]
    pub f: f64,
    /// Current amplitude I_m, amperes (for `--current dc`, the constant current).
    #[arg(long = "im", value_name = "AMPS", default_value_t = crate::job::DEFAULT_IM, value_parser = parse::finite, allow_negative_numbers = true)]
    pub im: f64,
}

/// The (f, I_m) plane of a map: two axes of cells, by default the paper plane of Figs 16/17
/// ([`crate::job::DEFAULT_F_AXIS`], [`crate::job::DEFAULT_IM_AXIS`]).
#[derive(Args, Debug, Clone)]
pub struct PlaneArgs {
    /// Frequency axis MIN:MAX:N in Hz (N cells, values at cell centres).
    #[arg(long = "f", value_name = "MIN:MAX:N", default_value_t = crate::job::DEFAULT_F_AXIS, value_parser = parse::axis)]
    pub f: AxisSpec,
    /// Current amplitude axis MIN:MAX:N in A (N cells, values at cell centres).
    #[arg(long = "im", value_name = "MIN:MAX:N", default_value_t = crate::job::DEFAULT_IM_AXIS, value_parser = parse::axis, allow_hyphen_values = true)]
    pub im: AxisSpec,
}

/// Model, current waveform and step size.
#[derive(Args, Debug, Clone)]
pub struct DynamicsArgs {
    /// Torque model.
    #[arg(long = flags::MODEL, value_parser = parse::choice::<TorqueModel>(), default_value = "charges")]
    pub model: TorqueModel,
    /// Coil current: `sine` (I_m sin 2πft), `square` (I_m for the first D of each period, else 0),
    /// `dc` (constant I_m).
    #[arg(long = flags::CURRENT, value_parser = parse::choice::<CurrentKind>(), default_value = "sine")]
    pub current: CurrentKind,
    /// Duty D of the square current, a fraction in (0, 1); 0.5 is the paper's I_m/2 [1 + sign(sin 2πft)].
    #[arg(long = flags::DUTY, value_name = "D", default_value_t = 0.5, value_parser = parse::duty, allow_negative_numbers = true)]
    pub duty: f64,
    /// Largest RK4 step, seconds: N = max(MIN_STEPS, ⌈T/DT⌉) steps per period, rounded up to even.
    #[arg(long = flags::DT_MAX, value_name = "SECONDS", default_value_t = DEFAULT_DT_MAX, value_parser = parse::positive, allow_negative_numbers = true)]
    pub dt_max: f64,
    /// Least number of RK4 steps per forcing period.
    #[arg(long = flags::MIN_STEPS, value_name = "STEPS", default_value_t = DEFAULT_MIN_STEPS, value_parser = parse::count, allow_negative_numbers = true)]
    pub min_steps: u32,
}

impl DynamicsArgs {
    /// The current with amplitude `amplitude` (A).
    pub fn current(&self, amplitude: f64) -> Current {
        Current {
            kind: self.current,
            amplitude,
            duty: self.duty,
        }
    }

    /// Refuses a duty with a current that has none ([`driver::check_duty`]).
    pub fn check(&self) -> Result<()> {
        Ok(driver::check_duty(self.current, self.duty)?)
    }

    /// Steps per period at forcing frequency `f` (Hz), refused when the step counter cannot
    /// hold them (or the flags are inconsistent, see [`DynamicsArgs::check`]).
    pub fn steps(&self, f: f64) -> Result<StepsPerPeriod> {
        self.check()?;
        Ok(driver::steps_per_period(f, self.dt_max, self.min_steps)?)
    }
}

/// How every instance is integrated and classified (the Plan).
#[derive(Args, Debug, Clone)]
pub struct PlanArgs {
    /// Adaptive transient: least number of periods before the first period test (it wins over
    /// --max-time below f = min-periods / max-time, which is said on stderr).
    #[arg(long = flags::MIN_PERIODS, value_name = "PERIODS", default_value_t = plan::DEFAULT_MIN_PERIODS, value_parser = parse::count, allow_negative_numbers = true, conflicts_with = "transient")]
    pub min_periods: u32,
    /// Adaptive transient: most periods (also bounded by --max-time).
    #[arg(long = flags::MAX_PERIODS, value_name = "PERIODS", default_value_t = plan::DEFAULT_MAX_PERIODS, value_parser = parse::count, allow_negative_numbers = true, conflicts_with = "transient")]
    pub max_periods: u32,
    /// Adaptive transient: most simulated time per instance, seconds (periodic orbits here contract
    /// at 0.15–0.25 1/s: settling to 1e-4 rad takes some 60–100 s whatever f is).
    #[arg(long = flags::MAX_TIME, value_name = "SECONDS", default_value_t = plan::DEFAULT_MAX_TIME, value_parser = parse::positive, allow_negative_numbers = true, conflicts_with = "transient")]
    pub max_time: f64,
    /// Adaptive transient: periods between period tests.
    #[arg(long = flags::CHECK_EVERY, value_name = "PERIODS", default_value_t = plan::DEFAULT_CHECK_EVERY, value_parser = parse::count, allow_negative_numbers = true, conflicts_with = "transient")]
    pub check_every: u32,
    /// Fixed transient of this many periods instead of the adaptive one (then --samples periods are sampled).
    #[arg(long = flags::TRANSIENT, value_name = "PERIODS", value_parser = parse::periods, allow_negative_numbers = true)]
    pub transient: Option<u64>,
    /// Stroboscopic samples S in the window that is classified (also the window of mean θ, θm, λ);
    /// periods up to S/2 can be detected, so S < 20 is only for quick looks and scale checks.
    #[arg(long = flags::SAMPLES, value_name = "S", default_value_t = plan::DEFAULT_SAMPLES, value_parser = parse::count, allow_negative_numbers = true)]
    pub samples: u32,
    /// Period test tolerance on θ, rad.
    #[arg(long = flags::TOL_THETA, value_name = "RAD", default_value_t = 1e-4, value_parser = parse::positive, allow_negative_numbers = true)]
    pub tol_theta: f64,
    /// Period test tolerance on ω, rad/s.
    #[arg(long = flags::TOL_OMEGA, value_name = "RAD_PER_S", default_value_t = 1e-3, value_parser = parse::positive, allow_negative_numbers = true)]
    pub tol_omega: f64,
    /// Also compute the largest Lyapunov exponent (1/s) of every instance.
    #[arg(long = flags::LYAPUNOV)]
    pub lyapunov: bool,
    /// Refuse a job of more instance-steps than this (one RK4 step of one instance; counted
    /// before the run with every instance running to its last period).
    #[arg(long, value_name = "STEPS", default_value = "1e13", value_parser = parse::big_count)]
    pub max_steps: u64,
}

impl PlanArgs {
    /// Warns on stderr when the adaptive transient's --min-periods outlast its --max-time at the
    /// lowest forcing frequency `f_min` of the job, Hz: there --max-time cannot hold and
    /// --min-periods wins (the documented rule). Not refused: maps over a wide f range with a short
    /// --max-time are a documented use; the defaults' own overlap below 1/3 Hz is not repeated.
    pub fn check_time(&self, f_min: f64) {
        let defaults = self.min_periods == plan::DEFAULT_MIN_PERIODS
            && self.max_time == plan::DEFAULT_MAX_TIME;
        let lasts = self.min_periods as f64 / f_min;
        if self.transient.is_none() && !defaults && lasts > self.max_time {
            eprintln!(
                "warning: --min-periods {} at f = {:.4} Hz last {:.0} s, above --max-time {} s: below f = {:.4} Hz cells run --min-periods periods (lower --min-periods for --max-time to hold)",
                self.min_periods,
                f_min,
                lasts,
                crate::text::num(self.max_time),
                self.min_periods as f64 / self.max_time
            );
        }
    }

    /// The Plan, with the step settings of `dynamics`; a plan that cannot classify is refused
    /// ([`driver::check_plan`]), a window too short for periods up to 10 is warned about.
    pub fn plan(&self, dynamics: &DynamicsArgs) -> Result<Plan> {
        let plan = self.build(dynamics)?;
        driver::check_plan(&plan)?;
        if self.samples < 2 * crate::classify::MAX_PERIOD as u32 {
            eprintln!(
                "warning: --samples {}: periods above {} cannot be detected and count as chaotic",
                self.samples,
                self.samples / 2
            );
        }
        Ok(plan)
    }

    /// The Plan these flags give (unchecked).
    fn build(&self, dynamics: &DynamicsArgs) -> Result<Plan> {
        let transient = match self.transient {
            Some(p) => Transient::Fixed {
                periods: u32::try_from(p).map_err(|_| {
                    anyhow::anyhow!(
                        "--transient {p} is too large: expected at most {}",
                        u32::MAX
                    )
                })?,
            },
            None => Transient::Adaptive {
                min_periods: self.min_periods,
                max_periods: self.max_periods,
                max_time: self.max_time,
                check_every: self.check_every,
            },
        };
        Ok(Plan {
            dt_max: dynamics.dt_max,
            min_steps: dynamics.min_steps,
            transient,
            samples: self.samples,
            tol: Tolerance {
                theta: self.tol_theta,
                omega: self.tol_omega,
            },
            lyapunov: self.lyapunov,
        })
    }
}

/// Which engine computes, and how.
#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Compute backend: `cpu`; `gpu` (f32 WGSL kernels through wgpu, any adapter, software
    /// included; errors are fatal); `auto` (a hardware GPU if there is one, else the CPU engine,
    /// said on stderr).
    #[arg(long, value_parser = parse::choice::<Backend>(), default_value = "cpu")]
    pub backend: Backend,
    /// GPU adapter for `--backend gpu|auto`: an index or part of a name from `magpend devices`
    /// (naming a software adapter such as lavapipe lets `auto` use it).
    #[arg(long, value_name = "NAME|INDEX")]
    pub adapter: Option<String>,
    /// CPU engine precision: f64 (reference) or f32 (the GPU's twin).
    #[arg(long, value_parser = parse::choice::<Precision>(), default_value = "f64")]
    pub precision: Precision,
    /// CPU threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = parse::count)]
    pub threads: Option<u32>,
    /// Print nothing on stderr (no progress bar).
    #[arg(long)]
    pub quiet: bool,
}

impl EngineArgs {
    /// Builds the engine (what `auto` decided is said on stderr); settings the backend ignores
    /// are refused ([`EngineChoice::check`]).
    pub fn engine(&self) -> Result<Box<dyn Engine>> {
        select::build(&self.choice(), &Lines)
    }

    /// The choice these flags make.
    pub fn choice(&self) -> EngineChoice {
        EngineChoice {
            backend: self.backend,
            precision: self.precision,
            threads: self.threads.map(|t| t as usize),
            adapter: self.adapter.clone(),
        }
    }
}

/// Tiles, resume and shards of a long run.
#[derive(Args, Debug, Clone)]
pub struct TileArgs {
    /// Continue the run in --out (re-running the same command does so too); refuse if there is none.
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard I of N (tiles I, I+N, ...); assemble the shards with `magpend merge`.
    #[arg(long, value_name = "I/N", default_value = "0/1", value_parser = crate::job::tiles::Shard::parse)]
    pub shard: crate::job::tiles::Shard,
    /// Cells per tile, the unit of checkpointing (default: chosen by the engine).
    #[arg(long, value_name = "CELLS", value_parser = parse::count)]
    pub tile: Option<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// The physics and plan flags of a command.
    #[derive(Parser, Debug)]
    struct Flags {
        #[command(flatten)]
        dynamics: DynamicsArgs,
        #[command(flatten)]
        plan: PlanArgs,
    }

    #[test]
    fn the_flags_written_for_a_plan_parse_back_to_it() {
        let adaptive = Plan {
            dt_max: 1.25e-4,
            min_steps: 512,
            transient: Transient::Adaptive {
                min_periods: 40,
                max_periods: 900,
                max_time: 123.5,
                check_every: 3,
            },
            samples: 48,
            tol: Tolerance {
                theta: 3e-5,
                omega: 2.5e-4,
            },
            lyapunov: true,
        };
        let fixed = Plan {
            transient: Transient::Fixed { periods: 250 },
            lyapunov: false,
            ..adaptive
        };
        for plan in [Plan::default(), adaptive, fixed] {
            let words = flags::physics(TorqueModel::Fitted, CurrentKind::Square, 0.3)
                .into_iter()
                .chain(flags::steps(&plan))
                .chain(flags::plan(&plan))
                .flat_map(|(name, value)| std::iter::once(format!("--{name}")).chain(value));
            let parsed = Flags::try_parse_from(std::iter::once("magpend".to_string()).chain(words))
                .unwrap_or_else(|e| panic!("{plan:?}: {e}"));
            assert_eq!(parsed.plan.plan(&parsed.dynamics).unwrap(), plan);
            assert_eq!(
                (
                    parsed.dynamics.model,
                    parsed.dynamics.current,
                    parsed.dynamics.duty
                ),
                (TorqueModel::Fitted, CurrentKind::Square, 0.3)
            );
        }
    }
}
