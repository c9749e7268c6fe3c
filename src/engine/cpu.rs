//! The CPU engine: instances of one forcing frequency integrated as SIMD lanes
//! (`Lanes<f64, 8>` or `Lanes<f32, 32>`), lanes refilled as instances finish, groups spread over
//! cores by rayon. Every instance's arithmetic is independent of its lane, group and thread, so
//! results are bit-identical whatever the thread count.

use super::{Engine, Progress};
use crate::classify::lyapunov::{renormalise, INITIAL_TANGENT};
use crate::classify::{PeriodStats, Window};
use crate::integrate::{compensated_add, rk4_increment, Lanes, Real};
use crate::job::{Job, Plan};
use crate::model::field::Forced;
use crate::model::{Coeffs, Current, TorqueLaw};
use crate::record::{Record, OMEGA_BOUND, THETA_BOUND};
use crate::with_torque_law;
use anyhow::Result;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::ops::Range;

/// Floating-point precision of the CPU engine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// Double precision: the reference.
    F64,
    /// Single precision: the GPU shaders' twin.
    F32,
}

impl crate::choice::Choice for Precision {
    const ALL: &'static [Self] = &[Precision::F64, Precision::F32];

    fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Precision::F64 => "Double precision: the reference",
            Precision::F32 => "Single precision: the GPU shaders' twin",
        }
    }
}

/// The CPU engine with its thread pool.
pub struct CpuEngine {
    precision: Precision,
    pool: rayon::ThreadPool,
}

impl CpuEngine {
    /// An engine of `precision` on `threads` threads (`None`: all cores); more than
    /// [`max_threads`] are refused (they would only queue behind each other).
    pub fn new(precision: Precision, threads: Option<usize>) -> Result<Self> {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = threads {
            let most = max_threads();
            if t == 0 || t > most {
                anyhow::bail!(
                    "--threads {t}: expected 1 to {most} (four per core of this machine, at least 16)"
                );
            }
            b = b.num_threads(t);
        }
        Ok(CpuEngine {
            precision,
            pool: b.build()?,
        })
    }
}

/// The most threads a CPU engine takes: four per core, and at least 16.
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (4 * cores).max(16)
}

/// Instances per lane group (refill material for lanes whose instance finished).
const GROUP_LANES_FACTOR: usize = 32;

/// Lanes of the f64 engine: one AVX-512 register.
const F64_LANES: usize = 8;
/// Lanes of the f32 engine: two AVX-512 registers. Each step is one long dependency chain
/// (sincos → torque → division → square root per stage); two independent chains per thread
/// hide its latency (1.5× over 16 lanes in f32, measured), while f64 gained nothing from 16
/// (docs/guide/explanation/performance.md).
const F32_LANES: usize = 32;

/// Lanes per group of `precision`.
fn lanes_of(precision: Precision) -> usize {
    match precision {
        Precision::F64 => F64_LANES,
        Precision::F32 => F32_LANES,
    }
}

impl Engine for CpuEngine {
    fn describe(&self) -> String {
        format!(
            "cpu {:?} ({} threads, {})",
            self.precision,
            self.pool.current_num_threads(),
            simd_level()
        )
        .to_lowercase()
    }

    fn identity(&self) -> serde_json::Value {
        serde_json::json!({"backend": "cpu", "precision": self.precision})
    }

    fn tile_size(&self) -> usize {
        // Two lane groups per thread: enough to keep every core busy, small enough that a tile of
        // the default plan is done in seconds (tiles are the checkpoint unit).
        let lanes = lanes_of(self.precision);
        2 * self.pool.current_num_threads() * GROUP_LANES_FACTOR * lanes
    }

    fn run(
        &self,
        job: &Job,
        plan: &Plan,
        range: Range<usize>,
        progress: &dyn Progress,
    ) -> Result<Vec<Record>> {
        let lanes = lanes_of(self.precision);
        // Group by frequency (bit pattern: f > 0 orders numerically), then cut into chunks.
        let mut by_f: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
        for i in range.clone() {
            by_f.entry(job.instances[i].f.to_bits())
                .or_default()
                .push(i);
        }
        let chunk = lanes * GROUP_LANES_FACTOR;
        let tasks: Vec<(f64, &[usize])> = by_f
            .iter()
            .flat_map(|(&bits, idx)| idx.chunks(chunk).map(move |c| (f64::from_bits(bits), c)))
            .collect();
        let results: Vec<Vec<(usize, Record)>> = self.pool.install(|| {
            tasks
                .par_iter()
                .map(|&(f, idx)| run_group(self.precision, job, plan, f, idx, progress))
                .collect()
        });
        let mut out = vec![None; range.len()];
        for (i, r) in results.into_iter().flatten() {
            out[i - range.start] = Some(r);
        }
        Ok(out
            .into_iter()
            .map(|r| r.expect("every instance ran"))
            .collect())
    }
}

