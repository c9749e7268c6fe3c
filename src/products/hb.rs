//! Harmonic-balance amplitudes against I_m at a fixed f (Figs 6 and 19), as `magpend hb` writes
//! them: the printed formulas (eqs. 20–21 sine, 125–127 square) in both readings of their ω, the
//! numerical Galerkin balance of the same truncated equation, and optionally simulated amplitudes
//! (`hb.csv`, `hb.png`, `meta.json`). The numerics are in [`crate::analysis::harmonic_balance`].

use super::driver::{self, Dest, ProductError};
use crate::analysis::harmonic_balance::{
    self as hb, galerkin, printed_square, simulated_amplitude, A2Reading, Drive, HbSolution, Omega,
};
use crate::integrate::StepsPerPeriod;
use crate::io;
use crate::job::PointRange;
use crate::model::{CurrentKind, Params, TorqueModel};
use crate::observe::Observer;
use crate::orbit::exact::{exact_curves, ExactCurve, ExactCurves, ExactPoint};
use crate::orbit::{ContinuationSettings, OrbitError, Strobe};
use crate::render::plot::{write_png, Mark, XyFigure};
use crate::trajectory::TrajectorySpec;
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde_json::json;
use std::f64::consts::PI;
use std::path::Path;

/// Simulated time discarded before measuring, seconds (periodic orbits contract at 0.15–0.25 1/s).
pub const DEFAULT_TRANSIENT_SECONDS: f64 = 100.0;

/// The simulations beside the balance, as integrated (made by [`HbSpec::simulation`]).
#[derive(Clone, Copy, Debug)]
pub struct HbSimulation {
    /// Torque model of the simulations.
    pub model: TorqueModel,
    /// Initial condition (θ0, ω0).
    pub ic: [f64; 2],
    /// Periods discarded before measuring.
    pub transient_periods: u64,
    /// Periods measured.
    pub periods: u32,
    /// Steps per period.
    pub n: StepsPerPeriod,
}

/// What `magpend hb` computes (the settings of its folder, too).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HbSpec {
    /// The parameter set.
    pub params: Params,
    /// `sine` (eqs. 18–21) or `square` (eqs. 122–127, duty 0.5).
    pub current: CurrentKind,
    /// Duty of the square current (must be 0.5, the duty of eq. 122).
    pub duty: f64,
    /// Forcing frequency, Hz.
    pub f: f64,
    /// The current amplitudes, A (both ends included).
    pub im_range: PointRange,
    /// Torque model of the simulations (the balance is of model charges).
    pub model: TorqueModel,
    /// Initial condition of the simulations (`None`: [`HbSpec::default_ic`] of the current).
    pub ic: Option<[f64; 2]>,
    /// Simulated time discarded before measuring, s (rounded up to whole periods).
    pub transient_seconds: f64,
    /// Periods over which θm and the mean are measured.
    pub periods: u32,
    /// Largest RK4 step of the simulations, s.
    pub dt_max: f64,
    /// Least steps per period of the simulations.
    pub min_steps: u32,
    /// Whether to simulate every I_m.
    pub simulate: bool,
    /// Whether to add the exact branches ([`exact`]): periodic orbits from the simulation's
    /// initial condition, continued in I_m over the range (`exact.csv`, drawn in `hb.png`).
    pub exact: bool,
}

/// Seeds of the exact branches: I_m values spread over the range, each run from the simulation's
/// initial condition; the branches they reach are continued both ways (duplicates dropped).
pub const EXACT_SEEDS: usize = 5;

/// The exact branches of `spec`: from [`EXACT_SEEDS`] I_m values spread over the range, each run
/// from the simulation's initial condition for its transient, the orbits reached continued in I_m
/// over the range by pseudo-arclength (θm, mean θ and stability along each).
pub fn exact(spec: &HbSpec, s: &HbSimulation) -> Result<ExactCurves, OrbitError> {
    let current = crate::model::Current {
        kind: spec.current,
        amplitude: spec.im_range.min,
        duty: spec.duty,
    };
    let map = Strobe::new(spec.params.clone(), s.model, current, spec.f, s.n)?;
    let im = spec.im_range;
    let (lo, hi) = (im.min.min(im.max), im.min.max(im.max));
    let seeds: Vec<(f64, [f64; 2])> = (0..EXACT_SEEDS)
        .map(|k| (lo + (hi - lo) * (k as f64 + 0.5) / EXACT_SEEDS as f64, s.ic))
        .collect();
    Ok(exact_curves(
        &map,
        &seeds,
        (lo, hi),
        s.transient_periods,
        &ContinuationSettings::default(),
    ))
}

