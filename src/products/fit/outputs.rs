//! fit's outputs: `params.toml`, `fit.json`, `fit.csv`, `fit.png` and `meta.json`.

use super::{FitReport, FitSpec};
use crate::experiment::fit::FitRecord;
use crate::io;
use crate::products::classify::MEASURED;
use crate::products::compare::model_color;
use crate::products::driver::ProductError;
use crate::render::plot::{encode_png, fit_range, render_rgb, Mark, XyFigure};
use serde_json::{json, Value};
use std::path::Path;

/// Panel size in `fit.png`, pixels.
const PANEL: (u32, u32) = (640, 360);

/// Writes every output of a finished fit into `dir`.
pub(super) fn write(
    dir: &Path,
    spec: &FitSpec,
    report: &FitReport,
    records: &[FitRecord],
    settings: Value,
) -> Result<(), ProductError> {
    let r = &report.result;
    let fitted: Vec<&str> = r
        .estimates
        .iter()
        .filter(|e| e.identified)
        .map(|e| e.key.name())
        .collect();
    let mut header = format!(
        "Fitted by magpend fit (model {}) from {}: {} fitted, every other value the start set's ({}).",
        report.model.name(),
        spec.experiment.display(),
        if fitted.is_empty() {
            "nothing".to_string()
        } else {
            fitted.join(", ")
        },
        report.start.name
    );
    if !report.synthetic.is_empty() {
        header += &format!(
            "\nSYNTHETIC records (not measured): {}.",
            report.synthetic.join(", ")
        );
    }
    let mut params = r.params.clone();
    params.name = format!("fitted from {}", spec.experiment.display());
    io::atomic::write_atomic(&dir.join("params.toml"), params.to_toml(&header).as_bytes())?;
    let estimates: Vec<Value> = r
        .estimates
        .iter()
        .map(|e| {
            json!({
                "key": e.key.name(),
                "unit": e.key.unit(),
                "start": e.start,
                "value": e.value,
                "identified": e.identified,
                "standard_error": e.standard_error,
                "relative_standard_error": e.standard_error.map(|s| s / e.value.abs()),
                "interval_95": e.interval.map(|(a, b)| [a, b]),
                "standard_error_independent_residuals": e.independent_error,
            })
        })
        .collect();
    let per_record: Vec<Value> = r
        .records
        .iter()
        .zip(records)
        .map(|(f, rec)| {
            json!({
                "name": f.name,
                "samples": f.samples,
                "fitted_samples": f.fitted_samples,
                "segments": f.segments,
                "rms_rad": f.rms,
                "noise_rad": f.noise,
                "encoder_step_rad": rec.quantum,
                "rms_over_noise": f.rms / f.noise,
                "max_defect": {"theta_rad": f.max_defect[0], "omega_rad_per_s": f.max_defect[1]},
                "synthetic": report.synthetic.contains(&f.name),
            })
        })
        .collect();
    let p = r.correlated.len();
    let correlation: Vec<Vec<f64>> = (0..p)
        .map(|i| (0..p).map(|j| r.correlation[(i, j)]).collect())
        .collect();
    let undetermined: Vec<Value> = r
        .undetermined
        .iter()
        .map(|u| {
            json!({
                "combination": u.combination,
                "held_at_start": u.held.iter().map(|k| k.name()).collect::<Vec<_>>(),
                "relative_standard_error": u.relative_error,
            })
        })
        .collect();
    let body = json!({
        "command": "fit",
        "model": report.model.name(),
        "estimates": estimates,
        "correlation": {
            "keys": r.correlated.iter().map(|k| k.name()).collect::<Vec<_>>(),
            "matrix": correlation,
        },
        "undetermined": undetermined,
        "records": per_record,
        "left_out_amplitude_records": report.left_out,
        "synthetic_records": report.synthetic,
        "residual_sigma_over_noise": r.sigma_ratio,
        "singular_values_relative": r.singular_values,
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "stop": r.stop.name(),
        "converged": r.stop.converged(),
        "cost_history": r.history,
        "segment_s": r.segment_seconds,
        "rk4_steps": r.steps,
        "wall_time_s": report.wall_s,
        "definitions": {
            "standard_error": "sandwich N^-1 M N^-1 at the optimum: N the normal matrix of the samples and continuity, M the covariance of the scores under the encoder's quantisation (uniform within a step, its correlations along the trajectory) plus any residual noise in excess of it",
            "interval_95": "value +- 1.96 standard errors",
            "noise_rad": "q/sqrt(12) of a quantised record (q the encoder step), else the record's measured noise (local cubic residuals)",
            "undetermined": "a combination of relative changes of the asked parameters whose relative standard error exceeds 1 at the optimum: its main parameters are held at their start values and not reported as fitted",
        },
    });
    let text = serde_json::to_string_pretty(&body).map_err(anyhow::Error::from)? + "\n";
    io::atomic::write_atomic(&dir.join("fit.json"), text.as_bytes())?;
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.10e}"));
    io::csv::write_rows(
        &dir.join("fit.csv"),
        &[
            "key",
            "unit",
            "start",
            "value",
            "standard_error",
            "interval_95_low",
            "interval_95_high",
            "identified",
        ],
        r.estimates.iter().map(|e| {
            vec![
                e.key.name().to_string(),
                e.key.unit().to_string(),
                format!("{:.10e}", e.start),
                format!("{:.10e}", e.value),
                cell(e.standard_error),
                cell(e.interval.map(|i| i.0)),
                cell(e.interval.map(|i| i.1)),
                e.identified.to_string(),
            ]
        }),
    )?;
    figure(&dir.join("fit.png"), report, records)?;
    let mut meta = json!({"command": "fit", "settings": settings});
    io::sidecar::extend(
        &mut meta,
        &json!({"outputs": ["params.toml", "fit.json", "fit.csv", "fit.png", "meta.json"]}),
    );
    io::sidecar::write(&dir.join("meta.json"), &r.params, meta)?;
    Ok(())
}

