//! Reading a map directory (`magpend map`, `merge` or `explore` output) back: its specification,
//! plan and arrays, for views, overlays and seeds.

use super::MapSpec;
use crate::io::checkpoint::RunDir;
use crate::io::npy;
use crate::job::tiles::Tiling;
use crate::job::Plan;
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use std::path::Path;

/// The per-cell layers of a block of a map, row-major within the block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layers {
    /// Label: period 1..=10, 0 chaotic, −1 diverged.
    pub label: Vec<i8>,
    /// Periods integrated (transient and window).
    pub periods: Vec<u32>,
    /// Mean θ over the window, rad.
    pub mean_theta: Vec<f64>,
    /// Amplitude θm over the window, rad.
    pub amplitude: Vec<f64>,
    /// Largest Lyapunov exponent, 1/s (when the plan computes it).
    pub lyapunov: Option<Vec<f64>>,
}

/// A map read from a map directory (`magpend map`, `merge` or `explore` output).
#[derive(Clone, Debug)]
pub struct LoadedMap {
    /// Physics, axes and initial condition.
    pub spec: MapSpec,
    /// The plan it was computed under.
    pub plan: Plan,
    /// Its tiling, when the directory says (to reproduce it with `--tile`).
    pub tiling: Option<Tiling>,
    /// The engine it was computed on, `{"backend", "precision"}`, when the directory says.
    pub engine: Option<Value>,
    /// The whole grid's layers.
    pub layers: Layers,
}

/// Reads the map in `dir` from its `meta.json` and `.npy` arrays.
pub fn load_map(dir: &Path) -> Result<LoadedMap> {
    let path = dir.join("meta.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "cannot read {}: expected a map directory written by `magpend map`",
            path.display()
        )
    })?;
    let meta: Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    if meta["command"] != "map" {
        bail!(
            "{} was written by `magpend {}`: expected a map directory (`magpend map`)",
            path.display(),
            meta["command"].as_str().unwrap_or("?")
        );
    }
    let field = |v: &Value, what: &str| -> Result<Value> {
        if v.is_null() {
            bail!("{} has no {what}", path.display())
        }
        Ok(v.clone())
    };
    let settings = &meta["settings"];
    let spec = MapSpec {
        params: serde_json::from_value(field(&meta["params"], "params")?)
            .with_context(|| format!("{}: params", path.display()))?,
        model: serde_json::from_value(field(&settings["model"], "settings.model")?)?,
        current: serde_json::from_value(field(&settings["current"], "settings.current")?)?,
        duty: serde_json::from_value(field(&settings["duty"], "settings.duty")?)?,
        f: serde_json::from_value(field(&settings["f_Hz"], "settings.f_Hz")?)?,
        im: serde_json::from_value(field(&settings["im_A"], "settings.im_A")?)?,
        ic: [
            serde_json::from_value(field(&settings["ic"]["theta0_rad"], "settings.ic")?)?,
            serde_json::from_value(field(&settings["ic"]["omega0_rad_per_s"], "settings.ic")?)?,
        ],
        ensemble: Default::default(),
    };
    let plan: Plan = serde_json::from_value(field(&meta["plan"], "plan")?)
        .with_context(|| format!("{}: plan", path.display()))?;
    let shape = [spec.im.n, spec.f.n];
    let label = read_grid::<i8>(&dir.join("label.npy"), shape)?;
    let periods = read_grid::<u32>(&dir.join("periods.npy"), shape)?;
    let mean_theta = read_grid::<f64>(&dir.join("mean_theta.npy"), shape)?;
    let amplitude = read_grid::<f64>(&dir.join("amplitude.npy"), shape)?;
    let lyapunov = if plan.lyapunov {
        Some(read_grid::<f64>(&dir.join("lyapunov.npy"), shape)?)
    } else {
        None
    };
    let tiling = serde_json::from_value(settings["tiling"].clone()).ok();
    let engine = RunDir::read_manifest(dir)
        .ok()
        .map(|m| m.identity["engine"].clone())
        .or_else(|| settings.get("identity").cloned())
        .or_else(|| {
            settings["backend"].as_str().map(|b| {
                json!({"backend": b, "precision": settings["precision"].as_str().unwrap_or("f64")})
            })
        });
    Ok(LoadedMap {
        spec,
        plan,
        tiling,
        engine,
        layers: Layers {
            label,
            periods,
            mean_theta,
            amplitude,
            lyapunov,
        },
    })
}

/// Reads a `.npy` grid and checks that its shape is `shape` (n_Im, n_f).
pub fn read_grid<T: npy::NpyElement>(path: &Path, shape: [usize; 2]) -> Result<Vec<T>> {
    let (data, got) = npy::read::<T>(path)?;
    if got != shape {
        bail!(
            "{} has shape {got:?}: expected {shape:?} from meta.json",
            path.display()
        );
    }
    Ok(data)
}
