//! CPU engine throughput in instance-steps per second on the benchmark workload:
//! model charges, sine current, a 64×64 grid of cell centres over the paper plane, IC (0.1, 0),
//! N = max(400, ⌈T/2.5e-4⌉) (even), a fixed plan of 4 periods per instance.
//! Run: `cargo run --release --example throughput`.

use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::{instance_steps, run_job, Counter};
use magpend::job::{AxisSpec, Job, Plan, Transient};
use magpend::model::{CurrentKind, Params, TorqueModel};
use std::time::Instant;

fn main() {
    let job = Job::map(
        Params::paper(),
        TorqueModel::Charges,
        CurrentKind::Sine,
        0.5,
        AxisSpec { min: 0.2, max: 10.0, n: 64 },
        AxisSpec { min: 0.0, max: 5.0, n: 64 },
        [0.1, 0.0],
    );
    let plan = Plan { transient: Transient::Fixed { periods: 0 }, samples: 4, ..Plan::default() };
    for precision in [Precision::F64, Precision::F32] {
        let engine = CpuEngine::new(precision, None).unwrap();
        let t = Instant::now();
        let records = run_job(&engine, &job, &plan, &Counter::default()).unwrap();
        let secs = t.elapsed().as_secs_f64();
        let steps = instance_steps(&job, &plan, &records);
        println!("{:<40} {:>6.2} s  {:.3e} instance-steps/s", magpend::engine::Engine::describe(&engine), secs, steps as f64 / secs);
    }
}
