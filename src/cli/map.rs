//! `magpend map`: the (f, I_m) periodicity map of the paper's Figs 16 and 17.

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs, PlaneArgs, TileArgs};
use super::parse;
use super::progress::{Bar, Lines};
use super::signal;
use crate::observe::{Counter, Observer};
use crate::products::driver::Dest;
use crate::products::map::{self, label_name, Ensemble, MapReport, MapRun, MapSpec, MapSummary};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend map`.
#[derive(Args, Debug)]
pub struct MapCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    tiles: TileArgs,
    #[command(flatten)]
    plane: PlaneArgs,
    /// Initial condition THETA0,OMEGA0 of every cell, rad and rad/s.
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Initial conditions per cell. K > 1 also runs K − 1 Halton points of the box θ0 ∈ [−0.5, 0.5]
    /// rad, ω0 ∈ [−1, 1] rad/s and writes n_attractors.npy, multistability.png,
    /// multistability_figure.png and multistability.json; the other outputs keep --ic's records.
    /// Multi-IC maps are computed in memory (no tiles, --resume or --shard).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = parse::count)]
    ics: u32,
    /// Runs K initial conditions per cell: --ic and K − 1 copies moved by D on a small circle
    /// (member m at angle 2π(m − 1)/(K − 1): Δθ0 = D cos, Δω0 = D sin, rad and rad/s), K × cells
    /// instances through the usual tiles (resumable, --shard). Writes label_mode.npy,
    /// confidence.npy, label_counts.npy, settled_share.npy, transient_limited.npy and
    /// confidence.png; figure.png shows the most frequent label with uncertain cells hatched. The
    /// other outputs keep --ic's records.
    #[arg(long, value_name = "K", value_parser = parse::count)]
    ensemble: Option<u32>,
    /// Size D of the ensemble's offsets, rad (θ0) and rad/s (ω0).
    #[arg(long, value_name = "D", default_value_t = map::DEFAULT_PERTURB, requires = "ensemble")]
    perturb: f64,
    /// Ensemble maps: cells whose confidence (share of the K runs with the most frequent label) is
    /// below C are hatched in figure.png and counted as uncertain.
    #[arg(long, value_name = "C", default_value_t = map::DEFAULT_MIN_CONFIDENCE, requires = "ensemble")]
    min_confidence: f64,
    /// Also refine every periodic cell's cycle by Newton–shooting from its final state and write
    /// its Floquet multipliers: floquet_max.npy (|μ|max, NaN where not periodic or Newton failed),
    /// floquet.npy ((n_Im, n_f, 2, 2): re, im of both), floquet.png and floquet.json (counts of the
    /// cells whose Newton failed, by reason). Needs the whole map (no --shard, --ics 1).
    #[arg(long)]
    floquet: bool,
    /// Draw the curves of CURVES (curves.json of `magpend curves`, in this (f, I_m) plane) over
    /// figure.png, lyapunov.png and floquet.png (fold solid, period doubling dashed,
    /// Neimark-Sacker dotted) and record in meta.json the share of the map's P1|P2 and P2|P4
    /// boundary cell pairs within 1.5 cells of a period-doubling curve. Needs the whole map (no
    /// --shard, --ics 1).
    #[arg(long, value_name = "CURVES")]
    overlay: Option<PathBuf>,
    /// Say what the map would cost, computing only a sample: its instance-steps (at most, and
    /// expected: with the adaptive transient from 64 of its instances run in full) and those of
    /// the shard with --shard I/N, the memory and disk of its outputs, and the time on each
    /// backend of this machine (cpu f64, cpu f32, gpu), each calibrated by a run of about half a
    /// second. Writes nothing.
    #[arg(long)]
    estimate: bool,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-map")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl MapCmd {
    /// Computes the map (tile by tile, into a run directory under `--out`) and writes its outputs.
    pub fn run(&self) -> Result<()> {
        let spec = MapRun {
            map: MapSpec {
                params: self.params.load()?,
                model: self.dynamics.model,
                current: self.dynamics.current,
                duty: self.dynamics.duty,
                f: self.plane.f,
                im: self.plane.im,
                ic: self.ic,
                ensemble: Ensemble::default(),
            },
            ensemble: self.ensemble.map(|k| k as usize),
            perturb: self.perturb,
            min_confidence: self.min_confidence,
            ics: self.ics as usize,
            floquet: self.floquet,
            overlay: self.overlay.clone(),
            shard: self.tiles.shard,
            tile: self.tiles.tile.map(|t| t as usize),
            engine_choice: Some(self.engine.choice()),
        };
        let map = spec.spec()?;
        let plan = self.plan.plan(&self.dynamics)?;
        self.plan.check_time(map.f.centres()[0]);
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
            resume: self.tiles.resume,
            max_steps: self.plan.max_steps,
            ..Dest::new(&self.out)
        };
        let quiet = self.engine.quiet;
        let (total, unit) = spec.progress(engine.as_ref())?;
        let bar = Bar::new(total, unit, quiet);
        // A tiled map stops between tiles at the first signal; an in-memory one at once.
        let outcome = if spec.ics > 1 {
            map::run(&spec, &plan, engine.as_ref(), &dest, &bar)
        } else {
            map::run(
                &spec,
                &plan,
                engine.as_ref(),
                &dest,
                &signal::TileStops::new(&bar),
            )
        };
        bar.finish();
        match outcome? {
            MapReport::Multistability(summary) => {
                if !quiet {
                    report(&summary, 0);
                }
                println!("wrote {}", self.out.display());
            }
            MapReport::Shard(run) => println!(
                "shard {}/{}: {} tiles in {}; assemble the shards with `magpend merge DIR... --out OUT`",
                spec.shard.index,
                spec.shard.count,
                run.tiles,
                self.out.display()
            ),
            MapReport::Map {
                run,
                summary,
                floquet,
                overlay,
            } => {
                if !quiet {
                    report(&summary, run.resumed);
                }
                if let Some(fl) = floquet {
                    eprintln!(
                        "floquet: {} periodic cells refined, {} failed{} ({} not periodic) in {:.1} s",
                        fl.refined,
                        fl.failed_total(),
                        if fl.failed.is_empty() {
                            String::new()
                        } else {
                            format!(" ({:?})", fl.failed)
                        },
                        fl.not_periodic,
                        fl.wall_s
                    );
                }
                if let Some(d) = overlay {
                    eprintln!("overlay: {} curves; {}", d.curves, d.agreement.line());
                }
                println!("wrote {}", self.out.display());
            }
        }
        Ok(())
    }
}

/// One line on stderr: size, time, rate, engine and label shares.
pub fn report(map: &MapSummary, resumed: usize) {
    let total = (map.shape[0] * map.shape[1]) as f64;
    let shares: Vec<String> = map
        .counts
        .iter()
        .filter(|&&(_, n)| n > 0)
        .map(|&(l, n)| format!("{} {:.1}%", label_name(l), 100.0 * n as f64 / total))
        .collect();
    eprintln!(
        "{}x{} map in {:.1} s ({:.2e} instance-steps/s, {}{}): {}",
        map.shape[1],
        map.shape[0],
        map.wall_s,
        map.rate(),
        map.engine,
        if resumed > 0 {
            format!(", {resumed} tiles resumed")
        } else {
            String::new()
        },
        shares.join(", ")
    );
    if let Some(e) = &map.ensemble {
        eprintln!(
            "ensemble of {} runs per cell: {:.1}% of cells uncertain (confidence < {}), {:.1}% certain (confidence 1), {:.1}% transient-limited",
            e.members,
            100.0 * e.uncertain_share,
            e.min_confidence,
            100.0 * e.certain_share,
            100.0 * e.transient_limited_share
        );
    }
}
