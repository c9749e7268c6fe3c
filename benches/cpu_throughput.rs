//! CPU engine throughput on the benchmark workload: model charges, sine current,
//! 4096 instances on a 64×64 grid of cell centres over the paper plane (f ∈ [0.2, 10] Hz,
//! I_m ∈ [0, 5] A), IC (0.1, 0), N = max(400, ⌈T/2.5e-4⌉) rounded up to even.
//!
//! Each instance integrates 5 whole periods (a fixed plan with no transient), which averages
//! about 8000 steps per instance over the grid; the whole grid is one engine call (one tile), as
//! in a map whose tiles are blocks of full frequency columns. Criterion reports elements/s =
//! instance-steps/s.
//! Run: `cargo bench --bench cpu_throughput`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::{instance_steps, run_job, Counter, Engine};
use magpend::job::{AxisSpec, Job, Plan, Transient};
use magpend::model::{CurrentKind, Params, TorqueModel};

fn workload() -> (Job, Plan) {
    let job = magpend::products::map::MapSpec::builder()
        .params(Params::paper())
        .model(TorqueModel::Charges)
        .current(CurrentKind::Sine)
        .duty(0.5)
        .f_axis(AxisSpec {
            min: 0.2,
            max: 10.0,
            n: 64,
        })
        .im_axis(AxisSpec {
            min: 0.0,
            max: 5.0,
            n: 64,
        })
        .ic([0.1, 0.0])
        .build()
        .expect("a map")
        .job();
    let plan = Plan {
        transient: Transient::Fixed { periods: 0 },
        samples: 5,
        ..Plan::default()
    };
    (job, plan)
}

fn throughput(c: &mut Criterion) {
    let (job, plan) = workload();
    let mut group = c.benchmark_group("cpu_map_kernel");
    group.sample_size(10);
    for precision in [Precision::F64, Precision::F32] {
        let engine = CpuEngine::new(precision, None).unwrap();
        let records = run_job(&engine, &job, &plan, &Counter::default()).unwrap();
        let steps = instance_steps(&job, &plan, &records);
        eprintln!(
            "{}: {} instance-steps per iteration ({:.0} per instance)",
            engine.describe(),
            steps,
            steps as f64 / job.instances.len() as f64
        );
        group.throughput(Throughput::Elements(steps));
        group.bench_function(format!("{precision:?}").to_lowercase(), |b| {
            b.iter(|| {
                engine
                    .run(&job, &plan, 0..job.instances.len(), &Counter::default())
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);
