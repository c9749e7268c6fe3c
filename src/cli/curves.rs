//! `magpend curves`: curves of folds, period doublings and Neimark–Sacker points in the (f, I_m)
//! plane, continued in two parameters from the points of `magpend continue` or from a map's label
//! boundaries.

use super::orbit::cli_error;
use super::parse;
use super::progress::Bar;
use crate::orbit::curve::{CurvePoint, ParamBox};
use crate::orbit::{BifurcationKind, ContinuationSettings};
use crate::products::curves::{self, parse_box, CurvesFrom, CurvesResult, CurvesSpec};
use crate::products::driver::Dest;
use crate::products::orbit::cost;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Which curves to trace.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KindArg {
    /// Folds (a multiplier +1).
    Fold,
    /// Period doublings (a multiplier −1).
    Pd,
    /// Neimark–Sacker points (a complex pair on the unit circle).
    Ns,
    /// All three.
    All,
}

impl KindArg {
    fn kinds(self) -> Vec<BifurcationKind> {
        match self {
            KindArg::Fold => vec![BifurcationKind::Fold],
            KindArg::Pd => vec![BifurcationKind::PeriodDoubling],
            KindArg::Ns => vec![BifurcationKind::NeimarkSacker],
            KindArg::All => vec![
                BifurcationKind::Fold,
                BifurcationKind::PeriodDoubling,
                BifurcationKind::NeimarkSacker,
            ],
        }
    }
}

/// Arguments of `magpend curves`.
#[derive(Args, Debug)]
pub struct CurvesCmd {
    /// Seeds: the bifurcations.json of `magpend continue` (or its directory); the model, current,
    /// parameter set and step settings are the file's.
    #[arg(long, value_name = "BIFURCATIONS.JSON", conflicts_with = "seed_from")]
    from: Option<PathBuf>,
    /// Seeds from a `magpend map` directory: every pair of adjacent cells labelled p and 2p (or p
    /// and chaotic) is located by continuing the p-cell's orbit (Newton from its final state)
    /// towards the other centre in one parameter; the first loss of stability found starts a
    /// curve, unless a curve already traced crosses the pair or passes through the point (then
    /// they are merged). Model, current, parameter set and step settings are the map's.
    #[arg(long, value_name = "MAPDIR")]
    seed_from: Option<PathBuf>,
    /// Which curves to trace.
    #[arg(long, value_enum, default_value_t = KindArg::All)]
    kind: KindArg,
    /// The box FMIN:FMAX:IMIN:IMAX (Hz, A) the curves stay in [default: with --seed-from the map's
    /// extent; with --from f from half the lowest seed frequency to twice the highest (within
    /// 0.2–10 Hz) and I_m 0–5 A]. N steps per period is fixed along every curve, by the step rule
    /// at FMIN (so dt <= --dt-max in the whole box).
    #[arg(long = "box", value_name = "FMIN:FMAX:IMIN:IMAX", value_parser = parse_box)]
    bx: Option<ParamBox>,
    /// Largest RK4 step, seconds [default: the source's, else 2.5e-4].
    #[arg(long, value_name = "SECONDS", value_parser = parse::positive, allow_negative_numbers = true)]
    dt_max: Option<f64>,
    /// Least RK4 steps per period [default: the source's, else 200].
    #[arg(long, value_name = "STEPS", value_parser = parse::count)]
    min_steps: Option<u32>,
    /// Most points per curve and direction.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = parse::count)]
    max_points: u32,
    /// Largest continuation step (arclength in rad, units of 2πf rad/s, Hz and A).
    #[arg(long, value_name = "DS", default_value_t = 0.02, value_parser = parse::positive)]
    ds_max: f64,
    /// Codimension-two points are located to this in f (Hz) and I_m (A).
    #[arg(long, value_name = "TOL", default_value_t = 1e-8, value_parser = parse::positive)]
    locate_tol: f64,
    /// Most curves traced (further seeds are listed as skipped).
    #[arg(long, value_name = "N", default_value_t = 64, value_parser = parse::count)]
    max_curves: u32,
    /// Refuse a curve (or a map boundary pair's location) of more RK4 steps than this (points ×
    /// corrector solves × period × N, estimated before the run; about 1e7 steps/s on one core).
    #[arg(long, value_name = "STEPS", default_value_t = cost::DEFAULT_MAX_STEPS, value_parser = parse::big_count)]
    max_steps: u64,
    /// Output directory: curves.json, curves.csv, curves.png, meta.json.
    #[arg(long, value_name = "DIR", default_value = "out-curves")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
    /// No progress bar or per-curve lines.
    #[arg(long)]
    quiet: bool,
}

