//! Statics at constant current, as `magpend statics` writes them: torque shapes (Fig 2),
//! equilibria and their eigenvalues (Figs 3–4, with the series roots of eqs. 13–14), potentials and
//! barriers (Fig 5, eqs. 15–17): CSV tables, `torque.png`, `equilibria.png`, `eigenvalues.png`,
//! `potential.png`, `meta.json`. The numerics are in [`crate::analysis`].

use super::driver::{self, Dest, ProductError};
use crate::analysis::equilibria::{self, Equilibrium};
use crate::analysis::torque_shape::ActiveZone;
use crate::analysis::{potential, torque_shape};
use crate::io;
use crate::job::PointRange;
use crate::model::{Params, TorqueModel};
use crate::observe::Observer;
use crate::render::plot::{write_png, Mark, XyFigure};
use anyhow::Result;
use plotters::style::RGBColor;
use serde_json::json;
use std::path::Path;

/// Figure colours of the torque laws (in registry order) and of successive currents in
/// potential.png.
const COLOURS: [RGBColor; 6] = [
    RGBColor(20, 60, 200),
    RGBColor(210, 40, 30),
    RGBColor(20, 150, 60),
    RGBColor(150, 40, 170),
    RGBColor(230, 140, 0),
    RGBColor(0, 0, 0),
];

/// Every torque law ([`TorqueModel::ALL`]) with its figure colour.
fn models() -> impl Iterator<Item = (TorqueModel, RGBColor)> {
    TorqueModel::ALL
        .into_iter()
        .map(|m| (m, COLOURS[m.index() % COLOURS.len()]))
}

/// What `magpend statics` computes (the settings of its folder, too).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StaticsSpec {
    /// The parameter set.
    pub params: Params,
    /// Constant currents I for equilibria, eigenvalues and barriers, A (both ends included).
    pub i_range: PointRange,
    /// Constant current of torque.png, A.
    pub torque_current: f64,
    /// Currents of potential.png, A.
    pub potential_currents: Vec<f64>,
    /// Half-width of the θ axis of torque.png and potential.png, rad.
    pub theta_max: f64,
    /// Largest |θ| searched for equilibria, rad.
    pub search_max: f64,
}

/// What one model's statics found.
#[derive(Clone, Copy, Debug)]
pub struct ModelStatics {
    /// The model.
    pub model: TorqueModel,
    /// Its active zone from the closed forms (eq. 8), where the law has them.
    pub closed_form: Option<ActiveZone>,
    /// The same located numerically.
    pub numeric: ActiveZone,
    /// The pitchfork threshold I*, A.
    pub pitchfork: f64,
}

/// Largest θ half-width of the figures and of the equilibrium search, rad.
pub const MAX_THETA: f64 = 100.0;

impl StaticsSpec {
    /// Refuses ranges that cannot be drawn or searched: a θ half-width above [`MAX_THETA`], a
    /// current range of fewer than 2 or more than [`crate::job::parse::MAX_POINTS`] points.
    pub fn check(&self) -> Result<(), ProductError> {
        for (flag, v) in [
            ("theta-max", self.theta_max),
            ("search-max", self.search_max),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(ProductError::invalid(format!(
                    "--{flag} {} is out of range: expected a finite number > 0",
                    crate::text::num(v)
                )));
            }
            if v > MAX_THETA {
                return Err(ProductError::invalid(format!(
                    "--{flag} {} rad is too large: expected at most {MAX_THETA} rad",
                    crate::text::num(v)
                )));
            }
        }
        driver::check_points(&self.i_range, "i-range")
    }
}

/// `magpend statics`: checks `spec`, claims `dest.dir` for `statics` and writes every output
/// there; returns each model's findings.
///
/// No plan, no engine and no cost: nothing is integrated (equilibria, eigenvalues and
/// potentials are closed forms and root searches, [`crate::analysis`]).
pub fn run(
    spec: &StaticsSpec,
    dest: &Dest<'_>,
    _observer: &dyn Observer,
) -> Result<Vec<ModelStatics>, ProductError> {
    spec.check()?;
    let out = driver::claim(dest, "statics", &driver::settings_of(spec))?;
    let found = write(dest.dir, spec)?;
    out.finish()?;
    Ok(found)
}

