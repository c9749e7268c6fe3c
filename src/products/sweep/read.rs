//! Reading a sweep back: a `magpend sweep` folder (its `meta.json`, `sweep.csv` and
//! `poincare.csv`), or a computed [`SweepResult`], as the traces the orbit numerics explain
//! ([`SweepTrace`]).

use super::SweepResult;
use crate::model::{CurrentKind, Params, TorqueModel};
use crate::orbit::jumps::SweepTrace;
use crate::orbit::Parameter;
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A sweep read from its folder: its physics, axis, fixed value, branches and Poincaré points.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepDir {
    /// The folder.
    pub dir: PathBuf,
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The swept parameter.
    pub axis: Parameter,
    /// The fixed parameter's values (one per sweep).
    pub fixed: Vec<f64>,
    /// One trace per branch of the first fixed value, in the file's order.
    pub traces: Vec<SweepTrace>,
    /// (branch name, parameter, Poincaré θ) of every point.
    pub points: Vec<(String, f64, f64)>,
}

/// What is read of a sweep's `meta.json`.
#[derive(Deserialize)]
struct Meta {
    command: String,
    params: Params,
    settings: MetaSettings,
    sweep: MetaSweep,
}

#[derive(Deserialize)]
struct MetaSettings {
    model: TorqueModel,
    current: CurrentKind,
    duty: f64,
}

#[derive(Deserialize)]
struct MetaSweep {
    axis: Parameter,
    fixed: MetaFixed,
}

#[derive(Deserialize)]
struct MetaFixed {
    values: Vec<f64>,
}

/// The trace of branch `b` of a computed sweep (its steps in run order).
pub fn trace_of(res: &SweepResult, b: usize) -> SweepTrace {
    let br = &res.branches[b];
    SweepTrace {
        name: br.name.to_string(),
        values: br.order.iter().map(|&i| res.spec.values[i]).collect(),
        period: br.order.iter().map(|&i| br.period[i]).collect(),
        theta_m: br.order.iter().map(|&i| br.records[i].amplitude).collect(),
        final_state: br
            .order
            .iter()
            .map(|&i| br.records[i].final_state)
            .collect(),
    }
}

fn column(header: &[&str], name: &str, file: &Path) -> Result<usize> {
    header
        .iter()
        .position(|h| *h == name)
        .with_context(|| format!("{} has no column {name}", file.display()))
}

/// The header and rows of a CSV file of the folder.
fn read_csv(dir: &Path, name: &str) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect();
    Ok((
        header,
        lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect(),
    ))
}

