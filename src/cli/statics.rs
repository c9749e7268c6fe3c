//! `magpend statics`: torque shapes (Fig 2), equilibria and their eigenvalues (Figs 3–4, with the
//! series roots of eqs. 13–14), potentials and barriers (Fig 5, eqs. 15–17) at constant current.

use super::common::ParamArgs;
use super::parse::{self, PointRange};
use crate::analysis::equilibria::{self, Equilibrium};
use crate::analysis::{potential, torque_shape};
use crate::io;
use crate::model::{Params, TorqueModel};
use crate::render::plot::{write_png, Mark, XyFigure};
use anyhow::Result;
use clap::Args;
use plotters::style::RGBColor;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The two models with their figure colours.
const MODELS: [(TorqueModel, RGBColor); 2] = [
    (TorqueModel::Charges, RGBColor(20, 60, 200)),
    (TorqueModel::Fitted, RGBColor(210, 40, 30)),
];

/// Colours of successive currents in potential.png.
const CURRENT_COLOURS: [RGBColor; 6] = [
    RGBColor(20, 60, 200),
    RGBColor(210, 40, 30),
    RGBColor(20, 150, 60),
    RGBColor(150, 40, 170),
    RGBColor(230, 140, 0),
    RGBColor(0, 0, 0),
];

/// Arguments of `magpend statics`.
#[derive(Args, Debug)]
pub struct StaticsCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// Constant currents I for equilibria, eigenvalues and barriers: MIN:MAX:N in amperes, N points
    /// with both ends included (the default has a point at I = 0 every 10 mA).
    #[arg(long, value_name = "MIN:MAX:N", default_value = "-1:2:301", value_parser = parse::point_range, allow_hyphen_values = true)]
    i_range: PointRange,
    /// Constant current of torque.png (Fig 2 uses 1 A), amperes.
    #[arg(long, value_name = "AMPS", default_value_t = 1.0, value_parser = parse::finite, allow_negative_numbers = true)]
    torque_current: f64,
    /// Currents of potential.png (Fig 5: I <= 0 monostable, I > I* bistable), comma-separated, amperes.
    #[arg(long, value_name = "AMPS,...", default_value = "-0.5,0,0.2,0.5", value_delimiter = ',', value_parser = parse::finite, allow_hyphen_values = true)]
    potential_currents: Vec<f64>,
    /// Half-width of the θ axis of torque.png and potential.png, rad.
    #[arg(long, value_name = "RAD", default_value_t = 0.6, value_parser = parse::positive, allow_negative_numbers = true)]
    theta_max: f64,
    /// Largest |θ| searched for equilibria, rad (roots beyond are not reported).
    #[arg(long, value_name = "RAD", default_value_t = std::f64::consts::PI, value_parser = parse::positive, allow_negative_numbers = true)]
    search_max: f64,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out-statics")]
    out: PathBuf,
}

/// Points of a θ axis: 1201 from −max to max.
fn theta_axis(max: f64) -> Vec<f64> {
    (0..=1200)
        .map(|k| -max + 2.0 * max * k as f64 / 1200.0)
        .collect()
}

impl StaticsCmd {
    /// Computes everything and writes the outputs.
    pub fn run(&self) -> Result<()> {
        let p = self.params.load()?;
        io::atomic::prepare_dir(&self.out)?;
        let currents = self.i_range.points();
        let thetas = theta_axis(self.theta_max);
        let zones = self.torque(&p, &thetas)?;
        let mut thresholds = serde_json::Map::new();
        for (model, _) in MODELS {
            let eq: Vec<Vec<Equilibrium>> = currents
                .iter()
                .map(|&i| equilibria::equilibria(&p, model, i, self.search_max))
                .collect();
            write_equilibria(&self.out, &p, model, &currents, &eq)?;
            let i_star = equilibria::pitchfork_threshold(&p, model);
            thresholds.insert(model.name().into(), json!(i_star));
            println!(
                "model {}: pitchfork threshold I* = {:.6e} A",
                model.name(),
                i_star
            );
        }
        self.equilibrium_figures(&p, &currents)?;
        self.potentials(&p, &thetas, &currents)?;
        io::sidecar::write(
            &self.out.join("meta.json"),
            &p,
            json!({
                "command": "statics",
                "settings": {
                    "i_range_A": self.i_range,
                    "i_range_convention": "N points from MIN to MAX, both ends included",
                    "torque_current_A": self.torque_current,
                    "potential_currents_A": self.potential_currents,
                    "theta_max_rad": self.theta_max,
                    "search_max_rad": self.search_max,
                    "linear_damping_at_rest_Nms_per_rad": equilibria::damping_at_rest(&p),
                },
                "results": {
                    "pitchfork_threshold_A": thresholds,
                    "active_zone": zones,
                },
                "files": {
                    "torque.csv": "theta_rad, Gamma1 and Gamma2 (N m) at torque_current_A",
                    "equilibria_<model>.csv": "one row per equilibrium: I, theta, stable (1/0), eigenvalues (1/s)",
                    "series_<model>.csv": "positive side equilibrium: exact root vs eq. 13/14 series root",
                    "potential.csv": "theta_rad and U (N m) per model and current of potential_currents_A",
                    "barriers.csv": "I, U_m of eq. 17 and U(0) - U(side minimum) per model (N m)",
                },
            }),
        )?;
        println!("wrote {}", self.out.display());
        Ok(())
    }

