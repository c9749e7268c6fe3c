//! The roofline of every engine: the arithmetic of one RK4 step counted from the code, the memory
//! traffic per period, and from them the most instance-steps per second a processor can give.
//!
//! - CPU lanes: the engine's own lane loop ([`crate::engine::cpu::run_lanes`]) runs on
//!   [`counted::Counted`], a real type that tallies each operation, including those inside the
//!   polynomial sin/cos/exp/tanh (`integrate::vmath` is written over [`crate::integrate::vmath::Poly`]
//!   for this).
//! - GPU kernel: [`wgsl::step_count`] walks naga's IR of the map kernel's source, from its
//!   innermost loop (the pure step loop) through every call.
//!
//! `cargo run --release --example roofline` prints the tables of `docs/guide/explanation/roofline.md` and
//! measures this machine's engines beside them.

pub mod counted;
pub mod wgsl;

use crate::engine::cpu::run_lanes;
use crate::engine::gpu::kernels::MAP;
use crate::engine::gpu::layout::{GpuInstance, GpuSample, GpuState};
use crate::engine::Counter;
use crate::job::{Job, Plan, Transient};
use crate::model::{CurrentKind, TorqueModel};
use crate::products::map::MapSpec;
use crate::with_torque_law;
use anyhow::Result;
use counted::{counting, Counted};
use std::mem::size_of;

/// Operations of one RK4 step of one instance (per lane, per invocation).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OpCount {
    /// Floating-point additions and subtractions.
    pub add: f64,
    /// Floating-point multiplications.
    pub mul: f64,
    /// Fused multiply-adds written as such.
    pub fma: f64,
    /// Divisions.
    pub div: f64,
    /// Square roots.
    pub sqrt: f64,
    /// Other floating-point ALU work: negations, |x|, rounding, min/max/clamp, comparisons,
    /// selects, conversions.
    pub other: f64,
    /// Integer ALU work (quadrant bits, exponent assembly, indices, counters).
    pub int: f64,
    /// Builtin transcendentals (a GPU's special-function unit); the kernels use none.
    pub sfu: f64,
    /// Model-level evaluations of sin/cos (each counted above by its polynomial).
    pub sin_cos: f64,
    /// Model-level evaluations of exp.
    pub exp: f64,
    /// Model-level evaluations of tanh.
    pub tanh: f64,
}

impl OpCount {
    /// Floating-point operations (an FMA counts two).
    pub fn flops(&self) -> f64 {
        self.add + self.mul + 2.0 * self.fma
    }

    /// Every counter times `k`.
    pub fn scaled(self, k: f64) -> Self {
        OpCount {
            add: self.add * k,
            mul: self.mul * k,
            fma: self.fma * k,
            div: self.div * k,
            sqrt: self.sqrt * k,
            other: self.other * k,
            int: self.int * k,
            sfu: self.sfu * k,
            sin_cos: self.sin_cos * k,
            exp: self.exp * k,
            tanh: self.tanh * k,
        }
    }

    /// `self − o`, counter by counter.
    pub fn minus(self, o: Self) -> Self {
        self.plus(o.scaled(-1.0))
    }

    /// `self + o`, counter by counter.
    pub fn plus(self, o: Self) -> Self {
        OpCount {
            add: self.add + o.add,
            mul: self.mul + o.mul,
            fma: self.fma + o.fma,
            div: self.div + o.div,
            sqrt: self.sqrt + o.sqrt,
            other: self.other + o.other,
            int: self.int + o.int,
            sfu: self.sfu + o.sfu,
            sin_cos: self.sin_cos + o.sin_cos,
            exp: self.exp + o.exp,
            tanh: self.tanh + o.tanh,
        }
    }
}

/// The frequency (Hz) and amplitude (A) of the instance whose step is counted.
const PROBE_F: f64 = 3.2;
const PROBE_IM: f64 = 0.5;

