//! The function-level cross-check: `shaders/probe.wgsl` evaluates the shader twins of the model's
//! functions (torques, friction, currents, the vector field, one RK4 step) on a list of inputs,
//! and [`cpu_probe`] evaluates the CPU engine's f32 arithmetic (`Lanes<f32, 1>`, the polynomial
//! functions of `integrate::vmath`) on the same inputs, output for output.

use super::buffers::SineTable;
use super::context::GpuContext;
use super::kernels::{Compiled, PROBE, WORKGROUP_SIZE};
use super::layout::ProbeIn;
use super::{gpu_job, variant};
use crate::integrate::{compensated_add, rk4_step, vmath, Lanes};
use crate::job::{Job, Plan};
use crate::model::field::{acceleration, rhs_with_tangent, Forced, TorqueLaw};
use crate::model::friction::stribeck;
use crate::model::{Coeffs, Current, CurrentKind, Params, TorqueModel};
use crate::with_torque_law;
use anyhow::Result;

/// Values the probe kernel writes per input.
pub const PROBE_OUTPUTS: usize = 24;

/// The compensated-sum probe adds this times (δθ, δω) to (θ, ω), from a zero compensation.
pub const COMPENSATION_SCALE: f32 = 1e-4;

/// What each output is, and the function group it belongs to (the rows of the agreement table).
pub const OUTPUTS: [(&str, &str); PROBE_OUTPUTS] = [
    ("sin", "vmath"),
    ("cos", "vmath"),
    ("exp(omega)", "vmath"),
    ("tanh(omega)", "vmath"),
    ("per_amp", "torque"),
    ("per_amp_and_slope.g", "torque"),
    ("per_amp_and_slope.slope", "torque"),
    ("stribeck", "friction"),
    ("current.start", "current"),
    ("current.mid", "current"),
    ("current.end", "current"),
    ("acceleration", "vector field"),
    ("rhs_with_tangent[0]", "vector field"),
    ("rhs_with_tangent[1]", "vector field"),
    ("rhs_with_tangent[2]", "vector field"),
    ("rhs_with_tangent[3]", "vector field"),
    ("rk4_step(theta, omega)[0]", "rk4 step"),
    ("rk4_step(theta, omega)[1]", "rk4 step"),
    ("rk4_step(with tangent)[0]", "rk4 step"),
    ("rk4_step(with tangent)[1]", "rk4 step"),
    ("rk4_step(with tangent)[2]", "rk4 step"),
    ("rk4_step(with tangent)[3]", "rk4 step"),
    ("compensated_add, comp of theta", "compensated sum"),
    ("compensated_add, comp of omega", "compensated sum"),
];

/// |the state component| that step output `o` updates (θ, ω, δθ or δω of `q`), 0 for the outputs
/// that are not steps.
pub fn updated(o: usize, q: &ProbeIn) -> f32 {
    match o {
        16 | 18 => q.theta.abs(),
        17 | 19 => q.omega.abs(),
        20 => q.dtheta.abs(),
        21 => q.domega.abs(),
        _ => 0.0,
    }
}

/// A small deterministic generator (splitmix64) for reproducible random inputs.
#[derive(Clone, Debug)]
pub struct SplitMix(u64);