    /// torque.csv and torque.png; returns the active zones (closed form and numeric).
    fn torque(&self, p: &Params, thetas: &[f64]) -> Result<serde_json::Value> {
        let i = self.torque_current;
        io::csv::write_table(
            &self.out.join("torque.csv"),
            &["theta_rad", "gamma1_Nm", "gamma2_Nm"],
            thetas.iter().map(|&t| {
                vec![
                    t,
                    torque_shape::torque(p, TorqueModel::Charges, i, t),
                    torque_shape::torque(p, TorqueModel::Fitted, i, t),
                ]
            }),
        )?;
        let mut fig = XyFigure::new(
            format!("Coil torque at I = {i} A (Fig 2, eqs. 3, 6, 8)"),
            "θ (rad)",
            "torque (N·m)",
        );
        let mut zones = serde_json::Map::new();
        for (model, colour) in MODELS {
            let cf = torque_shape::closed_form(p, model, i);
            let nu = torque_shape::numeric(p, model, i);
            let (name, sym) = match model {
                TorqueModel::Charges => ("Γ1, model charges", "1"),
                TorqueModel::Fitted => ("Γ2, model fitted", "2"),
            };
            println!(
                "model {}: θ{sym} = {:.6} rad (numeric {:.6}), Γ{sym}m = {:.6e} N·m (numeric {:.6e})",
                model.name(),
                cf.theta_peak,
                nu.theta_peak,
                cf.peak,
                nu.peak
            );
            zones.insert(
                model.name().into(),
                json!({"closed_form": cf, "numeric": nu}),
            );
            let pts = thetas
                .iter()
                .map(|&t| (t, torque_shape::torque(p, model, i, t)))
                .collect();
            let label = format!(
                "θ{sym} = {:.4} rad, Γ{sym}m = {:.4} N·m",
                cf.theta_peak, cf.peak
            );
            fig = fig.with(pts, Mark::Line(2), colour, Some(name)).with(
                vec![(cf.theta_peak, cf.peak), (-cf.theta_peak, -cf.peak)],
                Mark::Dots(5),
                colour,
                Some(&label),
            );
        }
        write_png(&self.out.join("torque.png"), &fig)?;
        Ok(zones.into())
    }

    /// equilibria.png and eigenvalues.png.
    fn equilibrium_figures(&self, p: &Params, currents: &[f64]) -> Result<()> {
        let mut eq_fig = XyFigure::new(
            "Equilibria at constant current (Fig 3, eqs. 9–14)",
            "coil current I (A)",
            "equilibrium θ (rad)",
        );
        let mut ev_fig = XyFigure::new(
            "Stability of the equilibria (Fig 4)",
            "coil current I (A)",
            "largest Re λ (1/s)",
        );
        for (model, colour) in MODELS {
            let i_star = equilibria::pitchfork_threshold(p, model);
            let all: Vec<Vec<Equilibrium>> = currents
                .iter()
                .map(|&i| equilibria::equilibria(p, model, i, self.search_max))
                .collect();
            // Branches: θ = 0, then the side pair; each split into stable and unstable parts.
            let branch = |pick: &dyn Fn(&[Equilibrium]) -> Option<Equilibrium>, stable: bool| {
                currents
                    .iter()
                    .zip(&all)
                    .map(|(&i, e)| match pick(e) {
                        Some(q) if q.stable() == stable => (i, q.theta),
                        _ => (i, f64::NAN),
                    })
                    .collect::<Vec<_>>()
            };
            let centre = |e: &[Equilibrium]| e.iter().find(|q| q.theta == 0.0).copied();
            let upper = |e: &[Equilibrium]| e.iter().find(|q| q.theta > 0.0).copied();
            let lower = |e: &[Equilibrium]| e.iter().rev().find(|q| q.theta < 0.0).copied();
            let m = model.name();
            let stable_label = format!("{m}: stable");
            let unstable_label = format!("{m}: unstable (dashed)");
            eq_fig = eq_fig
                .with(
                    branch(&centre, true),
                    Mark::Line(3),
                    colour,
                    Some(&stable_label),
                )
                .with(
                    branch(&centre, false),
                    Mark::Dashed(2),
                    colour,
                    Some(&unstable_label),
                )
                .with(branch(&upper, true), Mark::Line(3), colour, None)
                .with(branch(&lower, true), Mark::Line(3), colour, None)
                .with(branch(&upper, false), Mark::Dashed(2), colour, None)
                .with(branch(&lower, false), Mark::Dashed(2), colour, None);
            let series: Vec<(f64, f64)> = currents
                .iter()
                .step_by(3)
                .flat_map(|&i| {
                    let s = equilibria::series_side_root(p, model, i);
                    [(i, s), (i, -s)]
                })
                .collect();
            let series_label = format!(
                "{m}: 6th-order series (eq. {})",
                if model == TorqueModel::Charges {
                    13
                } else {
                    14
                }
            );
            eq_fig = eq_fig.with(series, Mark::Dots(2), colour, Some(&series_label));
            let re = |pick: &dyn Fn(&[Equilibrium]) -> Option<Equilibrium>| {
                currents
                    .iter()
                    .zip(&all)
                    .map(|(&i, e)| (i, pick(e).map_or(f64::NAN, |q| q.max_real_part())))
                    .collect::<Vec<_>>()
            };
            let c_label = format!("{m}: θ = 0 (I* = {:.2} mA)", i_star * 1e3);
            let s_label = format!("{m}: side equilibria (dashed)");
            ev_fig = ev_fig
                .with(re(&centre), Mark::Line(2), colour, Some(&c_label))
                .with(re(&upper), Mark::Dashed(3), colour, Some(&s_label));
        }
        write_png(&self.out.join("equilibria.png"), &eq_fig)?;
        write_png(&self.out.join("eigenvalues.png"), &ev_fig)
    }

