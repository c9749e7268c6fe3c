//! Reading a map folder for `curves --seed-from`: its spec and labels (through the map's own
//! reader) and its final states.

use crate::io::npy;
use crate::orbit::curve::MapCells;
use anyhow::{bail, Context, Result};
use std::path::Path;

/// Reads a `magpend map` directory's `meta.json`, `label.npy` and `final_state.npy`; a parameter
/// set that is not physical or arrays of the wrong shape are an error naming the file.
pub fn read_map_cells(dir: &Path) -> Result<MapCells> {
    let map = crate::products::map::load_map(dir)?;
    map.spec
        .params
        .validate()
        .with_context(|| format!("{}: params", dir.join("meta.json").display()))?;
    let shape = [map.spec.im.n, map.spec.f.n];
    if map.layers.label.len() != shape[0] * shape[1] {
        bail!(
            "{} holds {} labels: expected {} × {} from meta.json",
            dir.join("label.npy").display(),
            map.layers.label.len(),
            shape[0],
            shape[1]
        );
    }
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
