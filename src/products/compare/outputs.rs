//! compare's outputs: `compare.json` (every setting, the definitions, per record and model the
//! discrepancies), `compare.csv` (one row per record and model) and `compare-NAME.png` (the
//! paper's Figs 22/24 panels side by side, or Figs 23/25's θm over I_m).

use super::records::{Prepared, Work};
use super::{CompareReport, CompareSpec, Comparison, PORTRAIT_SPACING};
use crate::experiment::RecordKind;
use crate::io;
use crate::model::TorqueModel;
use crate::products::classify::MEASURED;
use crate::products::driver::ProductError;
use crate::record::label_name;
use crate::render::plot::{encode_png, fit_range, render_rgb, Mark, XyFigure};
use plotters::style::RGBColor;
use serde_json::{json, Value};
use std::path::Path;

/// The paper's colour of a model's curves: charges black, fitted blue.
pub fn model_color(m: TorqueModel) -> RGBColor {
    match m {
        TorqueModel::Charges => RGBColor(0, 0, 0),
        TorqueModel::Fitted => RGBColor(30, 80, 220),
    }
}

fn drive_text(d: &crate::experiment::Drive) -> String {
    let f =
        d.f.map_or(String::new(), |f| format!(", f = {} Hz", io::text::num(f)));
    let duty = if d.kind == crate::experiment::DriveKind::Square && d.duty != 0.5 {
        format!(", duty {}", io::text::num(d.duty))
    } else {
        String::new()
    };
    format!("{} current{f}{duty}", d.kind.name())
}

fn label_of(l: Option<i8>) -> String {
    l.map_or("no period (unforced)".into(), label_name)
}

/// Renders `panels` side by side into one PNG at `path`.
fn write_panels(path: &Path, panels: &[XyFigure]) -> Result<(), ProductError> {
    let (w, h) = panels[0].size;
    let total = w * panels.len() as u32;
    let mut rgb = vec![255u8; (total * h * 3) as usize];
    for (k, fig) in panels.iter().enumerate() {
        let part = render_rgb(fig)?;
        for y in 0..h as usize {
            let row = y * total as usize * 3 + k * w as usize * 3;
            rgb[row..row + w as usize * 3]
                .copy_from_slice(&part[y * w as usize * 3..(y + 1) * w as usize * 3]);
        }
    }
    io::atomic::write_atomic(path, &encode_png(&rgb, (total, h))?)?;
    Ok(())
}

fn pairs(v: &[[f64; 2]]) -> Vec<(f64, f64)> {
    v.iter().map(|p| (p[0], p[1])).collect()
}

fn figure(dir: &Path, c: &Comparison) -> Result<(), ProductError> {
    let path = dir.join(format!("compare-{}.png", c.name()));
    match c {
        Comparison::Trajectory(t) => {
            let what = if t.synthetic { "SYNTHETIC" } else { "measured" };
            let all = t
                .models
                .iter()
                .map(|m| &m.portrait)
                .chain([&t.measured.portrait]);
            let x = fit_range(all.clone().flat_map(|p| p.iter().map(|q| q[0])));
            let y = fit_range(all.flat_map(|p| p.iter().map(|q| q[1])));
            let panel = |title: String, pts: &[[f64; 2]], color, legend: &str| {
                let mut fig = XyFigure::new(title, "θ (rad)", "dθ/dt (rad/s)").with(
                    pairs(pts),
                    Mark::Line(1),
                    color,
                    Some(legend),
                );
                fig.x_range = Some(x);
                fig.y_range = Some(y);
                fig.size = (620, 540);
                fig
            };
            let f = t
                .drive
                .f
                .map_or(String::new(), |f| format!(" {} Hz", io::text::num(f)));
            let mut panels = vec![panel(
                format!(
                    "{what}: {}{f} {} mA, {}",
                    t.drive.kind.name(),
                    io::text::num(1e3 * t.drive.im),
                    label_of(t.measured.label)
                ),
                &t.measured.portrait,
                MEASURED,
                if t.synthetic {
                    "synthetic (not measured)"
                } else {
                    "measured"
                },
            )];
            for m in &t.models {
                panels.push(panel(
                    format!(
                        "model {}: {}, distance {:.2e} rad",
                        m.model.name(),
                        label_of(m.label),
                        m.portrait_distance
                    ),
                    &m.portrait,
                    model_color(m.model),
                    &format!("model {}", m.model.name()),
                ));
            }
            write_panels(&path, &panels)
        }
        Comparison::Amplitude(a) => {
            let what = if a.synthetic {
                "SYNTHETIC up-sweep (not measured)"
            } else {
                "measured up-sweep"
            };
            let mut fig = XyFigure::new(
                format!("{what}: {}", drive_text(&a.drive)),
                "I_m (A)",
                "θm (rad)",
            );
            for m in &a.models {
                fig = fig.with(
                    m.sweep.clone(),
                    Mark::Line(2),
                    model_color(m.model),
                    Some(&format!(
                        "model {} up-sweep ({:.1}% off)",
                        m.model.name(),
                        100.0 * m.theta_m_rel_error
                    )),
                );
            }
            fig = fig.with(
                a.im.iter()
                    .copied()
                    .zip(a.theta_m.iter().copied())
                    .collect(),
                Mark::Dots(5),
                MEASURED,
                Some(if a.synthetic {
                    "synthetic points"
                } else {
                    "measured"
                }),
            );
            crate::render::plot::write_png(&path, &fig)?;
            Ok(())
        }
    }
}

