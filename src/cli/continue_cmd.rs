//! `magpend continue`: pseudo-arclength continuation of a periodic orbit along I_m or f, with its
//! folds, period doublings, Neimark–Sacker and branch points, branch switching at period doublings,
//! and the explanation of a sweep's jumps.

use super::common::{DynamicsArgs, ParamArgs};
use super::orbit::cli_error;
use super::parse;
use super::progress::Lines;
use crate::orbit::branch::EndReason;
use crate::orbit::{ContinuationSettings, Direction, Parameter};
use crate::products::continuation::{self, AxisRange, ContinueFrom, ContinueResult, ContinueSpec};
use crate::products::driver::Dest;
use crate::products::orbit::cost;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Which way to continue.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DirectionArg {
    /// Towards larger values first.
    Up,
    /// Towards smaller values first.
    Down,
    /// Both ways.
    Both,
}

/// Arguments of `magpend continue`.
#[derive(Args, Debug)]
pub struct ContinueCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// The continued parameter and its range: `im:MIN:MAX` (A) or `f:MIN:MAX` (Hz). Along f the
    /// steps per period N stay fixed, chosen by the step rule at MIN (so dt ≤ --dt-max everywhere).
    #[arg(long, value_name = "im|f:MIN:MAX", value_parser = AxisRange::parse, allow_hyphen_values = true)]
    axis: AxisRange,
    /// Fixed frequency of an I_m continuation, Hz [default: 3.2, or the orbit.json's].
    #[arg(long = "f", value_name = "HZ", value_parser = parse::positive, allow_negative_numbers = true)]
    f: Option<f64>,
    /// Fixed amplitude of an f continuation, A [default: 0.2, or the orbit.json's].
    #[arg(long = "im", value_name = "AMPS", value_parser = parse::finite, allow_negative_numbers = true)]
    im: Option<f64>,
    /// The start: an orbit.json of `magpend orbit`; THETA0,OMEGA0 (rad, rad/s), an initial condition
    /// run for --transient periods at --start; or a `magpend sweep` directory (one orbit per stable
    /// segment of its branches).
    #[arg(
        long,
        value_name = "ORBIT.JSON|THETA0,OMEGA0|SWEEP_DIR",
        allow_hyphen_values = true
    )]
    from: String,
    /// The continued parameter's value where THETA0,OMEGA0 starts [default: MIN].
    #[arg(long, value_name = "VALUE", value_parser = parse::finite, allow_negative_numbers = true)]
    start: Option<f64>,
    /// The orbit's period for a THETA0,OMEGA0 start (detected after the transient when absent).
    #[arg(long, value_name = "P", value_parser = parse::count)]
    period: Option<u32>,
    /// Periods of transient for a THETA0,OMEGA0 start [default: 100 s of simulated time, at least 100].
    #[arg(long, value_name = "PERIODS", value_parser = parse::periods)]
    transient: Option<u64>,
    /// Which way to continue from the start.
    #[arg(long, value_enum, default_value_t = DirectionArg::Both)]
    direction: DirectionArg,
    /// Switch onto the period-2p branch at every period doubling, following cascades up to this
    /// period (e.g. 16, at most 64); 0: no switching.
    #[arg(long, value_name = "P", default_value_t = 0)]
    switch_pd: u32,
    /// Most points per branch and direction.
    #[arg(long, value_name = "N", default_value_t = 2000, value_parser = parse::count)]
    max_points: u32,
    /// Largest continuation step (arclength in rad, units of 2πf rad/s, and A or Hz).
    #[arg(long, value_name = "DS", default_value_t = 0.02, value_parser = parse::positive)]
    ds_max: f64,
    /// Bifurcation points are located to this in the parameter (A or Hz).
    #[arg(long, value_name = "TOL", default_value_t = 1e-8, value_parser = parse::positive)]
    locate_tol: f64,
    /// A `magpend sweep` directory of the same axis and fixed value: its points are drawn over
    /// branch.png and every jump of its branches is explained (fold, period doubling, basin escape).
    #[arg(long, value_name = "DIR")]
    overlay_sweep: Option<PathBuf>,
    /// Refuse a branch (or the start's orbit search) of more RK4 steps than this (points ×
    /// corrector solves × period × N, estimated before the run; about 1e7 steps/s on one core).
    #[arg(long, value_name = "STEPS", default_value_t = cost::DEFAULT_MAX_STEPS, value_parser = parse::big_count)]
    max_steps: u64,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

fn to_direction(d: DirectionArg) -> Direction {
    match d {
        DirectionArg::Up => Direction::Up,
        DirectionArg::Down => Direction::Down,
        DirectionArg::Both => Direction::Both,
    }
}