/// Reads the `sweep.csv`, `poincare.csv` and `meta.json` of a `magpend sweep` folder; a value
/// that is not a finite number, a period outside -1..=127, or a sweep without points at its first
/// fixed value is an error naming the file.
pub fn read_sweep(dir: &Path) -> Result<SweepDir> {
    let meta_path = dir.join("meta.json");
    let text = std::fs::read_to_string(&meta_path).with_context(|| {
        format!(
            "cannot read {}: expected a `magpend sweep` output directory",
            meta_path.display()
        )
    })?;
    let meta: Meta = serde_json::from_str(&text).with_context(|| {
        format!(
            "{} is not a sweep's sidecar (expected its command, params, settings.model, settings.current, settings.duty, sweep.axis and sweep.fixed.values)",
            meta_path.display()
        )
    })?;
    if meta.command != "sweep" {
        bail!(
            "{} was written by `magpend {}`: expected a `magpend sweep` output directory",
            meta_path.display(),
            meta.command
        );
    }
    meta.params
        .validate()
        .with_context(|| format!("{}: the parameter set", meta_path.display()))?;
    let fixed = meta.sweep.fixed.values;
    let first = *fixed
        .first()
        .with_context(|| format!("{} names no fixed value", meta_path.display()))?;
    let num = |s: &str, file: &str| -> Result<f64> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("'{s}' in {}/{file} is not a finite number", dir.display()))
    };
    let period = |s: &str, file: &str| -> Result<i8> {
        s.trim().parse::<i8>().ok().filter(|&p| p >= -1).with_context(|| {
            format!(
                "period '{s}' in {}/{file} is invalid: expected -1 (diverged), 0 (chaotic) or a period >= 1",
                dir.display()
            )
        })
    };
    let (header, rows) = read_csv(dir, "sweep.csv")?;
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    let file = dir.join("sweep.csv");
    let [c_branch, c_fixed, c_run, c_param, c_period, c_amp, c_th, c_om] = [
        "branch",
        "fixed",
        "run_order",
        "param",
        "period",
        "amplitude_rad",
        "final_theta_rad",
        "final_omega_rad_per_s",
    ]
    .map(|n| column(&h, n, &file));
    let (c_branch, c_fixed, c_run, c_param, c_period, c_amp, c_th, c_om) = (
        c_branch?, c_fixed?, c_run?, c_param?, c_period?, c_amp?, c_th?, c_om?,
    );
    let mut traces: Vec<(SweepTrace, Vec<usize>)> = Vec::new();
    for r in &rows {
        if r.len() < header.len() || num(&r[c_fixed], "sweep.csv")? != first {
            continue;
        }
        let name = r[c_branch].clone();
        let k = match traces.iter().position(|(t, _)| t.name == name) {
            Some(k) => k,
            None => {
                traces.push((
                    SweepTrace {
                        name,
                        values: vec![],
                        period: vec![],
                        theta_m: vec![],
                        final_state: vec![],
                    },
                    vec![],
                ));
                traces.len() - 1
            }
        };
        let (t, order) = &mut traces[k];
        t.values.push(num(&r[c_param], "sweep.csv")?);
        t.period.push(period(&r[c_period], "sweep.csv")?);
        t.theta_m.push(num(&r[c_amp], "sweep.csv")?);
        t.final_state
            .push([num(&r[c_th], "sweep.csv")?, num(&r[c_om], "sweep.csv")?]);
        let run = r[c_run].trim().parse::<usize>().with_context(|| {
            format!(
                "run_order '{}' in {}/sweep.csv is not a whole number",
                r[c_run],
                dir.display()
            )
        })?;
        order.push(run);
    }
    if traces.is_empty() {
        bail!(
            "{} holds no steps at the fixed value {first}: expected the sweep.csv of `magpend sweep`",
            file.display()
        );
    }
    // Into run order.
    let traces = traces
        .into_iter()
        .map(|(t, order)| {
            let mut idx: Vec<usize> = (0..order.len()).collect();
            idx.sort_by_key(|&i| order[i]);
            SweepTrace {
                name: t.name,
                values: idx.iter().map(|&i| t.values[i]).collect(),
                period: idx.iter().map(|&i| t.period[i]).collect(),
                theta_m: idx.iter().map(|&i| t.theta_m[i]).collect(),
                final_state: idx.iter().map(|&i| t.final_state[i]).collect(),
            }
        })
        .collect();
    let (header, rows) = read_csv(dir, "poincare.csv")?;
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    let file = dir.join("poincare.csv");
    let (c_branch, c_fixed, c_param, c_theta) = (
        column(&h, "branch", &file)?,
        column(&h, "fixed", &file)?,
        column(&h, "param", &file)?,
        column(&h, "theta_rad", &file)?,
    );
    let mut points = Vec::new();
    for r in &rows {
        if r.len() < header.len() || num(&r[c_fixed], "poincare.csv")? != first {
            continue;
        }
        points.push((
            r[c_branch].clone(),
            num(&r[c_param], "poincare.csv")?,
            num(&r[c_theta], "poincare.csv")?,
        ));
    }
    Ok(SweepDir {
        dir: dir.to_path_buf(),
        params: meta.params,
        model: meta.settings.model,
        current: meta.settings.current,
        duty: meta.settings.duty,
        axis: meta.sweep.axis,
        fixed,
        traces,
        points,
    })
}