    /// potential.csv, potential.png, barriers.csv.
    fn potentials(&self, p: &Params, thetas: &[f64], currents: &[f64]) -> Result<()> {
        let mut header = vec!["theta_rad".to_string()];
        let mut columns: Vec<Vec<f64>> = vec![];
        let mut fig = XyFigure::new(
            "Potentials at constant current (Fig 5, eqs. 15–16)",
            "θ (rad)",
            "U (N·m)",
        );
        for (k, &i) in self.potential_currents.iter().enumerate() {
            let colour = CURRENT_COLOURS[k % CURRENT_COLOURS.len()];
            for (model, _) in MODELS {
                let u: Vec<f64> = thetas
                    .iter()
                    .map(|&t| potential::potential(p, model, i, t))
                    .collect();
                header.push(format!("U_{}_I{}A_Nm", model.name(), i));
                let (sym, mark) = match model {
                    TorqueModel::Charges => ("U1", Mark::Line(2)),
                    TorqueModel::Fitted => ("U2 (dashed)", Mark::Dashed(2)),
                };
                let label = format!("{sym}, I = {i} A");
                let pts = thetas.iter().copied().zip(u.iter().copied()).collect();
                fig = fig.with(pts, mark, colour, Some(&label));
                columns.push(u);
            }
        }
        let head: Vec<&str> = header.iter().map(String::as_str).collect();
        io::csv::write_table(
            &self.out.join("potential.csv"),
            &head,
            thetas.iter().enumerate().map(|(r, &t)| {
                std::iter::once(t)
                    .chain(columns.iter().map(|c| c[r]))
                    .collect()
            }),
        )?;
        write_png(&self.out.join("potential.png"), &fig)?;
        io::csv::write_table(
            &self.out.join("barriers.csv"),
            &[
                "I_A",
                "U1m_eq17_Nm",
                "U1_barrier_measured_Nm",
                "U2m_eq17_Nm",
                "U2_barrier_measured_Nm",
            ],
            currents.iter().map(|&i| {
                let mut row = vec![i];
                for (model, _) in MODELS {
                    row.push(potential::barrier_eq17(p, model, i));
                    row.push(potential::barrier_measured(p, model, i).unwrap_or(f64::NAN));
                }
                row
            }),
        )
    }
}

/// equilibria_<model>.csv and series_<model>.csv.
fn write_equilibria(
    out: &Path,
    p: &Params,
    model: TorqueModel,
    currents: &[f64],
    eq: &[Vec<Equilibrium>],
) -> Result<()> {
    let m = model.name();
    io::csv::write_table(
        &out.join(format!("equilibria_{m}.csv")),
        &[
            "I_A",
            "theta_rad",
            "stable",
            "re_lambda1_per_s",
            "im_lambda1_per_s",
            "re_lambda2_per_s",
            "im_lambda2_per_s",
        ],
        currents.iter().zip(eq).flat_map(|(&i, list)| {
            list.iter().map(move |e| {
                let [l1, l2] = e.eigenvalues;
                vec![
                    i,
                    e.theta,
                    e.stable() as u8 as f64,
                    l1.re,
                    l1.im,
                    l2.re,
                    l2.im,
                ]
            })
        }),
    )?;
    io::csv::write_table(
        &out.join(format!("series_{m}.csv")),
        &[
            "I_A",
            "theta_exact_rad",
            "theta_series_rad",
            "relative_error",
        ],
        currents.iter().zip(eq).map(|(&i, list)| {
            let exact = list
                .iter()
                .find(|e| e.theta > 0.0)
                .map_or(f64::NAN, |e| e.theta);
            let series = equilibria::series_side_root(p, model, i);
            vec![i, exact, series, (series - exact) / exact]
        }),
    )
}