/// Writes every output of `spec` into `dir`; returns each model's findings.
fn write(dir: &Path, spec: &StaticsSpec) -> Result<Vec<ModelStatics>> {
    let p = &spec.params;
    let s = Statics { spec, out: dir };
    let currents = spec.i_range.points();
    let thetas = theta_axis(spec.theta_max);
    let found = s.torque(p, &thetas)?;
    let mut thresholds = serde_json::Map::new();
    let mut zones = serde_json::Map::new();
    let mut out = Vec::new();
    for (model, closed_form, numeric) in found {
        let eq: Vec<Vec<Equilibrium>> = currents
            .iter()
            .map(|&i| equilibria::equilibria(p, model, i, spec.search_max))
            .collect();
        write_equilibria(dir, p, model, &currents, &eq)?;
        let i_star = equilibria::pitchfork_threshold(p, model);
        thresholds.insert(model.name().into(), json!(i_star));
        zones.insert(
            model.name().into(),
            json!({"closed_form": closed_form, "numeric": numeric}),
        );
        out.push(ModelStatics {
            model,
            closed_form,
            numeric,
            pitchfork: i_star,
        });
    }
    s.equilibrium_figures(p, &currents)?;
    s.potentials(p, &thetas, &currents)?;
    io::sidecar::write(
        &dir.join("meta.json"),
        p,
        json!({
            "command": "statics",
            "settings": {
                "i_range_A": spec.i_range,
                "i_range_convention": "N points from MIN to MAX, both ends included",
                "torque_current_A": spec.torque_current,
                "potential_currents_A": spec.potential_currents,
                "theta_max_rad": spec.theta_max,
                "search_max_rad": spec.search_max,
                "linear_damping_at_rest_Nms_per_rad": equilibria::damping_at_rest(p),
            },
            "results": {
                "pitchfork_threshold_A": thresholds,
                "active_zone": zones,
            },
            "files": {
                "torque.csv": format!("theta_rad, {} (N m) at torque_current_A", TorqueModel::ALL.map(|m| format!("Gamma{}", m.symbol())).join(" and ")),
                "equilibria_<model>.csv": "one row per equilibrium: I, theta, stable (1/0), eigenvalues (1/s)",
                "series_<model>.csv": "positive side equilibrium: exact root vs eq. 13/14 series root",
                "potential.csv": "theta_rad and U (N m) per model and current of potential_currents_A",
                "barriers.csv": "I, U_m of eq. 17 and U(0) - U(side minimum) per model (N m)",
            },
        }),
    )?;
    Ok(out)
}

/// The settings and directory the figures are drawn with.
struct Statics<'a> {
    spec: &'a StaticsSpec,
    out: &'a Path,
}

/// Points of a θ axis: 1201 from −max to max.
fn theta_axis(max: f64) -> Vec<f64> {
    (0..=1200)
        .map(|k| -max + 2.0 * max * k as f64 / 1200.0)
        .collect()
}

impl Statics<'_> {
    /// torque.csv and torque.png; returns each model's active zone (closed form and numeric).
    fn torque(
        &self,
        p: &Params,
        thetas: &[f64],
    ) -> Result<Vec<(TorqueModel, Option<ActiveZone>, ActiveZone)>> {
        let i = self.spec.torque_current;
        let header: Vec<String> = std::iter::once("theta_rad".to_string())
            .chain(models().map(|(m, _)| format!("gamma{}_Nm", m.symbol())))
            .collect();
        let head: Vec<&str> = header.iter().map(String::as_str).collect();
        io::csv::write_table(
            &self.out.join("torque.csv"),
            &head,
            thetas.iter().map(|&t| {
                std::iter::once(t)
                    .chain(models().map(|(m, _)| torque_shape::torque(p, m, i, t)))
                    .collect()
            }),
        )?;
        let mut fig = XyFigure::new(
            format!("Coil torque at I = {i} A (Fig 2, eqs. 3, 6, 8)"),
            "θ (rad)",
            "torque (N·m)",
        );
        let mut zones = Vec::new();
        for (model, colour) in models() {
            let closed = torque_shape::closed_form(p, model, i);
            let nu = torque_shape::numeric(p, model, i);
            let sym = model.symbol();
            let name = format!("Γ{sym}, model {}", model.name());
            zones.push((model, closed, nu));
            let cf = closed.unwrap_or(nu);
            let pts = thetas
                .iter()
                .map(|&t| (t, torque_shape::torque(p, model, i, t)))
                .collect();
            let label = format!(
                "θ{sym} = {:.4} rad, Γ{sym}m = {:.4} N·m",
                cf.theta_peak, cf.peak
            );
            fig = fig.with(pts, Mark::Line(2), colour, Some(&name)).with(
                vec![(cf.theta_peak, cf.peak), (-cf.theta_peak, -cf.peak)],
                Mark::Dots(5),
                colour,
                Some(&label),
            );
        }
        write_png(&self.out.join("torque.png"), &fig)?;
        Ok(zones)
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
        for (model, colour) in models() {
            let i_star = equilibria::pitchfork_threshold(p, model);
            let all: Vec<Vec<Equilibrium>> = currents
                .iter()
                .map(|&i| equilibria::equilibria(p, model, i, self.spec.search_max))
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
            if let Some(s) = equilibria::series(p, model, currents[0]) {
                let series_label = format!("{m}: 6th-order series (eq. {})", s.root_equation);
                eq_fig = eq_fig.with(series, Mark::Dots(2), colour, Some(&series_label));
            }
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
        for (k, &i) in self.spec.potential_currents.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            for (model, _) in models() {
                let u: Vec<f64> = thetas
                    .iter()
                    .map(|&t| potential::potential(p, model, i, t))
                    .collect();
                header.push(format!("U_{}_I{}A_Nm", model.name(), i));
                let (sym, mark) = if model.index() == 0 {
                    (format!("U{}", model.symbol()), Mark::Line(2))
                } else {
                    (format!("U{} (dashed)", model.symbol()), Mark::Dashed(2))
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
        let header: Vec<String> = std::iter::once("I_A".to_string())
            .chain(models().flat_map(|(m, _)| {
                let sym = m.symbol();
                [
                    format!("U{sym}m_eq17_Nm"),
                    format!("U{sym}_barrier_measured_Nm"),
                ]
            }))
            .collect();
        let head: Vec<&str> = header.iter().map(String::as_str).collect();
        io::csv::write_table(
            &self.out.join("barriers.csv"),
            &head,
            currents.iter().map(|&i| {
                let mut row = vec![i];
                for (model, _) in models() {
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
