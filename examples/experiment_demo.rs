//! Writes the demo experiment of `assets/experiment-demo/`: SYNTHETIC records (not measured)
//! of the paper's Section 5 drives, made by `magpend::experiment::synth` (adaptive
//! Dormand–Prince 5(4), not the engine's RK4) with model charges and the parameter set
//! `synth::demo_truth()` (Table 1 with β ×1.25, Mc ×0.8, σ ×1.08, ε ×0.93, a ×1.10, b ×0.95),
//! sampled at 200 Hz with 10% jitter and quantised to 0.36° (1000 counts per revolution).
//!
//! ```text
//! cargo run --release --example experiment_demo [-- DIR]     # default assets/experiment-demo
//! ```

use magpend::experiment::synth::{demo_truth, params_toml, synthesize, upsweep, SynthSpec};
use magpend::experiment::{Drive, DriveKind};
use magpend::TorqueModel;
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Counts per revolution of the paper's encoder (HEDS-6140: 0.36°).
const COUNTS: f64 = 1000.0;
/// Sample rate, Hz (not a multiple of any drive's f).
const RATE: f64 = 200.0;
/// Simulated time before the first sample, s.
const TRANSIENT: f64 = 150.0;

struct Trajectory {
    name: &'static str,
    figure: &'static str,
    kind: DriveKind,
    f: f64,
    im: f64,
    ic: [f64; 2],
    duration: f64,
}

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .map_or(PathBuf::from("assets/experiment-demo"), PathBuf::from);
    std::fs::create_dir_all(&dir)?;
    let truth = demo_truth();
    let model = TorqueModel::Charges;
    let q = TAU / COUNTS;
    let trajectories = [
        Trajectory {
            name: "sine-3.2Hz-230mA",
            figure: "Fig 22a, d, g",
            kind: DriveKind::Sine,
            f: 3.2,
            im: 0.23,
            ic: [0.1, 0.0],
            duration: 10.0,
        },
        Trajectory {
            name: "sine-3.2Hz-500mA",
            figure: "Fig 22b, e, h",
            kind: DriveKind::Sine,
            f: 3.2,
            im: 0.5,
            ic: [0.1, 0.0],
            duration: 10.0,
        },
        Trajectory {
            name: "sine-1.1Hz-550mA",
            figure: "Fig 22c, f, i",
            kind: DriveKind::Sine,
            f: 1.1,
            im: 0.55,
            ic: [0.1, 0.0],
            duration: 22.0,
        },
        Trajectory {
            name: "square-1.3Hz-300mA",
            figure: "Fig 24a, c, e",
            kind: DriveKind::Square,
            f: 1.3,
            im: 0.3,
            ic: [0.1, 0.0],
            duration: 18.0,
        },
        Trajectory {
            name: "square-3.2Hz-170mA-a",
            figure: "Fig 24b, d, f (from 0.3 rad, -0.5 rad/s)",
            kind: DriveKind::Square,
            f: 3.2,
            im: 0.17,
            ic: [0.3, -0.5],
            duration: 10.0,
        },
        Trajectory {
            name: "square-3.2Hz-170mA-b",
            figure: "Fig 24b, d, f (from -0.3 rad, 0.5 rad/s)",
            kind: DriveKind::Square,
            f: 3.2,
            im: 0.17,
            ic: [-0.3, 0.5],
            duration: 10.0,
        },
    ];
    let mut toml = String::from(
        "# SYNTHETIC demo experiment: NOT MEASURED. Every record here was made by\n\
         # magpend::experiment::synth (adaptive Dormand-Prince 5(4), model charges, the parameter set\n\
         # of truth.toml) and quantised to 0.36 deg, to show and test classify, compare and fit.\n\
         # Regenerate: cargo run --release --example experiment_demo\n\
         # No `params`: compare and fit start from the paper's Table 1.\n",
    );
    for (k, t) in trajectories.iter().enumerate() {
        let drive = Drive {
            kind: t.kind,
            f: Some(t.f),
            im: t.im,
            duty: 0.5,
        };
        let spec = SynthSpec {
            model,
            drive,
            ic: t.ic,
            // A record starts at any t on the drive's clock: 0.37 s after a period's start
            // here, the integration TRANSIENT seconds before it.
            start: 0.37,
            transient: TRANSIENT,
            duration: t.duration,
            rate: RATE,
            jitter: 0.1,
            resolution: Some(q),
            noise: 0.0,
            seed: 100 + k as u64,
        };
        let mut s = synthesize(&truth, &spec)?;
        s.record.comments.push(format!(
            "synthetic: the drive of the paper's {} (Section 5)",
            t.figure
        ));
        let file = format!("{}.csv", t.name);
        std::fs::write(dir.join(&file), s.record.to_csv(Some(COUNTS)))?;
        writeln!(
            toml,
            "\n[[record]]  # SYNTHETIC, {}\nfile = \"{file}\"\ncurrent = \"{}\"\nf = {}\nim = {}\ncounts_per_rev = {COUNTS}",
            t.figure,
            t.kind.name(),
            t.f,
            t.im
        )?;
        eprintln!(
            "{file}: {} samples, {} integrator steps",
            s.record.len(),
            s.steps
        );
    }
    let ims: Vec<f64> = (0..=20).map(|k| k as f64 * 0.1).collect();
    for (k, (kind, f, figure)) in [
        (DriveKind::Sine, 1.1, "Fig 23a"),
        (DriveKind::Sine, 3.2, "Fig 23b"),
        (DriveKind::Square, 1.3, "Fig 25a"),
        (DriveKind::Square, 3.2, "Fig 25b"),
    ]
    .into_iter()
    .enumerate()
    {
        let drive = Drive {
            kind,
            f: Some(f),
            im: 0.0,
            duty: 0.5,
        };
        let mut a = upsweep(
            &truth,
            model,
            &drive,
            &ims,
            [0.1, 0.0],
            40.0,
            10.0,
            RATE,
            Some(q),
            0.0,
            200 + k as u64,
        )?;
        a.comments.push(format!(
            "synthetic: the up-sweep of the paper's {figure} (Section 5)"
        ));
        let file = format!("upsweep-{}-{f}Hz.csv", kind.name());
        std::fs::write(dir.join(&file), a.to_csv())?;
        writeln!(
            toml,
            "\n[[record]]  # SYNTHETIC up-sweep, {figure}\nfile = \"{file}\"\nkind = \"amplitude\"\ncurrent = \"{}\"\nf = {f}",
            kind.name()
        )?;
        eprintln!("{file}: {} points", a.im.len());
    }
    std::fs::write(dir.join("experiment.toml"), toml)?;
    std::fs::write(
        dir.join("truth.toml"),
        params_toml(
            &truth,
            &[
                "SYNTHETIC: the parameter set the demo's synthetic records were made with (the",
                "\"rig\" that fit should identify): Table 1 with beta x1.25, Mc x0.8, sigma x1.08,",
                "epsilon x0.93, a x1.10, b x0.95. Not a measured rig.",
            ],
        ),
    )?;
    eprintln!("wrote {}", dir.display());
    Ok(())
}
