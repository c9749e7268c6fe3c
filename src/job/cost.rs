//! What a job costs, computed before anything is allocated or integrated: steps per period (which
//! must fit the integer clock), periods per instance (transient + window, which must fit the u32
//! period counter), total instance-steps and memory (records, the engines' per-frequency stage
//! tables and sample windows), all in checked integer arithmetic. Every command that integrates
//! checks its job here first; over a limit is an error naming the number and what to reduce.

use super::plan::{Plan, Transient};
use crate::integrate::StepsPerPeriod;

/// Default limit on the instance-steps of one command (about 3 hours at 1e9 instance-steps/s; a
/// 4096 × 4096 map with the default plan needs more: shard it, or raise `--max-steps`).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000_000_000;
/// Most steps per period the integer clock holds (an even u32).
pub const MAX_STEPS_PER_PERIOD: u64 = u32::MAX as u64 - 1;
/// Bytes of a per-frequency stage table per step (three f64 current values).
const TABLE_BYTES_PER_STEP: u64 = 24;
/// Bytes of an instance's window per sample (a sample and the period's statistics).
const WINDOW_BYTES_PER_SAMPLE: u64 = 48;
/// Bytes of one finished record with its share of the output arrays and images.
const RECORD_BYTES: u64 = 200;

/// Why a job is refused before it runs.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CostError {
    /// The step rule asks for more steps per period than the clock holds.
    #[error("f = {} Hz with dt_max = {} s needs {} steps per period; at most {MAX_STEPS_PER_PERIOD} fit the step counter", num(*.f), num(*.dt_max), num(*.steps))]
    StepsPerPeriod {
        /// The frequency, Hz.
        f: f64,
        /// The largest step, s.
        dt_max: f64,
        /// Steps asked for.
        steps: f64,
    },
    /// Transient plus window does not fit the period counter.
    #[error("{transient} transient + {samples} sampled periods = {} periods per instance; at most {} fit the period counter", *.transient + *.samples, u32::MAX)]
    Periods {
        /// Transient periods.
        transient: u64,
        /// Sampled periods.
        samples: u64,
    },
    /// More instance-steps than the limit.
    #[error("the job needs up to {} instance-steps, above the limit of {}", num(*.steps as f64), num(*.limit as f64))]
    TooManySteps {
        /// Instance-steps needed (at most), saturated at u64::MAX.
        steps: u64,
        /// The limit.
        limit: u64,
    },
    /// More memory than the machine has.
    #[error("the job needs about {:.1} GB of memory ({what}) but {:.1} GB is available", *.need as f64 / 1e9, *.available as f64 / 1e9)]
    TooMuchMemory {
        /// The largest part of the need.
        what: &'static str,
        /// Bytes needed.
        need: u64,
        /// Bytes available.
        available: u64,
    },
}

fn num(v: f64) -> String {
    crate::text::num(v)
}

/// Steps per period at `f`, refused when the clock cannot hold them (instead of clamping, which
/// would silently use a larger step than `dt_max`).
pub fn steps_per_period(f: f64, dt_max: f64, min_steps: u32) -> Result<StepsPerPeriod, CostError> {
    let by_step = (1.0 / (f * dt_max)).ceil();
    if !by_step.is_finite() || by_step > MAX_STEPS_PER_PERIOD as f64 || f <= 0.0 || f.is_nan() {
        return Err(CostError::StepsPerPeriod {
            f,
            dt_max,
            steps: by_step,
        });
    }
    Ok(StepsPerPeriod::for_frequency(f, dt_max, min_steps))
}

/// Periods one instance at `f` integrates at most (transient and window), checked against the
/// u32 period counter.
pub fn periods_at(plan: &Plan, f: f64) -> Result<u64, CostError> {
    let samples = plan.samples as u64;
    match plan.transient {
        Transient::Fixed { periods } => {
            let total = periods as u64 + samples;
            if total > u32::MAX as u64 {
                return Err(CostError::Periods {
                    transient: periods as u64,
                    samples,
                });
            }
            Ok(total)
        }
        Transient::Adaptive { .. } => Ok(plan.schedule(f).last as u64),
    }
}

/// What a job costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cost {
    /// Instance-steps at most (every instance running to its last period).
    pub steps: u64,
    /// Bytes of memory at most.
    pub memory: u64,
    /// What most of the memory is for.
    pub memory_for: &'static str,
}

/// What a job may cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most instance-steps.
    pub max_steps: u64,
    /// Most bytes of memory (`None`: unknown, not checked).
    pub memory: Option<u64>,
}

impl Limits {
    /// `max_steps` and the memory this machine has available now.
    pub fn machine(max_steps: u64) -> Self {
        Limits {
            max_steps,
            memory: available_memory(),
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits::machine(DEFAULT_MAX_STEPS)
    }
}

/// Memory the machine has available, bytes (Linux `MemAvailable`; `None` elsewhere).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    line.split_whitespace()
        .nth(1)?
        .parse::<u64>()
        .ok()
        .map(|kb| kb.saturating_mul(1024))
}

