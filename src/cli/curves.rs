//! `magpend curves`: curves of folds, period doublings and Neimark–Sacker points in the (f, I_m)
//! plane, continued in two parameters from the points of `magpend continue` or from a map's label
//! boundaries.

use super::parse;
use super::progress::Bar;
use crate::orbit::curve::command::{default_box, run_curves, CurvesRequest, CurvesStart};
use crate::orbit::curve::inputs::{read_bifurcations, read_map};
use crate::orbit::curve::outputs::write_curves;
use crate::orbit::curve::seeds::boundary_pairs;
use crate::orbit::curve::{CurveSettings, CurvesResult, ParamBox};
use crate::orbit::BifurcationKind;
use anyhow::Result;
use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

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

/// Parses `FMIN:FMAX:IMIN:IMAX` (Hz, A; 0 < FMIN < FMAX, 0 ≤ IMIN < IMAX).
pub fn param_box(s: &str) -> Result<ParamBox, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 4 {
        return Err(format!(
            "'{s}' is not FMIN:FMAX:IMIN:IMAX (Hz, A; e.g. 2:4:0:2)"
        ));
    }
    let v = parts
        .iter()
        .map(|p| parse::finite(p))
        .collect::<Result<Vec<f64>, String>>()?;
    let bx = ParamBox {
        f: (v[0], v[1]),
        im: (v[2], v[3]),
    };
    bx.validate().map_err(|e| format!("'{s}': {e}"))?;
    Ok(bx)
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
    #[arg(long = "box", value_name = "FMIN:FMAX:IMIN:IMAX", value_parser = param_box)]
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
        let kinds = self.kind.kinds();
        let (start, params, source) = match (&self.from, &self.seed_from) {
            (Some(path), _) => {
                let file = read_bifurcations(path)?;
                let params = file.params.clone();
                (CurvesStart::Bifurcations(Box::new(file)), params, path)
            }
            (None, Some(dir)) => {
                let cells = read_map(dir)?;
                let params = cells.params.clone();
                (CurvesStart::Map(Box::new(cells)), params, dir)
            }
            (None, None) => {
                anyhow::bail!("expected --from BIFURCATIONS.JSON or --seed-from MAPDIR")
            }
        };
        let (total, what, title) = match &start {
            CurvesStart::Bifurcations(b) => (
                b.entries.iter().filter(|e| kinds.contains(&e.kind)).count(),
                "seeds",
                format!("{} {}", b.model.name(), b.current.name()),
            ),
            CurvesStart::Map(m) => (
                boundary_pairs(&m.label, m.im.n, m.f.n).len(),
                "cell pairs",
                format!("{} {}", m.model.name(), m.current.name()),
            ),
        };
        let bx = self.bx.unwrap_or_else(|| default_box(&start));
        let req = CurvesRequest {
            start,
            kinds: kinds.clone(),
            bx: Some(bx),
            dt_max: self.dt_max,
            min_steps: self.min_steps,
            settings: CurveSettings {
                max_points: self.max_points as usize,
                ds_max: self.ds_max,
                locate_tol: self.locate_tol,
                ..CurveSettings::default()
            },
            max_curves: self.max_curves as usize,
        };
        let run = json!({
            "from": self.from,
            "seed_from": self.seed_from,
            "kind": format!("{:?}", self.kind),
            "box": format!("{bx:?}"),
            "dt_max": self.dt_max,
            "min_steps": self.min_steps,
            "max_points": self.max_points,
            "ds_max": self.ds_max,
            "locate_tol": self.locate_tol,
            "max_curves": self.max_curves,
        });
        let out = crate::io::outdir::claim_run(&self.out, "curves", &run, self.force)?;
        let bar = Bar::new(total as u64, what, self.quiet);
        let started = Instant::now();
        let res = run_curves(&req, &bar);
        bar.finish();
        let res = res?;
        let wall = started.elapsed().as_secs_f64();
        write_curves(
            &self.out,
            &params,
            &res,
            &title,
            json!({
                "from": self.from,
                "seed_from": self.seed_from,
                "kinds": kinds,
                "box_given": self.bx.is_some(),
                "max_curves": self.max_curves,
                "curve_settings": req.settings,
            }),
            wall,
        )?;
        out.finish()?;
        print!("{}", summary(&res));
        println!(
            "{} curves from {} in {wall:.1} s; wrote {}",
            res.curves.len(),
            source.display(),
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
        let span = |get: fn(&crate::orbit::curve::CurvePoint) -> f64| {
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