/// Why a balance cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HbError {
    /// A constant current has no harmonic balance.
    #[error("current dc has no harmonic balance: expected sine or square")]
    NoBalance,
    /// The square balance is that of duty 0.5.
    #[error("duty {duty} is not the duty of eq. 122: expected 0.5 for the square balance")]
    Duty {
        /// The duty given.
        duty: f64,
    },
    /// A simulation beside the balance left the finite numbers.
    #[error("the simulation at I_m = {im} A from ic = {theta0},{omega0} diverged (non-finite state): expected an initial condition the pendulum can be integrated from (|θ0| of a few rad)")]
    Diverged {
        /// The current amplitude of the simulation, A.
        im: String,
        /// θ0 of the initial condition, rad.
        theta0: String,
        /// ω0 of the initial condition, rad/s.
        omega0: String,
    },
}

/// The curves: a header and one row per I_m.
#[derive(Clone, Debug)]
pub struct HbTable {
    /// Column names of `hb.csv`.
    pub header: Vec<&'static str>,
    /// Rows, the first column I_m.
    pub rows: Vec<Vec<f64>>,
}

impl HbSpec {
    /// The default initial condition of the simulations: (0.1, 0) for sine, (0.3, −0.5) (the
    /// positive side well, Fig 20b) for square.
    pub fn default_ic(current: CurrentKind) -> [f64; 2] {
        if current == CurrentKind::Sine {
            [0.1, 0.0]
        } else {
            [0.3, -0.5]
        }
    }

    /// The transient in whole periods covering `seconds` at `f`.
    pub fn transient_periods(seconds: f64, f: f64) -> u64 {
        (seconds * f).ceil() as u64
    }

    /// The simulations as integrated: steps per period from the step rule (refused as a cost
    /// when the clock cannot hold them), the transient in whole periods.
    pub fn simulation(&self) -> Result<HbSimulation, ProductError> {
        Ok(HbSimulation {
            model: self.model,
            ic: self.ic.unwrap_or(HbSpec::default_ic(self.current)),
            transient_periods: HbSpec::transient_periods(self.transient_seconds, self.f),
            periods: self.periods,
            n: driver::steps_per_period(self.f, self.dt_max, self.min_steps)?,
        })
    }

    /// Refuses a current without a balance and a duty that is not eq. 122's.
    fn check(&self) -> Result<(), HbError> {
        match self.current {
            CurrentKind::Dc => Err(HbError::NoBalance),
            CurrentKind::Square if self.duty != 0.5 => Err(HbError::Duty { duty: self.duty }),
            _ => Ok(()),
        }
    }
}