/// The SIMD instruction set the kernels are compiled for at run time.
fn simd_level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            return "avx512";
        }
        if std::is_x86_feature_detected!("avx2") {
            return "avx2";
        }
    }
    "baseline simd"
}

/// Per-lane access to a lane vector, in f64.
pub trait LaneVec: Real {
    /// Number of lanes.
    const WIDTH: usize;
    /// Whether (θ, ω) are summed with compensation (f32, like the shaders; the f64 reference adds
    /// plainly).
    const COMPENSATED: bool;
    /// Lane `i` as f64.
    fn get(&self, i: usize) -> f64;
    /// Sets lane `i`.
    fn set(&mut self, i: usize, v: f64);
    /// Lane-wise minimum.
    fn min(self, o: Self) -> Self;
    /// Lane-wise maximum.
    fn max(self, o: Self) -> Self;
}

macro_rules! lane_vec {
    ($t:ty, $comp:expr) => {
        impl<const W: usize> LaneVec for Lanes<$t, W> {
            const WIDTH: usize = W;
            const COMPENSATED: bool = $comp;
            #[inline(always)]
            fn get(&self, i: usize) -> f64 {
                self.0[i] as f64
            }
            #[inline(always)]
            fn set(&mut self, i: usize, v: f64) {
                self.0[i] = v as $t;
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..W {
                    r[i] = if o.0[i] < r[i] { o.0[i] } else { r[i] };
                }
                Lanes(r)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..W {
                    r[i] = if o.0[i] > r[i] { o.0[i] } else { r[i] };
                }
                Lanes(r)
            }
        }
    };
}
lane_vec!(f64, false);
lane_vec!(f32, true);

fn run_group(
    precision: Precision,
    job: &Job,
    plan: &Plan,
    f: f64,
    idx: &[usize],
    progress: &dyn Progress,
) -> Vec<(usize, Record)> {
    let args = GroupArgs {
        job,
        plan,
        f,
        idx,
        progress,
    };
    with_torque_law!(job.model, L => match (precision, plan.lyapunov) {
        (Precision::F64, false) => dispatch::<Lanes<f64, F64_LANES>, L, false>(&args),
        (Precision::F64, true) => dispatch::<Lanes<f64, F64_LANES>, L, true>(&args),
        (Precision::F32, false) => dispatch::<Lanes<f32, F32_LANES>, L, false>(&args),
        (Precision::F32, true) => dispatch::<Lanes<f32, F32_LANES>, L, true>(&args),
    })
}

struct GroupArgs<'a> {
    job: &'a Job,
    plan: &'a Plan,
    f: f64,
    idx: &'a [usize],
    progress: &'a dyn Progress,
}