/// One instance of `model`/`current` at [`PROBE_F`], [`PROBE_IM`], IC (0.1, 0).
fn probe_job(model: TorqueModel, current: CurrentKind) -> Job {
    MapSpec::builder()
        .model(model)
        .current(current)
        .f(PROBE_F - 0.5, PROBE_F + 0.5, 1)
        .im(PROBE_IM - 0.5, PROBE_IM + 0.5, 1)
        .build()
        .expect("the probe's axes are valid")
        .job()
}

/// Operations of one RK4 step of the CPU engine's lane loop (f32 lanes when `f32`), counted by
/// running the loop on [`Counted`] for one and for two periods and dividing the difference by N.
pub fn cpu_step(model: TorqueModel, current: CurrentKind, f32: bool) -> OpCount {
    let job = probe_job(model, current);
    let plan = |periods| Plan {
        transient: Transient::Fixed { periods: 0 },
        samples: periods,
        ..Plan::default()
    };
    let run = |periods: u32| {
        let plan = plan(periods);
        let progress = Counter::default();
        counting(|| {
            with_torque_law!(model, L => if f32 {
                run_lanes::<Counted<true>, L, false>(&job, &plan, PROBE_F, &[0], &progress)
            } else {
                run_lanes::<Counted<false>, L, false>(&job, &plan, PROBE_F, &[0], &progress)
            })
        })
        .1
    };
    let n = plan(1).steps(PROBE_F).get() as f64;
    run(2).minus(run(1)).scaled(1.0 / n)
}

/// Operations of one pass through the GPU map kernel's step loop (`shaders/map.wgsl`), without
/// the tangent vector.
pub fn gpu_step(model: TorqueModel, current: CurrentKind) -> Result<OpCount> {
    let v = crate::engine::gpu::variant(model, current, false);
    let overrides = wgsl::Overrides::from([
        ("MODEL", v.model as f64),
        ("CURRENT", v.current as f64),
        ("LYAPUNOV", 0.0),
    ]);
    wgsl::step_count(&MAP.source(), MAP.entry, &overrides)
}

/// A CPU core type and how many of them.
#[derive(Clone, Copy, Debug)]
pub struct Cpu {
    /// Description.
    pub name: &'static str,
    /// Cores used.
    pub cores: f64,
    /// Clock, GHz.
    pub ghz: f64,
    /// Vector ALU instructions issued per cycle (FP and integer vector ops share them).
    pub ports: f64,
    /// Lanes per vector instruction.
    pub lanes: f64,
    /// Cycles between two independent vector divisions (reciprocal throughput).
    pub div_cycles: f64,
    /// Cycles between two independent vector square roots.
    pub sqrt_cycles: f64,
}

impl Cpu {
    /// Most instance-steps/s for `c` per step, and the resource that sets it.
    pub fn peak(&self, c: &OpCount) -> (f64, &'static str) {
        let alu = (c.add + c.mul + c.fma + c.other + c.int) / (self.ports * self.lanes);
        let divider = (c.div * self.div_cycles + c.sqrt * self.sqrt_cycles) / self.lanes;
        let (cycles, bound) = if alu >= divider {
            (alu, "vector ALU ports")
        } else {
            (divider, "divider (div + sqrt)")
        };
        (self.cores * self.ghz * 1e9 / cycles, bound)
    }
}

/// A GPU: streaming multiprocessors and per-SM, per-clock throughputs.
#[derive(Clone, Copy, Debug)]
pub struct Gpu {
    /// Description.
    pub name: &'static str,
    /// Streaming multiprocessors.
    pub sms: f64,
    /// Boost clock, GHz.
    pub ghz: f64,
    /// FP32 lanes per SM (instructions per clock; an FMA is one).
    pub fp32: f64,
    /// Special-function-unit lanes per SM (rcp, rsqrt, ex2, sin, ...).
    pub sfu: f64,
    /// INT32 lanes per SM.
    pub int32: f64,
}