impl ContinueCmd {
    /// Runs the continuation, prints its bifurcations and writes branch.csv, bifurcations.json
    /// and branch.png.
    pub fn run(&self) -> Result<()> {
        let from = ContinueFrom::parse(&self.from).map_err(anyhow::Error::msg)?;
        let spec = ContinueSpec {
            params: self
                .params
                .params
                .is_some()
                .then(|| self.params.load())
                .transpose()?,
            model: self.dynamics.model,
            current: self.dynamics.current,
            duty: self.dynamics.duty,
            dt_max: self.dynamics.dt_max,
            min_steps: self.dynamics.min_steps,
            axis: self.axis,
            f: self.f,
            im: self.im,
            from,
            start: self.start,
            period: self.period.map(|p| p as usize),
            transient: self.transient,
            direction: to_direction(self.direction),
            switch_pd: self.switch_pd as usize,
            settings: ContinuationSettings {
                max_points: self.max_points as usize,
                ds_max: self.ds_max,
                locate_tol: self.locate_tol,
                ..ContinuationSettings::default()
            },
            overlay_sweep: self.overlay_sweep.clone(),
            max_steps: self.max_steps,
        };
        let dest = Dest {
            force: self.force,
            max_steps: self.max_steps,
            ..Dest::new(&self.out)
        };
        let report = continuation::run(&spec, &dest, &Lines).map_err(cli_error)?;
        print!("{}", summary(&report.result, report.axis, report.n.get()));
        println!(
            "{} branches in {:.1} s; wrote {}",
            report.result.branches.len(),
            report.wall_s,
            self.out.display()
        );
        Ok(())
    }
}

fn end_text(r: &EndReason) -> String {
    match r {
        EndReason::RangeEnd => "range end".into(),
        EndReason::MaxPoints => "--max-points".into(),
        EndReason::StepTooSmall(m) => format!("step too small ({m})"),
        EndReason::Stopped(m) => m.clone(),
    }
}

/// The printed summary of a continuation.
pub fn summary(res: &ContinueResult, axis: Parameter, n: u32) -> String {
    let unit = axis.unit();
    let mut s = format!(
        "N = {n} steps per period along the run (dt {:.4e} s at MIN, {:.4e} s at MAX)\n",
        res.dt_range.0, res.dt_range.1
    );
    for (i, r) in res.branches.iter().enumerate() {
        let b = &r.branch;
        let [lo, hi] = b.parameter_span();
        let from = match (r.parent, r.born_at) {
            (Some(p), Some(v)) => format!(", from branch {p} at {v:.8} {unit}"),
            _ => String::new(),
        };
        s += &format!(
            "branch {i}: period {}, {} points, {} {lo:.6}..{hi:.6} {unit}{from}; ends: {}; {}\n",
            b.period,
            b.points.len(),
            axis.name(),
            end_text(&b.ends[0].reason),
            end_text(&b.ends[1].reason)
        );
        for x in &b.bifurcations {
            let mu = x.floquet.multipliers;
            s += &format!(
                "  {} {} = {:.10} {unit} (bracket {:.1e}{}): μ = {:.6}{:+.6}i, {:.6}{:+.6}i; {} → {}{}\n",
                x.kind.short(),
                axis.name(),
                x.parameter,
                x.bracket,
                if x.located { "" } else { ", not fully located" },
                mu[0].re,
                mu[0].im,
                mu[1].re,
                mu[1].im,
                if x.stable_before { "stable" } else { "unstable" },
                if x.stable_after { "stable" } else { "unstable" },
                x.note.as_deref().map(|n| format!(" ({n})")).unwrap_or_default()
            );
        }
    }
    if !res.jumps.is_empty() {
        s += "jumps of the sweep:\n";
        for j in &res.jumps {
            let kind = j.kind.name();
            s += &format!(
                "  {} {} → {} {unit} (period {} → {}): {kind}; {}\n",
                j.sweep, j.from, j.to, j.periods[0], j.periods[1], j.note
            );
        }
    }
    if !res.doublings.is_empty() {
        let d: Vec<String> = res
            .doublings
            .iter()
            .map(|d| format!("P{}→P{} at {:.10}", d.period, 2 * d.period, d.parameter))
            .collect();
        s += &format!("cascade: {}\n", d.join(", "));
        if !res.ratios.is_empty() {
            let r: Vec<String> = res.ratios.iter().map(|r| format!("{r:.4}")).collect();
            s += &format!(
                "ratios of successive doubling intervals: {}\n",
                r.join(", ")
            );
        }
    }
    for f in &res.failed {
        s += &format!("failed: {f}\n");
    }
    s
}