/// Per record a row of two panels: measured and fitted θ(t), and the residual θ_model − θ with
/// the encoder step's ±q/2 band.
fn figure(path: &Path, report: &FitReport, records: &[FitRecord]) -> Result<(), ProductError> {
    let color = model_color(report.model);
    let mut rows = vec![];
    for (f, rec) in report.result.records.iter().zip(records) {
        let what = if report.synthetic.contains(&f.name) {
            "SYNTHETIC (not measured)"
        } else {
            "measured"
        };
        let measured: Vec<(f64, f64)> = rec
            .t
            .iter()
            .copied()
            .zip(rec.theta.iter().copied())
            .collect();
        let model: Vec<(f64, f64)> = rec.t.iter().copied().zip(f.model.iter().copied()).collect();
        let mut left = XyFigure::new(format!("{} ({what})", f.name), "t (s)", "θ (rad)")
            .with(measured, Mark::Dots(1), MEASURED, Some(what))
            .with(
                model,
                Mark::Line(1),
                color,
                Some(&format!("fitted model {}", report.model.name())),
            );
        left.size = PANEL;
        let residual: Vec<(f64, f64)> = rec
            .t
            .iter()
            .zip(f.model.iter().zip(&rec.theta))
            .map(|(t, (m, y))| (*t, m - y))
            .collect();
        let half = rec.quantum.map_or(f.noise, |q| q / 2.0);
        let (t0, t1) = (rec.t[0], rec.t[rec.t.len() - 1]);
        let mut right = XyFigure::new(
            format!(
                "residual: RMS {:.2e} rad = {:.2} noise units",
                f.rms,
                f.rms / f.noise
            ),
            "t (s)",
            "θ_model − θ (rad)",
        )
        .with(residual.clone(), Mark::Dots(1), color, Some("residual"));
        for s in [-half, half] {
            right = right.with(
                vec![(t0, s), (t1, s)],
                Mark::Dashed(1),
                MEASURED,
                (s > 0.0).then_some(if rec.quantum.is_some() {
                    "± half an encoder step"
                } else {
                    "± noise level"
                }),
            );
        }
        let y = fit_range(residual.iter().map(|p| p.1).chain([-half, half]));
        right.y_range = Some(y);
        right.size = PANEL;
        rows.push([left, right]);
    }
    let (w, h) = PANEL;
    let (total_w, total_h) = (2 * w, h * rows.len() as u32);
    let mut rgb = vec![255u8; (total_w * total_h * 3) as usize];
    for (i, row) in rows.iter().enumerate() {
        for (k, fig) in row.iter().enumerate() {
            let part = render_rgb(fig)?;
            for y in 0..h as usize {
                let at = ((i * h as usize + y) * total_w as usize + k * w as usize) * 3;
                rgb[at..at + w as usize * 3]
                    .copy_from_slice(&part[y * w as usize * 3..(y + 1) * w as usize * 3]);
            }
        }
    }
    io::atomic::write_atomic(path, &encode_png(&rgb, (total_w, total_h))?)?;
    Ok(())
}