/// Writes every output of a finished comparison into `dir`.
pub(super) fn write(
    dir: &Path,
    spec: &CompareSpec,
    report: &CompareReport,
    prepared: &[Prepared],
    kinds: &[RecordKind],
    settings: Value,
) -> Result<(), ProductError> {
    for c in &report.records {
        figure(dir, c)?;
    }
    let mut rows = Vec::new();
    for c in &report.records {
        match c {
            Comparison::Trajectory(t) => {
                for m in &t.models {
                    rows.push(vec![
                        t.name.clone(),
                        "trajectory".into(),
                        m.model.name().into(),
                        t.measured.label.map_or("".into(), |l| l.to_string()),
                        m.label.map_or("".into(), |l| l.to_string()),
                        m.period_agrees.map_or("".into(), |a| a.to_string()),
                        format!("{:.6e}", t.measured.theta_m),
                        format!("{:.6e}", m.theta_m),
                        format!("{:.6e}", m.theta_m_rel_error),
                        format!("{:.6e}", m.portrait_distance),
                    ]);
                }
            }
            Comparison::Amplitude(a) => {
                for m in &a.models {
                    rows.push(vec![
                        a.name.clone(),
                        "amplitude".into(),
                        m.model.name().into(),
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        format!("{:.6e}", m.theta_m_rel_error),
                        String::new(),
                    ]);
                }
            }
        }
    }
    io::csv::write_rows(
        &dir.join("compare.csv"),
        &[
            "record",
            "kind",
            "model",
            "measured_period",
            "model_period",
            "period_agrees",
            "theta_m_measured_rad",
            "theta_m_model_rad",
            "theta_m_rel_error",
            "portrait_distance_rad",
        ],
        rows.into_iter(),
    )?;
    let synthetic: Vec<&str> = report
        .records
        .iter()
        .filter(|c| match c {
            Comparison::Trajectory(t) => t.synthetic,
            Comparison::Amplitude(a) => a.synthetic,
        })
        .map(|c| c.name())
        .collect();
    let windows: Vec<Value> = prepared
        .iter()
        .map(|p| match &p.work {
            Work::Trajectory(t) => json!({"name": p.entry.name, "half_width_s": t.fit.half_width}),
            Work::Amplitude { grid, .. } => {
                json!({"name": p.entry.name, "grid_points": grid.len()})
            }
        })
        .collect();
    io::sidecar::write(
        &dir.join("compare.json"),
        &report.params,
        json!({
            "command": "compare",
            "settings": settings,
            "synthetic_records": synthetic,
            "definitions": {
                "start": "each model starts from the record's first strobe point (theta, omega at t = n/f, phase 0) and runs --transient seconds before the compared window (off/dc: from the record's first smoothed state, no transient)",
                "period_agrees": "the simulated strobe points, given the record's own period test (its tolerances), have the record's period",
                "theta_m_rel_error": "trajectory: |theta_m(model) - theta_m(record)| / theta_m(record), theta_m = half the range of theta over the window; amplitude: sum |theta_m(model) - theta_m(record)| / sum theta_m(record) over the record's points",
                "portrait_distance_rad": format!("symmetric mean nearest-point distance in (theta, omega/Omega), Omega = sqrt((C + gamma)/J), both portraits every {} s (record: the local cubic's theta, omega)", PORTRAIT_SPACING),
                "sweep": format!("amplitude records: each model's up-sweep (continuation from (0.1 rad, 0)) over the record's I_m range in steps of at most {} A", io::text::num(spec.sweep_step)),
            },
            "windows": windows,
            "kinds": kinds,
            "records": report.records,
            "results": {
                "instance_steps": report.instance_steps,
                "wall_time_s": report.wall_s,
            },
        }),
    )?;
    Ok(())
}
