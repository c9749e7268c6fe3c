//! `map --floquet`: every periodic cell's cycle refined by Newton–shooting from its final state
//! ([`crate::orbit::cells`]), written beside the map's other outputs as `floquet_max.npy`
//! (|μ|max, NaN where not periodic or Newton failed), `floquet.npy` ((n_Im, n_f, 2, 2): the two
//! multipliers as re, im), `floquet.png` (|μ|max on a continuous scale) and `floquet.json`
//! (settings and counts, failures by kind).

use super::{MapSpec, RecordBands};
use crate::io;
use crate::io::npy::NpyStream;
use crate::job::Plan;
use crate::orbit::cells::{floquet_arrays, refine_cells};
use crate::orbit::NewtonSettings;
use anyhow::Result;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// What the Floquet refinement of a map found.
#[derive(Clone, Debug, PartialEq)]
pub struct FloquetSummary {
    /// Periodic cells whose Newton converged.
    pub refined: usize,
    /// Cells not labelled periodic (chaotic, diverged).
    pub not_periodic: usize,
    /// Periodic cells whose Newton failed, by kind of failure.
    pub failed: BTreeMap<&'static str, usize>,
    /// Wall time of the refinement, s.
    pub wall_s: f64,
}

impl FloquetSummary {
    /// Cells whose Newton failed, all kinds together.
    pub fn failed_total(&self) -> usize {
        self.failed.values().sum()
    }
}

/// Refines the periodic cells of the map of `spec` (records band by band, cells of a band in
/// parallel) and writes `floquet_max.npy`, `floquet.npy`, `floquet.png` and `floquet.json` into
/// `dir`. Memory: one band of records plus one f64 per cell for the image.
pub fn write_floquet(
    dir: &Path,
    spec: &MapSpec,
    plan: &Plan,
    records: &dyn RecordBands,
    newton: &NewtonSettings,
) -> Result<FloquetSummary> {
    let started = Instant::now();
    let shape = [spec.im.n, spec.f.n];
    let mut max_npy = NpyStream::<f64>::create(&dir.join("floquet_max.npy"), &shape)?;
    let mut mult_npy =
        NpyStream::<f64>::create(&dir.join("floquet.npy"), &[shape[0], shape[1], 2, 2])?;
    let mut summary = FloquetSummary {
        refined: 0,
        not_periodic: 0,
        failed: BTreeMap::new(),
        wall_s: 0.0,
    };
    let mut max_abs = Vec::with_capacity(spec.cells());
    for b in 0..records.bands() {
        let band = records.band(b)?;
        let first = max_abs.len();
        let job = spec.tile_job(&(first..first + band.len()).collect::<Vec<_>>());
        let arrays = floquet_arrays(&refine_cells(&job, plan, &band, newton));
        max_npy.append(arrays.max_abs.iter().copied())?;
        mult_npy.append(arrays.multipliers)?;
        max_abs.extend(arrays.max_abs);
        summary.refined += arrays.refined;
        summary.not_periodic += arrays.not_periodic;
        for (k, n) in arrays.failed {
            *summary.failed.entry(k).or_default() += n;
        }
    }
    anyhow::ensure!(
        max_abs.len() == spec.cells(),
        "floquet assembly: {} records for {} cells",
        max_abs.len(),
        spec.cells()
    );
    max_npy.finish()?;
    mult_npy.finish()?;
    summary.wall_s = started.elapsed().as_secs_f64();
    super::figures::floquet(
        &dir.join("floquet.png"),
        &super::Frame::of(spec),
        &max_abs,
        None,
    )?;
    io::sidecar::write(
        &dir.join("floquet.json"),
        &spec.params,
        json!({
            "command": "map --floquet",
            "settings": {
                "newton": newton,
                "start": "each periodic cell's final state, period = its label, reduced to the least period",
                "steps_per_period": "the map's: the plan's step rule at each cell's f",
            },
            "arrays": {
                "floquet_max.npy": "(n_Im, n_f) |mu|max, NaN where not periodic or Newton failed",
                "floquet.npy": "(n_Im, n_f, 2, 2) the two multipliers as (re, im), NaN likewise",
            },
            "results": {
                "refined": summary.refined,
                "not_periodic": summary.not_periodic,
                "newton_failed": summary.failed_total(),
                "newton_failed_by_kind": summary.failed,
                "wall_time_s": summary.wall_s,
            },
        }),
    )?;
    Ok(summary)
}