/// Computes the table of `spec` with the simulations `sim` (rows in parallel over I_m).
pub fn compute(spec: &HbSpec, sim: &HbSimulation) -> Result<HbTable, HbError> {
    spec.check()?;
    let p = &spec.params;
    let ims = spec.im_range.points();
    let f = spec.f;
    let (w_forcing, w_response) = (Omega::Forcing.value(f), Omega::Response.value(f));
    let (mut header, mut rows): (Vec<&'static str>, Vec<Vec<f64>>) = match spec.current {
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
                    let a = hb::quartic_roots(hb::sine_coefficients(p, im, w_forcing));
                    let b = hb::quartic_roots(hb::sine_coefficients(p, im, w_response));
                    let g = galerkin(p, Drive::Sine, im, f);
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
                    let a = printed_square(p, im, w_forcing, A2Reading::Printed);
                    let b = printed_square(p, im, w_response, A2Reading::EtaSquared);
                    let g = galerkin(p, Drive::Square { phi: PI / 4.0 }, im, f);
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
    if spec.simulate {
        let s = *sim;
        header.extend(["sim_theta_m_rad", "sim_mean_theta_rad"]);
        let sims: Vec<(f64, f64)> = ims
            .par_iter()
            .map(|&im| {
                let traj = TrajectorySpec {
                    model: s.model,
                    current: crate::model::Current {
                        kind: spec.current,
                        amplitude: im,
                        duty: spec.duty,
                    },
                    f,
                    ic: s.ic,
                    transient_periods: s.transient_periods,
                    periods: s.periods as u64,
                    n: s.n,
                };
                simulated_amplitude(p, &traj)
            })
            .collect();
        if let Some(i) = sims.iter().position(|v| !v.0.is_finite()) {
            let num = crate::text::num;
            return Err(HbError::Diverged {
                im: num(ims[i]),
                theta0: num(s.ic[0]),
                omega0: num(s.ic[1]),
            });
        }
        for (row, s) in rows.iter_mut().zip(sims) {
            row.extend([s.0, s.1]);
        }
    }
    Ok(HbTable { header, rows })
}

impl From<HbError> for ProductError {
    fn from(e: HbError) -> Self {
        match e {
            HbError::NoBalance => ProductError::invalid(format!("--{e}")),
            HbError::Duty { duty } => ProductError::invalid(format!(
                "--duty {duty} is not the duty of eq. 122: expected 0.5 for hb"
            )),
            HbError::Diverged { .. } => {
                ProductError::Failed(anyhow::anyhow!("hb --simulate: {e} (--ic)"))
            }
        }
    }
}

/// `magpend hb`: checks `spec` (current, duty, steps per period, the simulations' cost against
/// `dest.max_steps`), claims `dest.dir` for `hb` and writes `hb.csv`, `hb.png`, `meta.json` (and
/// `exact.csv`) there.
///
/// No plan and no engine: the balance is solved, and the simulations beside it are single
/// trajectories on the CPU f64 reference path with the spec's step rule and fixed transient.
pub fn run(
    spec: &HbSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<HbTable, ProductError> {
    driver::check_duty(spec.current, spec.duty)?;
    driver::check_points(&spec.im_range, "im-range")?;
    let sim = spec.simulation()?;
    spec.check()?;
    let steps = if spec.simulate {
        let per_run = (sim.transient_periods as u128 + sim.periods as u128) * sim.n.get() as u128;
        let steps = u64::try_from(per_run * spec.im_range.n as u128).unwrap_or(u64::MAX);
        driver::check_steps(steps, dest.max_steps)?;
        steps
    } else {
        0
    };
    let out = driver::claim(dest, "hb", &driver::settings_of(spec))?;
    let table = write(dest.dir, spec, &sim)?;
    observer.done(spec.im_range.n as u64, steps);
    out.finish()?;
    Ok(table)
}

/// Computes `spec` and writes `hb.csv`, `hb.png`, `meta.json` (and `exact.csv`) into `dir`.
fn write(dir: &Path, spec: &HbSpec, sim: &HbSimulation) -> Result<HbTable, ProductError> {
    let p = &spec.params;
    let table = compute(spec, sim)?;
    io::csv::write_table(
        &dir.join("hb.csv"),
        &table.header,
        table.rows.iter().cloned(),
    )?;
    let exact = spec
        .exact
        .then(|| exact(spec, sim))
        .transpose()
        .map_err(anyhow::Error::from)?;
    if let Some(e) = &exact {
        write_exact_csv(&dir.join("exact.csv"), e)?;
    }
    figure(dir, spec, &table.rows, exact.as_ref())?;
    let s = sim;
    io::sidecar::write(
        &dir.join("meta.json"),
        p,
        json!({
            "command": "hb",
            "settings": {
                "current": spec.current, "f_Hz": spec.f, "im_range_A": spec.im_range,
                "im_range_convention": "N points from MIN to MAX, both ends included",
                "simulate": spec.simulate, "simulation_model": s.model,
                "ic": {"theta0_rad": s.ic[0], "omega0_rad_per_s": s.ic[1]},
                "transient_periods": s.transient_periods, "transient_s": s.transient_periods as f64 / spec.f,
                "measured_periods": s.periods, "steps_per_period": s.n.get(),
                "exact": spec.exact, "exact_seeds": EXACT_SEEDS,
            },
            "exact": exact.as_ref().map(|e| json!({
                "curves": e.curves.iter().map(|c| json!({"period": c.period, "points": c.points.len(), "bifurcations": c.branch.bifurcations.len()})).collect::<Vec<_>>(),
                "failed_seeds": e.failed.iter().map(|(im, err)| json!({"im_A": im, "why": err.to_string()})).collect::<Vec<_>>(),
            })),
            "readings": {
                "w2pif": "the printed coefficients with omega = 2 pi f, the forcing of eq. 18/123",
                "wpif": "omega = pi f, the response frequency of the ansatz (eq. 19/124): agrees with galerkin",
                "eta2": "eq. 125B's A2 with 4 eta^2 (1 - 9 phi^2) instead of the printed 4 eta (1 - 9 phi^2)",
                "fallback": "square: where eq. 125 has no root, phi = 0 in the A coefficients (section 4.1)",
                "galerkin": "numerical harmonic balance of the truncated eq. 18/123 with ansatz 19/124",
            },
        }),
    )?;
    Ok(table)
}

/// exact.csv: one row per point of every exact branch.
fn write_exact_csv(path: &Path, e: &ExactCurves) -> anyhow::Result<()> {
    io::csv::write_rows(
        path,
        &[
            "curve",
            "period",
            "im_A",
            "theta_m_rad",
            "mean_theta_rad",
            "stable",
        ],
        e.curves.iter().enumerate().flat_map(|(k, c)| {
            c.points.iter().map(move |q| {
                vec![
                    k.to_string(),
                    c.period.to_string(),
                    format!("{:.10}", q.im),
                    format!("{:.10}", q.theta_m),
                    format!("{:.10}", q.mean_theta),
                    q.stable.to_string(),
                ]
            })
        }),
    )
}

/// The (I_m, y) points of a curve where its stability is `stable`, NaN elsewhere (a line breaks
/// there); a point next to a change of stability belongs to both, so the parts join.
fn stability_part(c: &ExactCurve, stable: bool, y: impl Fn(&ExactPoint) -> f64) -> Vec<(f64, f64)> {
    let pts = &c.points;
    (0..pts.len())
        .map(|i| {
            let keep = pts[i].stable == stable
                || (i > 0 && pts[i - 1].stable == stable)
                || (i + 1 < pts.len() && pts[i + 1].stable == stable);
            if keep {
                (pts[i].im, y(&pts[i]))
            } else {
                (f64::NAN, f64::NAN)
            }
        })
        .collect()
}

/// hb.png: the analytical curves, the Galerkin points, the simulation and the exact branches.
fn figure(
    dir: &Path,
    spec: &HbSpec,
    rows: &[Vec<f64>],
    exact: Option<&ExactCurves>,
) -> anyhow::Result<()> {
    let kind = spec.current;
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
        format!("Harmonic balance, {title}, f = {} Hz", spec.f),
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
    if spec.simulate {
        let m = spec.model.name();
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
    for (k, c) in exact.map_or(&[][..], |e| &e.curves[..]).iter().enumerate() {
        let one_sided = c.points.iter().any(|q| q.mean_theta.abs() > 1e-3);
        let gray = RGBColor(60, 60, 60);
        for stable in [true, false] {
            let mark = if stable {
                Mark::Line(2)
            } else {
                Mark::Dashed(1)
            };
            let label = format!(
                "exact period-{} branch θm ({})",
                c.period,
                if stable { "stable" } else { "unstable" }
            );
            fig = fig.with(
                stability_part(c, stable, |q| q.theta_m),
                mark,
                gray,
                (k == 0).then_some(label.as_str()),
            );
            if one_sided {
                fig = fig.with(
                    stability_part(c, stable, |q| q.mean_theta),
                    mark,
                    RGBColor(200, 120, 0),
                    (k == 0 && stable).then_some("exact branch mean θ"),
                );
            }
        }
    }
    let exact_ys = exact
        .into_iter()
        .flat_map(|e| e.curves.iter())
        .flat_map(|c| c.points.iter().flat_map(|q| [q.theta_m, q.mean_theta]));
    let ys = rows
        .iter()
        .flat_map(|r| r[1..].iter().copied())
        .chain(exact_ys)
        .filter(|v| v.is_finite() && v.abs() < 2.0);
    let (lo, hi) = crate::render::plot::fit_range(ys);
    fig.y_range = Some((lo.min(0.0), hi));
    write_png(&dir.join("hb.png"), &fig)
}