/// The cost of `groups`, each `(f, instances at f)`, run under `plan` with `in_flight` instances
/// integrated at once (an engine's concurrency: threads × lanes, or a GPU tile) and `kept` records
/// held until the outputs are written.
pub fn estimate(
    plan: &Plan,
    groups: &[(f64, u64)],
    in_flight: u64,
    kept: u64,
) -> Result<Cost, CostError> {
    let mut steps: u128 = 0;
    let mut widest: u64 = 0;
    // A frequency <= 0 is the product's to refuse (it has no period), not a cost.
    for &(f, count) in groups.iter().filter(|g| g.0 > 0.0) {
        let n = steps_per_period(f, plan.dt_max, plan.min_steps)?.get() as u64;
        let periods = periods_at(plan, f)?;
        steps += count as u128 * periods as u128 * n as u128;
        widest = widest.max(n);
    }
    let lyapunov = if plan.lyapunov { 2 } else { 1 };
    let in_flight = in_flight.max(1);
    let frequencies_at_once = (groups.len() as u64).clamp(1, in_flight);
    let parts = [
        (
            "stage tables",
            frequencies_at_once as u128 * widest as u128 * TABLE_BYTES_PER_STEP as u128,
        ),
        (
            "sample windows",
            in_flight as u128 * plan.samples as u128 * WINDOW_BYTES_PER_SAMPLE as u128 * lyapunov,
        ),
        ("records", kept as u128 * RECORD_BYTES as u128),
    ];
    let memory: u128 = parts.iter().map(|p| p.1).sum();
    let memory_for = parts.iter().max_by_key(|p| p.1).map_or("records", |p| p.0);
    Ok(Cost {
        steps: u64::try_from(steps).unwrap_or(u64::MAX),
        memory: u64::try_from(memory).unwrap_or(u64::MAX),
        memory_for,
    })
}

impl Cost {
    /// Refuses a cost over `limits`.
    pub fn check(&self, limits: &Limits) -> Result<(), CostError> {
        if self.steps > limits.max_steps {
            return Err(CostError::TooManySteps {
                steps: self.steps,
                limit: limits.max_steps,
            });
        }
        match limits.memory {
            Some(available) if self.memory > available => Err(CostError::TooMuchMemory {
                what: self.memory_for,
                need: self.memory,
                available,
            }),
            _ => Ok(()),
        }
    }
}

/// [`estimate`] then [`Cost::check`].
pub fn check(
    plan: &Plan,
    groups: &[(f64, u64)],
    in_flight: u64,
    kept: u64,
    limits: &Limits,
) -> Result<Cost, CostError> {
    let cost = estimate(plan, groups, in_flight, kept)?;
    cost.check(limits)?;
    Ok(cost)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(transient: u32, samples: u32) -> Plan {
        Plan {
            transient: Transient::Fixed { periods: transient },
            samples,
            ..Plan::default()
        }
    }

    #[test]
    fn counts_steps_and_refuses_what_does_not_fit() {
        let plan = fixed(20, 20);
        // 3.2 Hz: N = 1250; 40 periods; 10 instances.
        let c = estimate(&plan, &[(3.2, 10)], 1, 10).unwrap();
        assert_eq!(c.steps, 10 * 40 * 1250);
        let err = estimate(&fixed(u32::MAX, 20), &[(3.2, 1)], 1, 1).unwrap_err();
        assert!(matches!(err, CostError::Periods { .. }), "{err}");
        let err = estimate(&plan, &[(1e-10, 1)], 1, 1).unwrap_err();
        assert!(err.to_string().contains("4e13 steps per period"), "{err}");
        let limits = Limits {
            max_steps: 1000,
            memory: Some(1 << 30),
        };
        let err = check(&plan, &[(3.2, 10)], 1, 10, &limits).unwrap_err();
        assert_eq!(
            err.to_string(),
            "the job needs up to 500000 instance-steps, above the limit of 1000"
        );
        let huge = fixed(20, u32::MAX - 20);
        let err = check(
            &huge,
            &[(3.2, 1)],
            64,
            1,
            &Limits {
                max_steps: u64::MAX,
                ..limits
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                CostError::TooMuchMemory {
                    what: "sample windows",
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn min_steps_at_the_top_of_the_counter_needs_a_huge_table() {
        let plan = Plan {
            min_steps: u32::MAX,
            ..fixed(20, 20)
        };
        let c = estimate(&plan, &[(3.2, 1)], 16, 1).unwrap();
        assert!(
            c.memory > 100_000_000_000 && c.memory_for == "stage tables",
            "{c:?}"
        );
    }
}
