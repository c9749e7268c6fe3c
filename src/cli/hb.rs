//! `magpend hb`: harmonic-balance amplitudes against I_m at a fixed f (Figs 6 and 19): the printed
//! formulas (eqs. 20–21 sine, 125–127 square) in both readings of their ω, the numerical Galerkin
//! balance of the same truncated equation, and, with `--simulate`, simulated amplitudes.

use super::common::{DynamicsArgs, ParamArgs};
use super::parse::{self, PointRange};
use crate::analysis::harmonic_balance::{self as hb, A2Reading, Drive, HbSolution, Omega};
use crate::io;
use crate::model::{CurrentKind, Params};
use crate::render::plot::{write_png, Mark, XyFigure};
use crate::trajectory::{simulate, TrajectorySpec};
use anyhow::{bail, Result};
use clap::Args;
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde_json::json;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Simulated time discarded before measuring, seconds (periodic orbits contract at 0.15–0.25 1/s).
pub const DEFAULT_TRANSIENT_SECONDS: f64 = 100.0;

/// Arguments of `magpend hb`.
#[derive(Args, Debug)]
pub struct HbCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// `--current` sine (eqs. 18–21) or square (eqs. 122–127, duty 0.5); `--model` and the step
    /// options apply to `--simulate` only (the balance is of model charges).
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Forcing frequency f, Hz.
    #[arg(long = "f", value_name = "HZ", default_value_t = 3.2, value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Current amplitudes I_m: MIN:MAX:N in amperes, N points with both ends included.
    #[arg(long, value_name = "MIN:MAX:N", default_value = "0.01:1:100", value_parser = parse::point_range, allow_hyphen_values = true)]
    im_range: PointRange,
    /// Also simulate each I_m (in parallel) and overlay θm = (max θ − min θ)/2 and the mean θ.
    #[arg(long)]
    simulate: bool,
    /// Initial condition of the simulations THETA0,OMEGA0 (rad, rad/s); default 0.1,0 for sine and
    /// 0.3,-0.5 (the positive side well, Fig 20b) for square.
    #[arg(long, value_name = "THETA0,OMEGA0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: Option<[f64; 2]>,
    /// Simulated time discarded before measuring, seconds (rounded up to whole periods).
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_TRANSIENT_SECONDS, value_parser = parse::positive, allow_negative_numbers = true)]
    transient_seconds: f64,
    /// Periods over which θm and the mean are measured.
    #[arg(long, value_name = "PERIODS", default_value_t = 40, value_parser = parse::count, allow_negative_numbers = true)]
    periods: u32,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-hb")]
    out: PathBuf,
}

/// The simulated amplitude (max − min)/2 and mean of θ over the recorded window, rad.
pub fn simulated_amplitude(params: &Params, spec: &TrajectorySpec) -> (f64, f64) {
    let tr = simulate(params, spec);
    if tr.diverged || tr.theta.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (lo, hi) = tr
        .theta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &t| {
            (l.min(t), h.max(t))
        });
    let n = tr.theta.len() - 1; // the last sample repeats the first phase
    (
        0.5 * (hi - lo),
        tr.theta[..n].iter().sum::<f64>() / n as f64,
    )
}

/// The printed square-current amplitude θ1m and mean θ0 (eqs. 125–127) at angular frequency
/// `omega`, with the paper's fallback φ = 0 in the A coefficients where eq. 125 has no root.
fn printed_square(p: &Params, im: f64, omega: f64, reading: A2Reading) -> [f64; 2] {
    let (a, b) = hb::square_coefficients(p, im, omega, PI / 4.0, reading);
    let mut theta_m = hb::quartic_roots(a)[0];
    if theta_m.is_nan() {
        theta_m = hb::quartic_roots(hb::square_coefficients(p, im, omega, 0.0, reading).0)[0];
    }
    [theta_m, hb::square_mean(b, theta_m)]
}