fn dispatch<V: LaneVec, L: TorqueLaw, const LYAP: bool>(a: &GroupArgs) -> Vec<(usize, Record)> {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { group_avx512::<V, L, LYAP>(a) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { group_avx2::<V, L, LYAP>(a) };
        }
    }
    group::<V, L, LYAP>(a)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn group_avx512<V: LaneVec, L: TorqueLaw, const LYAP: bool>(
    a: &GroupArgs,
) -> Vec<(usize, Record)> {
    group::<V, L, LYAP>(a)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn group_avx2<V: LaneVec, L: TorqueLaw, const LYAP: bool>(
    a: &GroupArgs,
) -> Vec<(usize, Record)> {
    group::<V, L, LYAP>(a)
}

/// Runs the engine's lane loop with lane type `V` on this thread over the instances `idx` of `job`
/// (all at frequency `f`): what one rayon task of [`CpuEngine::run`] does, open to other lane
/// types (the operation count of [`crate::roofline`] runs it on a counting type).
pub fn run_lanes<V: LaneVec, L: TorqueLaw, const LYAP: bool>(
    job: &Job,
    plan: &Plan,
    f: f64,
    idx: &[usize],
    progress: &dyn Progress,
) -> Vec<(usize, Record)> {
    group::<V, L, LYAP>(&GroupArgs {
        job,
        plan,
        f,
        idx,
        progress,
    })
}

/// The state of one lane's instance besides its (θ, ω) in the lane vectors.
struct Slot {
    instance: usize,
    periods: u32,
    window: Window,
    tangent: [f64; 2],
}

/// Integrates the instances `a.idx` (all at frequency `a.f`) through the lanes of `V`.
#[inline(always)]
fn group<V: LaneVec, L: TorqueLaw, const LYAP: bool>(a: &GroupArgs) -> Vec<(usize, Record)> {
    let (job, plan) = (a.job, a.plan);
    let steps = plan.steps(a.f);
    let n = steps.get();
    let h = V::from_f64(steps.step(a.f));
    let period_s = 1.0 / a.f;
    let schedule = plan.schedule(a.f);
    let co = Coeffs::<V>::new(&job.params);
    // Unit current at the three stages of every step, shared by all lanes.
    let unit = Current {
        kind: job.current,
        amplitude: 1.0,
        duty: job.duty,
    };
    let table: Vec<[f64; 3]> = (0..n).map(|k| unit.stage_values(k, n)).collect();

    let w = V::WIDTH;
    let mut x = [V::from_f64(0.0); 4];
    let mut comp = [V::from_f64(0.0); 2];
    let mut amp = V::from_f64(0.0);
    let mut slots: Vec<Option<Slot>> = (0..w).map(|_| None).collect();
    let mut next = 0;
    let mut out = Vec::with_capacity(a.idx.len());
    let load = |lane: usize,
                x: &mut [V; 4],
                comp: &mut [V; 2],
                amp: &mut V,
                slots: &mut Vec<Option<Slot>>,
                next: &mut usize| {
        if *next < a.idx.len() {
            let i = a.idx[*next];
            *next += 1;
            let inst = job.instances[i];
            x[0].set(lane, inst.ic[0]);
            x[1].set(lane, inst.ic[1]);
            x[2].set(lane, INITIAL_TANGENT[0]);
            x[3].set(lane, INITIAL_TANGENT[1]);
            comp[0].set(lane, 0.0);
            comp[1].set(lane, 0.0);
            amp.set(lane, inst.amplitude);
            let window = match slots[lane].take() {
                Some(mut s) => {
                    s.window.clear();
                    s.window
                }
                None => Window::new(plan.samples as usize),
            };
            slots[lane] = Some(Slot {
                instance: i,
                periods: 0,
                window,
                tangent: INITIAL_TANGENT,
            });
        } else {
            slots[lane] = None;
            for v in x.iter_mut().chain(comp.iter_mut()) {
                v.set(lane, 0.0);
            }
            amp.set(lane, 0.0);
        }
    };
    for lane in 0..w {
        load(lane, &mut x, &mut comp, &mut amp, &mut slots, &mut next);
    }
    let inv_n = V::from_f64(1.0 / n as f64);
    while slots.iter().any(Option::is_some) {
        let mut lo = x[0];
        let mut hi = x[0];
        let mut sum = V::from_f64(0.0);
        for row in &table {
            let i0 = amp * V::from_f64(row[0]);
            let i1 = amp * V::from_f64(row[1]);
            let i2 = amp * V::from_f64(row[2]);
            lo = lo.min(x[0]);
            hi = hi.max(x[0]);
            sum += x[0];
            let field = Forced::<V, L>::new(&co, [i0, i1, i2]);
            let d = if LYAP {
                rk4_increment(&x, h, &field)
            } else {
                let d = rk4_increment(&[x[0], x[1]], h, &field);
                [d[0], d[1], V::from_f64(0.0), V::from_f64(0.0)]
            };
            if V::COMPENSATED {
                x[0] = compensated_add(x[0], d[0], &mut comp[0]);
                x[1] = compensated_add(x[1], d[1], &mut comp[1]);
            } else {
                x[0] += d[0];
                x[1] += d[1];
            }
            if LYAP {
                x[2] += d[2];
                x[3] += d[3];
            }
        }
        let mean = sum * inv_n;
        for lane in 0..w {
            let Some(slot) = slots[lane].as_mut() else {
                continue;
            };
            slot.periods += 1;
            let state = [x[0].get(lane), x[1].get(lane)];
            let diverged = !(state[0].abs() <= THETA_BOUND && state[1].abs() <= OMEGA_BOUND);
            let log_growth = if LYAP {
                slot.tangent = [x[2].get(lane), x[3].get(lane)];
                let g = renormalise(&mut slot.tangent);
                x[2].set(lane, slot.tangent[0]);
                x[3].set(lane, slot.tangent[1]);
                g
            } else {
                0.0
            };
            slot.window.push(
                state,
                PeriodStats {
                    min: lo.get(lane),
                    max: hi.get(lane),
                    mean: mean.get(lane),
                    log_growth,
                },
            );
            let p = slot.periods;
            let stop = diverged
                || p >= schedule.last
                || (Plan::is_check(&schedule, p)
                    && slot.window.is_full()
                    && slot.window.settled(plan.tol).is_some());
            if stop {
                let record = slot
                    .window
                    .record(plan.tol, p, period_s, state, diverged, LYAP);
                out.push((slot.instance, record));
                a.progress.done(1, p as u64 * n as u64);
                load(lane, &mut x, &mut comp, &mut amp, &mut slots, &mut next);
            }
        }
    }
    out
}