impl Gpu {
    /// Most instance-steps/s for `c` per step, and the pipe that sets it. A division costs one
    /// reciprocal on the SFU and two FP32 instructions, a square root one SFU operation and one
    /// FP32 instruction (the relaxed precision Vulkan allows); `fused` counts every multiplication
    /// that feeds an addition as half an FMA (what a driver's contraction can reach at best).
    pub fn peak(&self, c: &OpCount, fused: bool) -> (f64, &'static str) {
        let fused_pairs = if fused { c.add.min(c.mul) } else { 0.0 };
        let fp32 = c.add + c.mul - fused_pairs + c.fma + c.other + 2.0 * c.div + c.sqrt;
        let clock = self.sms * self.ghz * 1e9;
        let pipes = [
            (clock * self.fp32 / fp32, "FP32 pipe"),
            (clock * self.sfu / (c.div + c.sqrt + c.sfu).max(1e-9), "SFU"),
            (clock * self.int32 / c.int.max(1e-9), "INT32 pipe"),
        ];
        pipes
            .into_iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("three pipes")
    }
}

/// This project's machine: Intel Xeon (Skylake-SP) at 2.0 GHz with AVX-512, two FMA ports;
/// reciprocal throughputs of 512-bit `vdivpd`/`vsqrtpd` 16/24 cycles, `vdivps`/`vsqrtps` 10/12.
pub fn this_cpu(cores: f64, f32: bool) -> Cpu {
    Cpu {
        name: if f32 {
            "Skylake-SP AVX-512, f32 (16 lanes)"
        } else {
            "Skylake-SP AVX-512, f64 (8 lanes)"
        },
        cores,
        ghz: 2.0,
        ports: 2.0,
        lanes: if f32 { 16.0 } else { 8.0 },
        div_cycles: if f32 { 10.0 } else { 16.0 },
        sqrt_cycles: if f32 { 12.0 } else { 24.0 },
    }
}

/// lavapipe on the same cores: llvmpipe's 256-bit vectors (8 f32 lanes); `vdivps`/`vsqrtps`
/// on 256 bits 5/6 cycles.
pub fn lavapipe_cpu(cores: f64) -> Cpu {
    Cpu {
        name: "lavapipe, 256-bit (8 f32 lanes)",
        cores,
        ghz: 2.0,
        ports: 2.0,
        lanes: 8.0,
        div_cycles: 5.0,
        sqrt_cycles: 6.0,
    }
}

/// NVIDIA H100 SXM5: 132 SMs at 1.98 GHz, 128 FP32, 16 SFU and 64 INT32 lanes per SM per clock
/// (67 TFLOP/s FP32).
pub const H100: Gpu = Gpu {
    name: "NVIDIA H100 SXM5",
    sms: 132.0,
    ghz: 1.98,
    fp32: 128.0,
    sfu: 16.0,
    int32: 64.0,
};

/// A laptop-class GPU, NVIDIA GeForce RTX 4060 Laptop (AD107): 24 SMs at up to 2.37 GHz, 128
/// FP32, 16 SFU, 64 INT32 lanes per SM per clock (14.6 TFLOP/s FP32).
pub const LAPTOP: Gpu = Gpu {
    name: "RTX 4060 Laptop",
    sms: 24.0,
    ghz: 2.37,
    fp32: 128.0,
    sfu: 16.0,
    int32: 64.0,
};

/// Bytes the GPU map kernel moves per instance: per step (the sine table's two values), per
/// period (a window sample), per dispatch (state in and out, instance, active-list entry) and per
/// period test (the window of `samples` read back).
pub fn gpu_bytes(samples: u32) -> [(&'static str, usize); 4] {
    [
        ("per step: current table (2 × f32, cached)", 2 * 4),
        ("per period: window sample written", size_of::<GpuSample>()),
        (
            "per dispatch: state read + written, instance, list entry",
            2 * size_of::<GpuState>() + size_of::<GpuInstance>() + 4,
        ),
        (
            "per period test: window read",
            samples as usize * size_of::<GpuSample>(),
        ),
    ]
}