impl HbCmd {
    /// Computes the curves and writes the outputs.
    pub fn run(&self) -> Result<()> {
        let p = self.params.load()?;
        let kind = self.dynamics.current;
        if kind == CurrentKind::Dc {
            bail!("--current dc has no harmonic balance: expected sine or square");
        }
        if kind == CurrentKind::Square && self.dynamics.duty != 0.5 {
            bail!(
                "--duty {} is not the duty of eq. 122: expected 0.5 for hb",
                self.dynamics.duty
            );
        }
        io::atomic::prepare_dir(&self.out)?;
        let ims = self.im_range.points();
        let f = self.f;
        let (w_forcing, w_response) = (Omega::Forcing.value(f), Omega::Response.value(f));
        let (header, mut rows): (Vec<&str>, Vec<Vec<f64>>) = match kind {
            CurrentKind::Sine => (
                vec![
                    "im_A",
                    "theta1m_printed_w2pif_rad",
                    "theta2m_printed_w2pif_rad",
                    "theta1m_wpif_rad",
                    "theta2m_wpif_rad",
                    "galerkin_theta_m_rad",
                ],
                ims.par_iter()
                    .map(|&im| {
                        let a = hb::quartic_roots(hb::sine_coefficients(&p, im, w_forcing));
                        let b = hb::quartic_roots(hb::sine_coefficients(&p, im, w_response));
                        let g = hb::galerkin(&p, Drive::Sine, im, f);
                        let g = g.last().map_or(f64::NAN, |s| s.theta_m);
                        vec![im, a[0], a[1], b[0], b[1], g]
                    })
                    .collect(),
            ),
            _ => (
                vec![
                    "im_A",
                    "theta_m_printed_w2pif_rad",
                    "theta0_printed_w2pif_rad",
                    "theta_m_eta2_wpif_rad",
                    "theta0_eta2_wpif_rad",
                    "galerkin_side_theta_m_rad",
                    "galerkin_side_theta0_rad",
                    "galerkin_symmetric_theta_m_rad",
                ],
                ims.par_iter()
                    .map(|&im| {
                        let a = printed_square(&p, im, w_forcing, A2Reading::Printed);
                        let b = printed_square(&p, im, w_response, A2Reading::EtaSquared);
                        let g = hb::galerkin(&p, Drive::Square { phi: PI / 4.0 }, im, f);
                        let side = g
                            .iter()
                            .filter(|s| s.theta0 > 1e-6)
                            .max_by(|x, y| x.theta0.total_cmp(&y.theta0));
                        let sym = g.iter().rfind(|s| s.theta0.abs() <= 1e-6);
                        let nan = HbSolution {
                            theta_m: f64::NAN,
                            theta0: f64::NAN,
                        };
                        let (side, sym) = (side.unwrap_or(&nan), sym.unwrap_or(&nan));
                        vec![
                            im,
                            a[0],
                            a[1],
                            b[0],
                            b[1],
                            side.theta_m,
                            side.theta0,
                            sym.theta_m,
                        ]
                    })
                    .collect(),
            ),
        };
        let mut header = header;
        let ic = self.ic.unwrap_or(if kind == CurrentKind::Sine {
            [0.1, 0.0]
        } else {
            [0.3, -0.5]
        });
        let n = self.dynamics.steps(f);
        let transient = (self.transient_seconds * f).ceil() as u64;
        if self.simulate {
            header.extend(["sim_theta_m_rad", "sim_mean_theta_rad"]);
            let sims: Vec<(f64, f64)> = ims
                .par_iter()
                .map(|&im| {
                    let spec = TrajectorySpec {
                        model: self.dynamics.model,
                        current: self.dynamics.current(im),
                        f,
                        ic,
                        transient,
                        periods: self.periods as u64,
                        n,
                    };
                    simulated_amplitude(&p, &spec)
                })
                .collect();
            for (row, s) in rows.iter_mut().zip(sims) {
                row.extend([s.0, s.1]);
            }
        }
        io::csv::write_table(&self.out.join("hb.csv"), &header, rows.iter().cloned())?;
        self.figure(kind, &rows)?;
        io::sidecar::write(
            &self.out.join("meta.json"),
            &p,
            json!({
                "command": "hb",
                "settings": {
                    "current": kind, "f_Hz": f, "im_range_A": self.im_range,
                    "im_range_convention": "N points from MIN to MAX, both ends included",
                    "simulate": self.simulate, "simulation_model": self.dynamics.model,
                    "ic": {"theta0_rad": ic[0], "omega0_rad_per_s": ic[1]},
                    "transient_periods": transient, "transient_s": transient as f64 / f,
                    "measured_periods": self.periods, "steps_per_period": n.get(),
                },
                "readings": {
                    "w2pif": "the printed coefficients with omega = 2 pi f, the forcing of eq. 18/123",
                    "wpif": "omega = pi f, the response frequency of the ansatz (eq. 19/124): agrees with galerkin",
                    "eta2": "eq. 125B's A2 with 4 eta^2 (1 - 9 phi^2) instead of the printed 4 eta (1 - 9 phi^2)",
                    "fallback": "square: where eq. 125 has no root, phi = 0 in the A coefficients (section 4.1)",
                    "galerkin": "numerical harmonic balance of the truncated eq. 18/123 with ansatz 19/124",
                },
            }),
        )?;
        println!("wrote {}", self.out.display());
        Ok(())
    }

