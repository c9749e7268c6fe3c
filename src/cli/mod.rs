//! The command line: one module per subcommand, each a clap `Args` struct with a `run`.

pub mod basins;
pub mod bench;
pub mod classify;
pub mod common;
pub mod compare;
pub mod continue_cmd;
pub mod convert;
pub mod curves;
pub mod devices;
pub mod explain;
pub mod explore;
pub mod hb;
pub mod map;
pub mod merge;
pub mod orbit;
pub mod overlay;
pub mod paper;
pub mod params_cmd;
pub mod parse;
pub mod progress;
pub mod signal;
pub mod simulate;
pub mod statics;
pub mod sweep;
pub mod verify;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// magpend: nonlinear dynamics of the coil-driven magnetic pendulum (Nana et al., MSSP 2024).
///
/// Units everywhere: seconds, hertz, radians, rad/s, amperes, N·m.
#[derive(Parser, Debug)]
#[command(name = "magpend", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The (f, I_m) periodicity map (Figs 16, 17): label.npy, map.png, figure.png, meta.json, ...
    Map(map::MapCmd),
    /// Assemble a sharded map (`map --shard I/N`) from its shards' directories.
    Merge(merge::MergeCmd),
    /// Basins of attraction over a θ0 × ω0 grid at fixed (f, I_m) (Fig 20b): basins.png,
    /// basins_figure.png, attractor.npy, label.npy, attractors.json, meta.json.
    Basins(basins::BasinsCmd),
    /// A one-parameter orbit diagram and amplitude response along I_m or f, up/down continuation or
    /// independent (Figs 6, 19, 23, 25): sweep.csv, poincare.csv, *.npy, orbit.png, amplitude.png, meta.json.
    Sweep(sweep::SweepCmd),
    /// One trajectory: trajectory.csv, poincare.csv, phase.png, spectrum.png, meta.json.
    Simulate(simulate::SimulateCmd),
    /// The period of a measured record (1-10, 0 chaotic) with tolerances from its encoder and noise: classify.json, strobe.csv, phase.png.
    Classify(classify::ClassifyCmd),
    /// Each record of an experiment beside the models' simulations of its drive (Figs 22-25), with discrepancies: compare.json, compare.csv, compare-NAME.png.
    Compare(compare::CompareCmd),
    /// A periodic orbit by Newton–shooting on the stroboscopic map, with its Floquet multipliers and
    /// stability: orbit.json, phase.png.
    Orbit(orbit::OrbitCmd),
    /// Continue a periodic orbit along I_m or f (pseudo-arclength): folds, period doublings,
    /// Neimark–Sacker and branch points, branch switching, a sweep's jumps explained: branch.csv,
    /// bifurcations.json, branch.png.
    Continue(continue_cmd::ContinueCmd),
    /// Curves of folds, period doublings and Neimark–Sacker points in the (f, I_m) plane
    /// (two-parameter continuation) from `continue`'s bifurcations.json or a map's label
    /// boundaries, with cusps, fold–flip points and resonances: curves.json, curves.csv,
    /// curves.png, meta.json.
    Curves(curves::CurvesCmd),
    /// Draw bifurcation curves (curves.json of `magpend curves`) over an existing map's figures and
    /// measure how much of its period-doubling boundaries they explain: figure.png, overlay.json.
    Overlay(overlay::OverlayCmd),
    /// Torque shapes, equilibria with eigenvalues, potentials and barriers at constant current:
    /// CSV tables, torque.png, equilibria.png, eigenvalues.png, potential.png, meta.json.
    Statics(statics::StaticsCmd),
    /// Harmonic balance (eqs. 18–21, 122–127) vs I_m, with a Galerkin check and, with --simulate,
    /// simulated amplitudes: hb.csv, hb.png, meta.json.
    Hb(hb::HbCmd),
    /// Convert between the models' constants, (a, b) <-> (sigma, epsilon), and to (r, Q) (eq. 8).
    Convert(convert::ConvertCmd),
    /// Regenerate the paper's figures (2–8, 16, 17, 19, 20, and Fig 16a with its bifurcation curves)
    /// with captions and an index.html.
    Paper(paper::PaperCmd),
    /// Print the parameter set in use with the derived σ, ε and natural frequency.
    Params(params_cmd::ParamsCmd),
    /// List the GPU adapters wgpu can open (index, name, backend, type) for `--adapter`.
    Devices(devices::DevicesCmd),
    /// Serve a browser view of the (f, I_m) plane on this machine: click a cell for its trajectory
    /// and basins, drag a box to zoom (computed in the background, streamed tile by tile).
    Explore(explore::ExploreCmd),
    /// Cross-check the GPU engine against the CPU engine on this machine's GPU: functions,
    /// trajectories and paper-plane maps; prints the agreement table and confusion matrices.
    Verify(verify::VerifyCmd),
    /// Throughput in instance-steps/s: the GPU map kernel alone, or the CPU engine's map
    /// pipeline, on the benchmark workload (charges, sine, N×N paper plane).
    Bench(bench::BenchCmd),
}

impl Cli {
    /// Runs the chosen subcommand; library errors get the CLI's advice ([`explain::explain`]).
    pub fn run(self) -> Result<()> {
        self.dispatch().map_err(explain::explain)
    }

    fn dispatch(self) -> Result<()> {
        match self.command {
            Command::Map(c) => c.run(),
            Command::Merge(c) => c.run(),
            Command::Paper(c) => c.run(),
            Command::Basins(c) => c.run(),
            Command::Sweep(c) => c.run(),
            Command::Simulate(c) => c.run(),
            Command::Classify(c) => c.run(),
            Command::Compare(c) => c.run(),
            Command::Orbit(c) => c.run(),
            Command::Continue(c) => c.run(),
            Command::Curves(c) => c.run(),
            Command::Overlay(c) => c.run(),
            Command::Params(c) => c.run(),
            Command::Statics(c) => c.run(),
            Command::Hb(c) => c.run(),
            Command::Convert(c) => c.run(),
            Command::Devices(c) => c.run(),
            Command::Explore(c) => c.run(),
            Command::Verify(c) => c.run(),
            Command::Bench(c) => c.run(),
        }
    }
}
