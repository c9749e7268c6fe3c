//! The roofline tables of `docs/guide/explanation/roofline.md`: operations per RK4 step of the CPU lanes (f64,
//! f32) and of the WGSL kernel, counted from the code (`magpend::roofline`); bytes per period;
//! peak instance-steps/s of this CPU, lavapipe, an H100 and a laptop GPU; and this machine's
//! engines measured beside them (the workload shortened: charges, sine, a 64×64 grid of
//! cell centres over the paper plane, IC (0.1, 0), N = max(400, ⌈T/2.5e-4⌉) even, PERIODS fixed
//! periods, default 4).
//!
//! Run: `cargo run --release --example roofline [-- PERIODS]`; pass `--no-measure` to print the
//! counts and peaks only.

use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::gpu::{AdapterChoice, GpuEngine};
use magpend::engine::{instance_steps, run_job, Counter, Engine};
use magpend::job::{Plan, Transient};
use magpend::model::{CurrentKind, TorqueModel};
use magpend::products::map::MapSpec;
use magpend::roofline::{self, OpCount};
use std::time::Instant;

fn row(name: &str, f: impl Fn(&OpCount) -> f64, cols: &[OpCount]) {
    let cells: Vec<String> = cols.iter().map(|c| format!("{:.1}", f(c))).collect();
    println!("| {name} | {} |", cells.join(" | "));
}

fn sci(x: f64) -> String {
    format!("{x:.2e}")
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let measure = !args.iter().any(|a| a == "--no-measure");
    let periods: u32 = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map_or(Ok(4), |a| a.parse())?;
    let (m, c) = (TorqueModel::Charges, CurrentKind::Sine);
    let cols = [
        roofline::cpu_step(m, c, false),
        roofline::cpu_step(m, c, true),
        roofline::gpu_step(m, c)?,
    ];
    println!("### Operations per RK4 step (charges, sine; counted from the code)\n");
    println!("| per instance-step | CPU f64 lanes | CPU f32 lanes | WGSL kernel |");
    println!("|---|---:|---:|---:|");
    row("add/sub", |c| c.add, &cols);
    row("mul", |c| c.mul, &cols);
    row("fma (written)", |c| c.fma, &cols);
    row("**flops**", |c| c.flops(), &cols);
    row(
        "div (one per step is h/6, hoisted out of the loop by compilers)",
        |c| c.div,
        &cols,
    );
    row("sqrt", |c| c.sqrt, &cols);
    row(
        "other float ALU (neg, abs, round, min/max, compare, select)",
        |c| c.other,
        &cols,
    );
    row("integer ALU", |c| c.int, &cols);
    row("builtin transcendentals (SFU)", |c| c.sfu, &cols);
    row("sin/cos evaluations (polynomial)", |c| c.sin_cos, &cols);
    row("exp evaluations (polynomial)", |c| c.exp, &cols);
    row("tanh evaluations (polynomial)", |c| c.tanh, &cols);
    println!("\nAll model/current combinations (flops / div / sqrt per step):\n");
    println!("| model, current | CPU f64 | CPU f32 | WGSL |");
    println!("|---|---|---|---|");
    for model in [TorqueModel::Charges, TorqueModel::Fitted] {
        for current in [CurrentKind::Sine, CurrentKind::Square] {
            let cs = [
                roofline::cpu_step(model, current, false),
                roofline::cpu_step(model, current, true),
                roofline::gpu_step(model, current)?,
            ];
            let cell = |c: &OpCount| format!("{:.0} / {:.0} / {:.0}", c.flops(), c.div, c.sqrt);
            println!(
                "| {}, {} | {} | {} | {} |",
                model.name(),
                current.name(),
                cell(&cs[0]),
                cell(&cs[1]),
                cell(&cs[2])
            );
        }
    }

    println!("\n### Memory traffic of the GPU kernel per instance (bytes)\n");
    println!("| what | bytes |\n|---|---:|");
    for (what, b) in roofline::gpu_bytes(64) {
        println!("| {what} | {b} |");
    }
    println!(
        "\nThe CPU lanes keep the state in registers and read one current-table row (3 × f64) per step for all lanes of a group: 24/W bytes per instance-step."
    );

    // Measurements on this machine.
    let job = MapSpec::builder()
        .model(m)
        .current(c)
        .f(0.2, 10.0, 64)
        .im(0.0, 5.0, 64)
        .build()?
        .job();
    let plan = Plan {
        transient: Transient::Fixed { periods: 0 },
        samples: periods,
        ..Plan::default()
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let mut measured: [Option<f64>; 2] = [None; 2];
    let mut gpu_measured: Option<(f64, String)> = None;
    if measure {
        for (i, p) in [Precision::F64, Precision::F32].into_iter().enumerate() {
            let engine = CpuEngine::new(p, None)?;
            let t = Instant::now();
            let records = run_job(&engine, &job, &plan, &Counter::default())?;
            measured[i] =
                Some(instance_steps(&job, &plan, &records) as f64 / t.elapsed().as_secs_f64());
        }
        if let Ok(gpu) = GpuEngine::new(AdapterChoice::Any) {
            let endless = Plan {
                transient: Transient::Fixed { periods: 1_000_000 },
                ..plan
            };
            let steps = 2000;
            let k = gpu.time_kernel(&job, &endless, steps)?.as_secs_f64();
            gpu_measured = Some((
                job.instances.len() as f64 * steps as f64 / k,
                gpu.describe(),
            ));
        }
    }
    println!("\n### Peaks and measured rates (instance-steps/s)\n");
    println!("| engine | processor | bound | peak | measured | measured / peak |");
    println!("|---|---|---|---:|---:|---:|");
    let show = |engine: &str, proc_: &str, (peak, bound): (f64, &str), m: Option<f64>| {
        let (ms, ratio) = match m {
            Some(v) => (sci(v), format!("{:.0}%", 100.0 * v / peak)),
            None => ("not run".into(), "—".into()),
        };
        println!(
            "| {engine} | {proc_} | {bound} | {} | {ms} | {ratio} |",
            sci(peak)
        );
    };
    let cpu64 = roofline::this_cpu(cores, false);
    let cpu32 = roofline::this_cpu(cores, true);
    let lp = roofline::lavapipe_cpu(cores);
    show(
        "CPU f64",
        &format!("{} × {}", cores, cpu64.name),
        cpu64.peak(&cols[0]),
        measured[0],
    );
    show(
        "CPU f32",
        &format!("{} × {}", cores, cpu32.name),
        cpu32.peak(&cols[1]),
        measured[1],
    );
    show(
        "GPU kernel, lavapipe",
        &format!("{} × {}", cores, lp.name),
        lp.peak(&cols[2]),
        gpu_measured.as_ref().map(|m| m.0),
    );
    for gpu in [roofline::H100, roofline::LAPTOP] {
        for fused in [false, true] {
            let tag = if fused {
                "all mul+add pairs fused"
            } else {
                "no FMA fusion"
            };
            show(
                "GPU kernel",
                &format!("{} ({tag})", gpu.name),
                gpu.peak(&cols[2], fused),
                None,
            );
        }
    }
    if let Some((_, name)) = &gpu_measured {
        println!("\nlavapipe measured on: {name}");
    }
    Ok(())
}