    /// hb.png: the analytical curves, the Galerkin points and the simulation.
    fn figure(&self, kind: CurrentKind, rows: &[Vec<f64>]) -> Result<()> {
        let col = |k: usize| rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
        let blue = RGBColor(20, 60, 200);
        let red = RGBColor(210, 40, 30);
        let green = RGBColor(20, 150, 60);
        let black = RGBColor(0, 0, 0);
        let (title, last) = match kind {
            CurrentKind::Sine => ("sine current, eqs. 18–21 (Fig 6)", 6),
            _ => ("square current, eqs. 122–127 (Fig 19)", 8),
        };
        let mut fig = XyFigure::new(
            format!("Harmonic balance, {title}, f = {} Hz", self.f),
            "current amplitude I_m (A)",
            "θm, θ0 (rad)",
        );
        fig = match kind {
            CurrentKind::Sine => fig
                .with(
                    col(1),
                    Mark::Line(2),
                    blue,
                    Some("θ1m eq. 21 as printed, ω = 2πf"),
                )
                .with(col(3), Mark::Line(2), red, Some("θ1m eq. 21 with ω = πf"))
                .with(col(5), Mark::Dots(3), green, Some("Galerkin of eq. 18")),
            _ => fig
                .with(
                    col(1),
                    Mark::Line(2),
                    blue,
                    Some("θm eq. 126 as printed, ω = 2πf"),
                )
                .with(
                    col(3),
                    Mark::Line(2),
                    red,
                    Some("θm eq. 126, ω = πf, 4η² in A2"),
                )
                .with(
                    col(4),
                    Mark::Dashed(2),
                    red,
                    Some("θ0 eq. 127, ω = πf, 4η² in A2"),
                )
                .with(
                    col(5),
                    Mark::Dots(3),
                    green,
                    Some("Galerkin of eq. 123: θm"),
                )
                .with(
                    col(6),
                    Mark::Dots(2),
                    RGBColor(150, 40, 170),
                    Some("Galerkin of eq. 123: θ0"),
                ),
        };
        if self.simulate {
            let m = self.dynamics.model.name();
            fig = fig.with(
                col(last),
                Mark::Dots(4),
                black,
                Some(&format!("simulated θm, model {m}")),
            );
            if kind == CurrentKind::Square {
                fig = fig.with(
                    col(last + 1),
                    Mark::Dots(2),
                    RGBColor(230, 140, 0),
                    Some(&format!("simulated mean θ, model {m}")),
                );
            }
        }
        let ys = rows
            .iter()
            .flat_map(|r| r[1..].iter().copied())
            .filter(|v| v.is_finite() && v.abs() < 2.0);
        let (lo, hi) = crate::render::plot::fit_range(ys);
        fig.y_range = Some((lo.min(0.0), hi));
        write_png(&self.out.join("hb.png"), &fig)
    }
}
