//! magpend from Rust in one page: a trajectory (the paper's Fig 6a point: period 2) and a small
//! periodicity map, each through its product's one call — a spec, the plan and engine where the
//! product integrates through one, a destination folder, an observer — exactly what `magpend
//! simulate` and `magpend map` write. Every product has this shape (see `products::driver`);
//! copy this file to start a new one.
//!
//! Run: `cargo run --release --example quickstart [-- OUT_DIR]` (a few seconds; outputs go to
//! OUT_DIR, by default a temporary folder that is removed afterwards).

use magpend::observe::Counter;
use magpend::products::driver::{Dest, ProductError};
use magpend::products::map::{self, MapReport, MapRun, MapSpec};
use magpend::products::trajectory::{self, SimulateSpec};
use magpend::{CpuEngine, Plan, Precision, Transient};

fn main() -> anyhow::Result<()> {
    let scratch = tempfile_dir()?;
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| scratch.clone(), std::path::PathBuf::from);
    let quiet = Counter::default();

    // One trajectory on the CPU f64 reference path: f = 3.2 Hz, I_m = 0.2 A from (0.1, 0).
    let sim = SimulateSpec {
        periods: 40,
        ..SimulateSpec::new(3.2, 0.2)
    };
    let tr = trajectory::run(&sim, &Dest::new(&out.join("trajectory")), &quiet)?;
    let peak = tr.peaks.first().map_or(f64::NAN, |p| p.freq);
    println!(
        "trajectory: {} steps, strongest response at {peak:.3} Hz (f/2 = 1.6 Hz: period 2)",
        tr.trajectory.t.len()
    );

    // A 6 x 4 map of the paper plane under a short fixed transient, on the CPU engine (f64).
    let spec = MapSpec::builder().f(1.0, 5.0, 6).im(0.0, 2.0, 4).build()?;
    let plan = Plan {
        transient: Transient::Fixed { periods: 100 },
        samples: 32,
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, None)?;
    let map_dir = out.join("map");
    let dest = Dest::new(&map_dir);
    match map::run(&MapRun::new(spec.clone()), &plan, &engine, &dest, &quiet)? {
        MapReport::Map { summary, .. } => {
            let counts: Vec<String> = summary
                .counts
                .iter()
                .filter(|&&(_, n)| n > 0)
                .map(|&(label, n)| format!("{} {n}", map::label_name(label)))
                .collect();
            println!(
                "map: {}x{} cells in {:.1} s: {}",
                summary.shape[1],
                summary.shape[0],
                summary.wall_s,
                counts.join(", ")
            );
        }
        other => anyhow::bail!("a whole map was asked for, got {other:?}"),
    }

    // The guarantees come with the call: the same folder is refused to another product, and
    // a job over the caller's step limit is refused before anything runs.
    match trajectory::run(&sim, &dest, &quiet) {
        Err(ProductError::Folder(e)) => println!("refused as expected: {e}"),
        other => anyhow::bail!("the map's folder was not refused: {other:?}"),
    }
    let other_dir = out.join("map-2");
    let limited = Dest {
        max_steps: 1_000,
        ..Dest::new(&other_dir)
    };
    match map::run(&MapRun::new(spec), &plan, &engine, &limited, &quiet) {
        Err(ProductError::Cost(e)) => println!("refused as expected: {e}"),
        other => anyhow::bail!("the cost was not refused: {other:?}"),
    }
    if out == scratch {
        std::fs::remove_dir_all(&scratch)?;
    } else {
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// A fresh folder under the system's temporary directory.
fn tempfile_dir() -> std::io::Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("magpend-quickstart-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}