impl CurvesCmd {
    /// Reads the seeds' source, traces the curves, writes the outputs and prints a summary.
    pub fn run(&self) -> Result<()> {
        let (from, what) = match (&self.from, &self.seed_from) {
            (Some(path), _) => (CurvesFrom::Bifurcations(path.clone()), "seeds"),
            (None, Some(dir)) => (CurvesFrom::Map(dir.clone()), "cell pairs"),
            (None, None) => {
                anyhow::bail!("expected --from BIFURCATIONS.JSON or --seed-from MAPDIR")
            }
        };
        let spec = CurvesSpec {
            kinds: self.kind.kinds(),
            bx: self.bx,
            dt_max: self.dt_max,
            min_steps: self.min_steps,
            settings: ContinuationSettings {
                max_points: self.max_points as usize,
                ds_max: self.ds_max,
                locate_tol: self.locate_tol,
                ..ContinuationSettings::curves()
            },
            max_curves: self.max_curves as usize,
            max_steps: self.max_steps,
            ..CurvesSpec::new(from)
        };
        let dest = Dest {
            force: self.force,
            max_steps: self.max_steps,
            ..Dest::new(&self.out)
        };
        let bar = Bar::new(0, what, self.quiet);
        let report = curves::run(&spec, &dest, &bar);
        bar.finish();
        let report = report.map_err(cli_error)?;
        print!("{}", summary(&report.result));
        println!(
            "{} curves from {} in {:.1} s; wrote {}",
            report.result.curves.len(),
            report.source.display(),
            report.wall_s,
            self.out.display()
        );
        Ok(())
    }
}

/// The printed summary of a `curves` run.
pub fn summary(res: &CurvesResult) -> String {
    let mut s = format!(
        "box f {}..{} Hz, I_m {}..{} A; N = {} steps per period (dt <= {:.4e} s)\n",
        res.bx.f.0,
        res.bx.f.1,
        res.bx.im.0,
        res.bx.im.1,
        res.n.get(),
        res.n.step(res.bx.f.0)
    );
    for c in &res.curves {
        let span = |get: fn(&CurvePoint) -> f64| {
            c.points
                .iter()
                .map(get)
                .fold([f64::INFINITY, f64::NEG_INFINITY], |[a, b], v| {
                    [a.min(v), b.max(v)]
                })
        };
        let [f0, f1] = span(|p| p.f);
        let [i0, i1] = span(|p| p.im);
        s += &format!(
            "curve {}: {} P{}, {} points, f {f0:.6}..{f1:.6} Hz, I_m {i0:.6}..{i1:.6} A{}; {} seeds; ends: {}; {}\n",
            c.id,
            c.kind.short(),
            c.period,
            c.points.len(),
            if c.closed { ", closed" } else { "" },
            c.seeds.len(),
            c.ends[0],
            c.ends[1]
        );
        for x in &c.codim2 {
            s += &format!(
                "  {} at f = {:.8} Hz, I_m = {:.8} A\n",
                x.kind.name(),
                x.f,
                x.im
            );
        }
    }
    if let Some(p) = &res.pairs {
        s += &format!(
            "map boundary pairs: {} ({} crossed by a traced curve, {} merged, {} started a curve, {} without a seed)\n",
            p.total,
            p.crossed,
            p.merged,
            p.traced,
            p.failed.values().sum::<usize>()
        );
        for (why, n) in &p.failed {
            s += &format!("  {n} pairs: {why}\n");
        }
    }
    for k in &res.skipped {
        s += &format!("skipped: {k}\n");
    }
    s
}
