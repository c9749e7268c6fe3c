//! Reading a `bifurcations.json` of `continue` back (the seeds of `curves`): its settings as the
//! writer's own [`ContinueSettings`], its points, and the parameter set, each checked.

use super::outputs::ContinueSettings;
use crate::model::{CurrentKind, Params};
use crate::orbit::curve::{BifurcationEntry, BifurcationsFile};
use crate::orbit::shooting::MAX_PERIOD;
use crate::orbit::{BifurcationKind, Parameter};
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use serde_json::Value;
use std::path::Path;

/// What is read of one point of `bifurcations`.
#[derive(Deserialize)]
struct Entry {
    kind: BifurcationKind,
    period: usize,
    axis: Parameter,
    parameter: f64,
    fixed: Fixed,
    state: [f64; 2],
    note: Option<String>,
}

#[derive(Deserialize)]
struct Fixed {
    value: f64,
}

fn field<'a>(v: &'a Value, key: &str, path: &Path) -> Result<&'a Value> {
    let x = &v[key];
    if x.is_null() {
        bail!(
            "{} has no \"{key}\": expected the bifurcations.json of `magpend continue`",
            path.display()
        );
    }
    Ok(x)
}

fn parse<T: for<'de> Deserialize<'de>>(v: &Value, what: &str, path: &Path) -> Result<T> {
    serde_json::from_value(v.clone())
        .with_context(|| format!("{}: {what} is malformed", path.display()))
}

/// Reads a `bifurcations.json` (or the one in a `magpend continue` directory); a missing or
/// malformed key, a period outside 1..=64, or a parameter set that is not physical is an error
/// naming it.
pub fn read_bifurcations(path: &Path) -> Result<BifurcationsFile> {
    let path = if path.is_dir() {
        path.join("bifurcations.json")
    } else {
        path.to_path_buf()
    };
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "cannot read {}: expected the bifurcations.json of `magpend continue`",
            path.display()
        )
    })?;
    let v: Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    if v["command"] != "continue" {
        bail!(
            "{} was not written by `magpend continue` (command {}): expected its bifurcations.json",
            path.display(),
            v["command"]
        );
    }
    let settings: ContinueSettings = parse(field(&v, "settings", &path)?, "settings", &path)?;
    if settings.current == CurrentKind::Dc || !(settings.duty > 0.0 && settings.duty < 1.0) {
        bail!(
            "{}: settings.current {} with duty {} is invalid: expected sine or square and a duty in (0, 1)",
            path.display(),
            settings.current.name(),
            settings.duty
        );
    }
    let params: Params = parse(field(&v, "params", &path)?, "params", &path)?;
    params
        .validate()
        .with_context(|| format!("{}: params", path.display()))?;
    let list = field(&v, "bifurcations", &path)?
        .as_array()
        .with_context(|| format!("{}: \"bifurcations\" is not a list", path.display()))?;
    let mut entries = Vec::with_capacity(list.len());
    for (index, b) in list.iter().enumerate() {
        let e: Entry = parse(b, &format!("bifurcations[{index}]"), &path)?;
        if e.period == 0 || e.period > MAX_PERIOD {
            bail!(
                "{}: bifurcations[{index}].period {} is invalid: expected 1..={MAX_PERIOD}",
                path.display(),
                e.period
            );
        }
        let (f, im) = match e.axis {
            Parameter::Im => (e.fixed.value, e.parameter),
            Parameter::F => (e.parameter, e.fixed.value),
        };
        if !(f > 0.0 && im >= 0.0) {
            bail!(
                "{}: bifurcations[{index}] at f = {} Hz, I_m = {} A is invalid: expected f > 0 and I_m >= 0",
                path.display(),
                crate::io::text::num(f),
                crate::io::text::num(im)
            );
        }
        entries.push(BifurcationEntry {
            index,
            kind: e.kind,
            period: e.period,
            f,
            im,
            axis: e.axis,
            state: e.state,
            note: e.note,
        });
    }
    Ok(BifurcationsFile {
        params,
        model: settings.model,
        current: settings.current,
        duty: settings.duty,
        dt_max: settings.dt_max_s,
        min_steps: settings.min_steps,
        entries,
        path,
    })
}
