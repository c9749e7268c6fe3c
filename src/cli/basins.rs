//! `magpend basins`: basins of attraction over a θ0 × ω0 grid at fixed (f, I_m) (the paper's Fig 20b
//! coexisting one-sided orbits).

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs, PointArgs};
use super::parse::{self, AxisSpec};
use super::progress::{Bar, Lines};
use super::signal;
use crate::analysis::basin_metrics::DEFAULT_BOX;
use crate::classify::attractor::{self, IdentityTolerance};
use crate::observe::{Counter, Observer};
use crate::products::basin_metrics::{BasinMetrics, MetricsSpec};
use crate::products::basins::{self, legend_text, BasinGrid, BasinReport, BasinSpec};
use crate::products::driver::Dest;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend basins` (`--im` defaults to 0.17 A, the current of the paper's Fig 20b
/// basins, where the other point commands take 0.2 A).
#[derive(Args, Debug)]
#[command(mut_arg("im", |a| a.default_value("0.17")))]
pub struct BasinsCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// θ0 axis MIN:MAX:N in rad (N cells, initial conditions at cell centres).
    #[arg(long, value_name = "MIN:MAX:N", default_value = "-0.5:0.5:64", value_parser = parse::axis, allow_hyphen_values = true)]
    theta: AxisSpec,
    /// ω0 axis MIN:MAX:N in rad/s (N cells, initial conditions at cell centres).
    #[arg(long, value_name = "MIN:MAX:N", default_value = "-1:1:64", value_parser = parse::axis, allow_hyphen_values = true)]
    omega: AxisSpec,
    #[command(flatten)]
    point: PointArgs,
    /// Attractor identity: bin and matching tolerance on Poincaré θ, rad.
    #[arg(long, value_name = "RAD", default_value_t = attractor::DEFAULT_THETA, value_parser = parse::positive, allow_negative_numbers = true)]
    id_theta: f64,
    /// Attractor identity: bin and matching tolerance on Poincaré ω, rad/s.
    #[arg(long, value_name = "RAD_PER_S", default_value_t = attractor::DEFAULT_OMEGA, value_parser = parse::positive, allow_negative_numbers = true)]
    id_omega: f64,
    /// Chaotic attractors with |mean θ| at most this are both-sided, others left or right, rad.
    #[arg(long, value_name = "RAD", default_value_t = attractor::DEFAULT_SIDE, value_parser = parse::positive, allow_negative_numbers = true)]
    side: f64,
    /// A probe initial condition THETA0,OMEGA0 (rad, rad/s), repeatable: run in the same batch, its
    /// attractor listed in attractors.json (e.g. `--probe=-0.3,0.5 --probe=0.3,-0.5` for Fig 20b).
    #[arg(long, value_name = "THETA0,OMEGA0", value_parser = parse::ic, allow_hyphen_values = true)]
    probe: Vec<[f64; 2]>,
    /// Box side n (cells) of the basin entropy S_b and boundary basin entropy S_bb.
    #[arg(long = "box", value_name = "N", default_value_t = DEFAULT_BOX as u32, value_parser = parse::count)]
    box_side: u32,
    /// Boundary cells sampled per ε for the uncertainty exponent α (each one more instance;
    /// default: 15% of the grid's cells over the 5 ε, at least 100 per ε).
    #[arg(long, value_name = "M", value_parser = parse::count)]
    alpha_samples: Option<u32>,
    /// Compute the arrays, attractors.json and the metrics only (no images).
    #[arg(long)]
    metrics_only: bool,
    /// Compute only shard I of N of the grid (tiles I, I+N, ...) into --out, checkpointed tile
    /// by tile (the same command again resumes it); `magpend merge DIR... --out OUT` assembles
    /// the shards and computes the probes and metrics there.
    #[arg(long, value_name = "I/N", value_parser = crate::job::tiles::Shard::parse)]
    shard: Option<crate::job::tiles::Shard>,
    /// Cells per tile of a shard, the unit of checkpointing (default: chosen by the engine).
    #[arg(long, value_name = "CELLS", value_parser = parse::count, requires = "shard")]
    tile: Option<u32>,
    /// Say what the picture would cost, computing only a sample: its instance-steps (at most,
    /// and expected: with the adaptive transient from 64 of its cells run in full; with --shard
    /// I/N the shard's and the merge's), the memory and disk of its outputs, and the time on each backend of this machine,
    /// each calibrated by a run of about half a second. Writes nothing.
    #[arg(long)]
    estimate: bool,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-basins")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl BasinsCmd {
    /// Computes the basins and writes their outputs.
    pub fn run(&self) -> Result<()> {
        let spec = BasinSpec {
            params: self.params.load()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            grid: BasinGrid {
                theta: self.theta,
                omega: self.omega,
                f: self.point.f,
                im: self.point.im,
                probes: self.probe.clone(),
            },
            tol: IdentityTolerance {
                theta: self.id_theta,
                omega: self.id_omega,
                side: self.side,
            },
            metrics: Some(MetricsSpec {
                box_side: self.box_side as usize,
                samples: self.alpha_samples.map(|m| m as usize),
                ..MetricsSpec::default()
            }),
            images: !self.metrics_only,
            engine_choice: Some(self.engine.choice()),
            shard: self.shard,
            tile: self.tile.map(|t| t as usize),
        };
        let plan = self.plan.plan(&self.dynamics)?;
        self.plan.check_time(self.point.f);
        let engine = self.engine.engine()?;
        if self.estimate {
            let lines: &dyn Observer = if self.engine.quiet {
                &Counter::default()
            } else {
                &Lines
            };
            let estimate = spec.estimate(&plan, engine.as_ref(), self.plan.max_steps, lines)?;
            print!("{estimate}");
            return Ok(());
        }
        let dest = Dest {
            force: self.force,
            max_steps: self.plan.max_steps,
            ..Dest::new(&self.out)
        };
        let bar = Bar::new(spec.progress(engine.as_ref()), "cells", self.engine.quiet);
        // A shard stops between tiles at the first signal (its tiles are kept for a rerun).
        let res = if spec.shard.is_some() {
            basins::run(
                &spec,
                &plan,
                engine.as_ref(),
                &dest,
                &signal::TileStops::new(&bar),
            )
        } else {
            basins::run(&spec, &plan, engine.as_ref(), &dest, &bar)
        };
        bar.finish();
        let res = match res? {
            BasinReport::Picture(res) => res,
            BasinReport::Shard(run) => {
                let shard = spec.shard.expect("a shard's report");
                println!(
                    "shard {}/{}: {} tiles in {}; assemble the shards with `magpend merge DIR... --out OUT`",
                    shard.index,
                    shard.count,
                    run.tiles,
                    self.out.display()
                );
                return Ok(());
            }
        };
        if !self.engine.quiet {
            eprintln!(
                "{}x{} basins in {:.1} s + {:.2} s clustering ({:.2e} instance-steps/s, {}): {} attractor(s)",
                self.theta.n,
                self.omega.n,
                res.engine_s,
                res.cluster_s,
                res.instance_steps as f64 / res.engine_s.max(1e-9),
                res.engine,
                res.clustering.attractors.len()
            );
            for (k, a) in res.clustering.attractors.iter().enumerate() {
                eprintln!("  {k}: {}", legend_text(a, res.share(k)));
            }
            for (ic, k) in self.probe.iter().zip(&res.probe_attractor) {
                eprintln!("  probe ({}, {}) -> attractor {k}", ic[0], ic[1]);
            }
        }
        if let Some(m) = &res.metrics {
            print_metrics(m);
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

/// The metrics on stdout: S_b, S_bb against ln 2, α with its error, Wada.
fn print_metrics(m: &BasinMetrics) {
    let e = &m.entropy;
    let u = &m.uncertainty;
    if e.boxes == 0 {
        println!(
            "basin entropy: not computed (the grid holds no whole box of {}x{} cells; expected --box at most the grid's smaller side)",
            e.box_side, e.box_side
        );
    } else {
        println!(
            "basin entropy S_b = {:.4}, boundary basin entropy S_bb = {:.4} (ln 2 = {:.4}; {} of {} boxes of {}x{} on the boundary){}",
            e.s_b,
            e.s_bb,
            std::f64::consts::LN_2,
            e.boundary_boxes,
            e.boxes,
            e.box_side,
            e.box_side,
            if e.fractal_by_ln2 { ": S_bb > ln 2, fractal boundary" } else { "" }
        );
    }
    let f: Vec<String> = u
        .epsilon_cells
        .iter()
        .zip(&u.uncertain_fraction)
        .map(|(e, f)| format!("{e}:{f:.3}"))
        .collect();
    if u.alpha.is_finite() && u.alpha_error.is_finite() {
        println!(
            "uncertainty exponent alpha = {:.3} +- {:.3} (f(eps) among boundary cells, eps in cells: {}; {} samples per eps, {:.1}% of cells on the boundary; {} instances in {:.1} s)",
            u.alpha,
            u.alpha_error,
            f.join(" "),
            u.samples,
            100.0 * u.boundary_share,
            m.instances,
            m.wall_s
        );
    } else {
        println!(
            "uncertainty exponent: not computed (fewer than 3 values of eps with uncertain points among {} boundary samples per eps; {:.1}% of cells on the boundary)",
            u.samples,
            100.0 * u.boundary_share
        );
    }
    match &m.wada {
        Some(w) => println!(
            "Wada (merging, {} attractors): {} (least share of a merged boundary within {} cell(s) of another {:.3}; max distance {} cells)",
            w.attractors,
            if w.wada { "yes" } else { "no" },
            w.tolerance,
            w.share_within,
            w.max_distance
        ),
        None => println!("Wada: not applicable (fewer than 3 attractors)"),
    }
}
