//! The files `curves` starts from: the `bifurcations.json` of `magpend continue` and the
//! directory of `magpend map` (its `meta.json`, `label.npy` and `final_state.npy`).

use super::super::BifurcationKind;
use crate::io::npy;
use crate::job::grid::AxisSpec;
use crate::model::{CurrentKind, Params, TorqueModel};
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// One bifurcation point of a `bifurcations.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct BifurcationEntry {
    /// Its index in the file's `bifurcations`.
    pub index: usize,
    /// Its kind.
    pub kind: BifurcationKind,
    /// The period of the branch it lies on.
    pub period: usize,
    /// f, Hz.
    pub f: f64,
    /// I_m, A.
    pub im: f64,
    /// The parameter that was continued (the other one was fixed).
    pub axis: crate::orbit::Parameter,
    /// Its first Poincaré point (θ, ω).
    pub state: [f64; 2],
    /// The file's remark (set where a period-2p branch meets its parent: the point is the
    /// parent's, listed again).
    pub note: Option<String>,
}

/// What a `bifurcations.json` holds.
#[derive(Clone, Debug, PartialEq)]
pub struct BifurcationsFile {
    /// The file read.
    pub path: PathBuf,
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// Largest RK4 step of the run, s (when recorded).
    pub dt_max: Option<f64>,
    /// Least steps per period of the run (when recorded).
    pub min_steps: Option<u32>,
    /// The points.
    pub entries: Vec<BifurcationEntry>,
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

/// Reads a `bifurcations.json` (or the one in a `magpend continue` directory).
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
    let settings = field(&v, "settings", &path)?;
    let list = field(&v, "bifurcations", &path)?
        .as_array()
        .with_context(|| format!("{}: \"bifurcations\" is not a list", path.display()))?;
    let mut entries = Vec::with_capacity(list.len());
    for (index, b) in list.iter().enumerate() {
        let what = |k: &str| format!("bifurcations[{index}].{k}");
        let axis: crate::orbit::Parameter = parse(field(b, "axis", &path)?, &what("axis"), &path)?;
        let parameter: f64 = parse(field(b, "parameter", &path)?, &what("parameter"), &path)?;
        let fixed: f64 = parse(&b["fixed"]["value"], &what("fixed.value"), &path)?;
        let (f, im) = match axis {
            crate::orbit::Parameter::Im => (fixed, parameter),
            crate::orbit::Parameter::F => (parameter, fixed),
        };
        entries.push(BifurcationEntry {
            index,
            kind: parse(field(b, "kind", &path)?, &what("kind"), &path)?,
            period: parse(field(b, "period", &path)?, &what("period"), &path)?,
            f,
            im,
            axis,
            state: parse(field(b, "state", &path)?, &what("state"), &path)?,
            note: b["note"].as_str().map(str::to_string),
        });
    }
    Ok(BifurcationsFile {
        params: parse(field(&v, "params", &path)?, "params", &path)?,
        model: parse(field(settings, "model", &path)?, "settings.model", &path)?,
        current: parse(
            field(settings, "current", &path)?,
            "settings.current",
            &path,
        )?,
        duty: parse(field(settings, "duty", &path)?, "settings.duty", &path)?,
        dt_max: settings["dt_max_s"].as_f64(),
        min_steps: settings["min_steps"].as_u64().map(|n| n as u32),
        entries,
        path,
    })
}

/// What `curves --seed-from` reads of a map directory.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCells {
    /// The directory.
    pub dir: PathBuf,
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The f axis (columns).
    pub f: AxisSpec,
    /// The I_m axis (rows, row 0 lowest).
    pub im: AxisSpec,
    /// The map's largest RK4 step, s.
    pub dt_max: f64,
    /// The map's least steps per period.
    pub min_steps: u32,
    /// Labels, row-major (n_Im, n_f): period 1..=10, 0 chaotic, −1 diverged.
    pub label: Vec<i8>,
    /// Final states (θ, ω) at a period boundary, row-major.
    pub final_state: Vec<[f64; 2]>,
}

/// Reads a `magpend map` directory's `meta.json`, `label.npy` and `final_state.npy`.
pub fn read_map(dir: &Path) -> Result<MapCells> {
    let map = crate::products::map::load_map(dir)?;
    let shape = [map.spec.im.n, map.spec.f.n];
    let path = dir.join("final_state.npy");
    let (data, got) = npy::read::<f64>(&path)?;
    if got != [shape[0], shape[1], 2] {
        bail!(
            "{} has shape {got:?}: expected [{}, {}, 2] from meta.json",
            path.display(),
            shape[0],
            shape[1]
        );
    }
    Ok(MapCells {
        dir: dir.to_path_buf(),
        params: map.spec.params,
        model: map.spec.model,
        current: map.spec.current,
        duty: map.spec.duty,
        f: map.spec.f,
        im: map.spec.im,
        dt_max: map.plan.dt_max,
        min_steps: map.plan.min_steps,
        label: map.layers.label,
        final_state: data.chunks(2).map(|c| [c[0], c[1]]).collect(),
    })
}