impl SplitMix {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `count` random inputs: θ in [−4, 4] rad (a third of them in the strong-torque zone |θ| < 0.15),
/// ω in [−20, 20] rad/s, tangent in [−1, 1]², I_m in [0, 5] A, f in [0.2, 10] Hz with its N and h,
/// k uniform in [0, N), the square current's on-steps from `duty`; with the unit sine table of their N.
pub fn random_inputs(seed: u64, count: usize, duty: f64, plan: &Plan) -> (Vec<ProbeIn>, SineTable) {
    let mut rng = SplitMix::new(seed);
    let mut table = SineTable::default();
    let inputs = (0..count)
        .map(|i| {
            let theta = if i % 3 == 0 {
                rng.uniform(-0.15, 0.15)
            } else {
                rng.uniform(-4.0, 4.0)
            };
            let f = rng.uniform(0.2, 10.0);
            let steps = plan.steps(f);
            let n = steps.get();
            let unit = Current {
                kind: CurrentKind::Square,
                amplitude: 1.0,
                duty,
            };
            let table = table.offset(n);
            ProbeIn {
                theta: theta as f32,
                omega: rng.uniform(-20.0, 20.0) as f32,
                dtheta: rng.uniform(-1.0, 1.0) as f32,
                domega: rng.uniform(-1.0, 1.0) as f32,
                amplitude: rng.uniform(0.0, 5.0) as f32,
                h: steps.step(f) as f32,
                k: (rng.next_u64() % n as u64) as u32,
                n,
                on_steps: unit.on_steps(n),
                table,
                ..ProbeIn::default()
            }
        })
        .collect();
    (inputs, table)
}

/// The probe outputs as the GPU computes them (`table`: the unit sine table of the inputs' N).
pub fn gpu_probe(
    ctx: &GpuContext,
    job: &Job,
    inputs: &[ProbeIn],
    table: &SineTable,
) -> Result<Vec<[f32; PROBE_OUTPUTS]>> {
    use wgpu::util::DeviceExt;
    let compiled = Compiled::new(ctx, &PROBE)?;
    let pipeline = compiled.pipeline(ctx, variant(job.model, job.current, false))?;
    let uniform = super::layout::GpuJob {
        n_instances: inputs.len() as u32,
        ..gpu_job(job, &Plan::default())
    };
    let out_size = (inputs.len().max(1) * PROBE_OUTPUTS * 4) as u64;
    let (output, staging) = ctx.scoped("running the probe kernel", || {
        use wgpu::BufferUsages as U;
        let d = &ctx.device;
        let init = |label, contents: &[u8], usage| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let uni = init("probe job", bytemuck::bytes_of(&uniform), U::UNIFORM);
        let input = init("probe in", bytemuck::cast_slice(inputs), U::STORAGE);
        let sine = init(
            "probe table",
            bytemuck::cast_slice(&table.values),
            U::STORAGE,
        );
        let output = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe out"),
            size: out_size,
            usage: U::STORAGE | U::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe staging"),
            size: out_size,
            usage: U::MAP_READ | U::COPY_DST,
            mapped_at_creation: false,
        });
        let entries: Vec<wgpu::BindGroupEntry> = [&uni, &input, &output, &sine]
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe"),
            layout: &compiled.bind_group_layout,
            entries: &entries,
        });
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("probe"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups((inputs.len() as u32).div_ceil(WORKGROUP_SIZE), 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
        (output, staging)
    })?;
    let bytes = ctx.read_back(&output, &staging, out_size)?;
    let values: &[f32] = bytemuck::cast_slice(&bytes);
    Ok(values
        .chunks_exact(PROBE_OUTPUTS)
        .take(inputs.len())
        .map(|c| c.try_into().expect("chunk of PROBE_OUTPUTS"))
        .collect())
}

/// The probe outputs as the CPU engine's f32 lanes compute them.
pub fn cpu_probe(
    params: &Params,
    model: TorqueModel,
    current: CurrentKind,
    duty: f64,
    inputs: &[ProbeIn],
) -> Vec<[f32; PROBE_OUTPUTS]> {
    with_torque_law!(model, L => inputs.iter().map(|q| cpu_probe_one::<L>(params, current, duty, q)).collect())
}

type F = Lanes<f32, 1>;

fn cpu_probe_one<L: TorqueLaw>(
    params: &Params,
    current: CurrentKind,
    duty: f64,
    q: &ProbeIn,
) -> [f32; PROBE_OUTPUTS] {
    let co = Coeffs::<F>::new(params);
    let v = |x: f32| Lanes([x]);
    let (theta, omega) = (v(q.theta), v(q.omega));
    let (sin, cos) = vmath::sin_cos_f32(q.theta);
    let (g, slope) = L::per_amp_and_slope(&co, theta, v(sin), v(cos));
    let unit = Current {
        kind: current,
        amplitude: 1.0,
        duty,
    };
    let amp = v(q.amplitude);
    // As the CPU engine: the unit current in f64, rounded to f32, times the f32 amplitude.
    let cur = unit.stage_values(q.k, q.n).map(|c| amp * Lanes([c as f32]));
    let x4 = [theta, omega, v(q.dtheta), v(q.domega)];
    let field = rhs_with_tangent::<F, L>(&co, &x4, cur[0]);
    let forced = Forced::<F, L>::new(&co, cur);
    let step2 = rk4_step(&[theta, omega], v(q.h), &forced);
    let step4 = rk4_step(&x4, v(q.h), &forced);
    let per_amp = L::per_amp(&co, theta, v(sin), v(cos));
    let friction = stribeck(co.mc, co.ms_minus_mc, co.inv_vs, co.chi, omega);
    let acc = acceleration::<F, L>(&co, theta, omega, cur[0]);
    let s = |x: F| x.0[0];
    let mut comp = [0.0f32; 2];
    compensated_add(q.theta, COMPENSATION_SCALE * q.dtheta, &mut comp[0]);
    compensated_add(q.omega, COMPENSATION_SCALE * q.domega, &mut comp[1]);
    [
        sin,
        cos,
        vmath::exp_f32(q.omega),
        vmath::tanh_f32(q.omega),
        s(per_amp),
        s(g),
        s(slope),
        s(friction),
        s(cur[0]),
        s(cur[1]),
        s(cur[2]),
        s(acc),
        s(field[0]),
        s(field[1]),
        s(field[2]),
        s(field[3]),
        s(step2[0]),
        s(step2[1]),
        s(step4[0]),
        s(step4[1]),
        s(step4[2]),
        s(step4[3]),
        comp[0],
        comp[1],
    ]
}
