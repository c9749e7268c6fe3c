//! `magpend map`: the (f, I_m) periodicity map of the paper's Figs 16 and 17.

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs, TileArgs};
use super::parse::{self, AxisSpec};
use super::progress::{Bar, Lines};
use super::signal;
use crate::engine::Engine;
use crate::job::tiles::Shard;
use crate::job::Plan;
use crate::observe::{Counter, Observer};
use crate::orbit::NewtonSettings;
use crate::products::map::{self, label_name, DirOutcome, DirRun, Ensemble, MapSpec, MapSummary};
use crate::products::{multistability, overlay};
use anyhow::{bail, Result};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend map`.
#[derive(Args, Debug, serde::Serialize)]
pub struct MapCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    #[serde(skip)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    #[serde(skip)]
    tiles: TileArgs,
    /// Frequency axis MIN:MAX:N in Hz (N cells, values at cell centres).
    #[arg(long = "f", value_name = "MIN:MAX:N", default_value = "0.2:10:48", value_parser = parse::axis)]
    f: AxisSpec,
    /// Current amplitude axis MIN:MAX:N in A (N cells, values at cell centres).
    #[arg(long = "im", value_name = "MIN:MAX:N", default_value = "0:5:48", value_parser = parse::axis, allow_hyphen_values = true)]
    im: AxisSpec,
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
    #[serde(skip)]
    estimate: bool,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-map")]
    #[serde(skip)]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    #[serde(skip)]
    force: bool,
}

impl MapCmd {
    /// Computes the map (tile by tile, into a run directory under `--out`) and writes its outputs.
    pub fn run(&self) -> Result<()> {
        let spec = MapSpec::builder()
            .params(self.params.load()?)
            .model(self.dynamics.model)
            .current(self.dynamics.current)
            .duty(self.dynamics.duty)
            .f_axis(self.f)
            .im_axis(self.im)
            .ic(self.ic)
            .ensemble(match self.ensemble {
                Some(k) => Ensemble::circle(k as usize, self.perturb),
                None => Ensemble::default(),
            })
            .build()?;
        if !(self.perturb.is_finite() && self.perturb >= 0.0) {
            bail!(
                "--perturb {} is invalid: expected a size >= 0 (rad, rad/s)",
                self.perturb
            );
        }
        if !(0.0..=1.0).contains(&self.min_confidence) {
            bail!(
                "--min-confidence {} is out of range: expected a share in [0, 1]",
                self.min_confidence
            );
        }
        if self.ics > 1 && self.ensemble.is_some() {
            bail!("--ics and --ensemble are two kinds of multi-IC map: expected one of them");
        }
        let plan = self.plan.plan(&self.dynamics)?;
        self.plan.check_time(spec.f.centres()[0]);
        if self.ics > 1
            && (self.tiles.shard != Shard::ALL || self.tiles.resume || self.tiles.tile.is_some())
        {
            bail!(
                "--ics {} maps are computed in memory: expected no --shard, --resume or --tile with them",
                self.ics
            );
        }
        if self.floquet
            && (self.ics > 1 || self.ensemble.is_some() || self.tiles.shard != Shard::ALL)
        {
            bail!("--floquet refines the cells of a whole single-IC map: expected --ics 1 and no --ensemble or --shard with it");
        }
        if self.overlay.is_some() && (self.ics > 1 || self.tiles.shard != Shard::ALL) {
            bail!("--overlay draws over the figures of a whole single-IC map: expected --ics 1 and no --shard with it");
        }
        let curves = match &self.overlay {
            // Read before the map is computed, so that a bad file fails at once.
            Some(path) => Some((path, overlay::read_curves(path)?)),
            None => None,
        };
        map::check_memory(&spec, self.ics as usize * spec.members())?;
        let engine = self.engine.engine()?;
        if self.estimate {
            return self.estimate(&spec, &plan, engine.as_ref());
        }
        // A shard computes about 1/n of the cells.
        let shards = self.tiles.shard.count as u64;
        let members = (self.ics as u64).saturating_mul(spec.members() as u64);
        let per_f = (spec.im.n as u64).saturating_mul(members).div_ceil(shards);
        let groups: Vec<(f64, u64)> = spec.f.centres().into_iter().map(|f| (f, per_f)).collect();
        let kept = (spec.cells() as u64).saturating_mul(members);
        super::common::check_cost(&plan, &groups, engine.as_ref(), kept, self.plan.max_steps)?;
        let quiet = self.engine.quiet;
        let product = if self.ics > 1 { "map --ics" } else { "map" };
        // A tiled map's identity is its manifest (resume compares it); an in-memory one has only this.
        let settings = if self.ics > 1 {
            let mut s = super::common::run_settings(self, &spec.params)?;
            s["plan"] = serde_json::json!(plan);
            s
        } else {
            serde_json::Value::Null
        };
        let out = crate::io::outdir::claim_run(&self.out, product, &settings, self.force)?;
        if self.ics > 1 {
            let k = self.ics as usize;
            let bar = Bar::new((spec.cells() * k) as u64, "instances", quiet);
            let res = multistability::run_map(
                &self.out,
                &spec,
                &plan,
                engine.as_ref(),
                k,
                self.engine.settings(),
                &bar,
            );
            bar.finish();
            let (summary, _) = res?;
            out.finish()?;
            if !quiet {
                report(&summary, 0);
            }
            println!("wrote {}", self.out.display());
            return Ok(());
        }
        let shard = self.tiles.shard;
        let opts = DirRun {
            dir: &self.out,
            tile: self.tiles.tile.map(|t| t as usize),
            shard,
            resume: self.tiles.resume,
            settings: self.engine.settings(),
            min_confidence: self.min_confidence,
            floquet: self.floquet.then(NewtonSettings::default),
        };
        let k = spec.members() as u64;
        let bar = Bar::new(
            opts.cells(&spec, engine.as_ref()) * k,
            if k > 1 { "instances" } else { "cells" },
            quiet,
        );
        let observer = signal::TileStops::new(&bar);
        let outcome = map::run_in_dir(&spec, &plan, engine.as_ref(), &opts, &observer);
        bar.finish();
        let outcome = outcome?;
        let drawn = match (&outcome, &curves) {
            (DirOutcome::Map(..), Some((path, list))) => {
                Some(overlay::draw_in_place(&self.out, path, list)?)
            }
            _ => None,
        };
        out.finish()?;
        match outcome {
            DirOutcome::Shard(run) => println!(
                "shard {}/{}: {} tiles in {}; assemble the shards with `magpend merge DIR... --out OUT`",
                shard.index,
                shard.count,
                run.tiles,
                self.out.display()
            ),
            DirOutcome::Map(run, summary, floquet) => {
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
                if let Some(d) = drawn {
                    eprintln!("overlay: {} curves; {}", d.curves, d.agreement.line());
                }
                println!("wrote {}", self.out.display());
            }
        }
        Ok(())
    }
}

impl MapCmd {
    /// `--estimate`: the library's estimate of the map, printed on stdout.
    fn estimate(&self, spec: &MapSpec, plan: &Plan, engine: &dyn Engine) -> Result<()> {
        let opts = map::EstimateRun {
            tile: self.tiles.tile.map(|t| t as usize),
            shard: self.tiles.shard,
            choice: &self.engine.choice(),
            max_steps: self.plan.max_steps,
            ics: self.ics as usize,
            floquet: self.floquet,
        };
        let lines: &dyn Observer = if self.engine.quiet {
            &Counter::default()
        } else {
            &Lines
        };
        print!("{}", map::estimate(spec, plan, engine, &opts, lines)?);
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
