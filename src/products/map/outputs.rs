//! A map's outputs: its records arranged as (n_Im, n_f) arrays, streamed band by band into
//! `.npy` files, the raw and annotated images, `summary.csv` and `meta.json`.

use super::ensemble::{verdict, EnsembleArrays, EnsembleSummary};
use super::figures::{self, Frame, Uncertain};
use super::MapSpec;
use crate::io;
use crate::io::npy::NpyStream;
use crate::job::tiles::Tiling;
use crate::job::{Plan, Record};
use crate::model::CurrentKind;
use crate::record::label_name;
use crate::render::map_image::{write_raw, ColorGrid};
use crate::render::palette::label_color;
use anyhow::Result;
use serde_json::{json, Value};
use std::path::Path;

/// The records of a map, delivered band by band: each band is a run of whole rows (row-major), bands
/// in row order, so outputs can be streamed and memory stays bounded by one band.
pub trait RecordBands {
    /// Number of bands.
    fn bands(&self) -> usize;
    /// The records of band `b`.
    fn band(&self, b: usize) -> Result<Vec<Record>>;
}

/// Records already in memory (a multi-IC map): one band.
impl RecordBands for Vec<Record> {
    fn bands(&self) -> usize {
        1
    }
    fn band(&self, _: usize) -> Result<Vec<Record>> {
        Ok(self.to_vec())
    }
}

/// Records in saved tiles of a [`Tiling::Blocks`] map: band b is the b-th row of blocks, read
/// through `load(tile, records)`; each cell has `per_cell` records (an ensemble's members).
pub struct TileBands<'a> {
    /// The tiling.
    pub tiling: Tiling,
    /// Records per cell (1, or the members of an ensemble).
    pub per_cell: usize,
    /// Reads one tile's records.
    pub load: &'a dyn Fn(usize, usize) -> Result<Vec<Record>>,
}

impl RecordBands for TileBands<'_> {
    fn bands(&self) -> usize {
        match self.tiling {
            Tiling::Blocks {
                rows, block_rows, ..
            } => rows.div_ceil(block_rows),
            Tiling::Linear { .. } => 1,
        }
    }

    fn band(&self, b: usize) -> Result<Vec<Record>> {
        let Tiling::Blocks {
            rows,
            cols,
            block_rows,
            block_cols,
        } = self.tiling
        else {
            let n = self.tiling.count();
            let mut all = Vec::new();
            for t in 0..n {
                all.extend((self.load)(
                    t,
                    self.tiling.instances(t).len() * self.per_cell,
                )?);
            }
            return Ok(all);
        };
        let k = self.per_cell;
        let band_rows = block_rows.min(rows - b * block_rows);
        let per_row = cols.div_ceil(block_cols);
        let mut out = vec![None; band_rows * cols * k];
        for bc in 0..per_row {
            let t = b * per_row + bc;
            let idx = self.tiling.instances(t);
            let records = (self.load)(t, idx.len() * k)?;
            for (&i, members) in idx.iter().zip(records.chunks(k)) {
                let at = (i - b * block_rows * cols) * k;
                for (m, &r) in members.iter().enumerate() {
                    out[at + m] = Some(r);
                }
            }
        }
        Ok(out
            .into_iter()
            .map(|r| r.expect("blocks cover their band"))
            .collect())
    }
}

/// What writing a map's outputs found (for the summary line).
#[derive(Clone, Debug)]
pub struct MapSummary {
    /// (n_Im, n_f).
    pub shape: [usize; 2],
    /// Cells per label value −1..=10.
    pub counts: Vec<(i8, usize)>,
    /// Instance-steps the records represent.
    pub instance_steps: u64,
    /// Instance-steps computed in this run (less than `instance_steps` when tiles were resumed).
    pub computed_steps: u64,
    /// Wall time of the computation, s.
    pub wall_s: f64,
    /// The engine's description.
    pub engine: String,
    /// What the per-cell ensemble found (ensemble maps only).
    pub ensemble: Option<EnsembleSummary>,
}

impl MapSummary {
    /// Instance-steps computed per second of wall time.
    pub fn rate(&self) -> f64 {
        self.computed_steps as f64 / self.wall_s.max(1e-9)
    }
}

/// How the records were computed: wall time, engine, and the instance-steps computed in this run
/// (`None`: all of them).
pub struct RunInfo<'a> {
    /// Wall time, s.
    pub wall_s: f64,
    /// The engine's description.
    pub engine: &'a str,
    /// Instance-steps computed in this run.
    pub computed_steps: Option<u64>,
    /// Ensemble maps: cells below this confidence are marked uncertain in `figure.png`.
    pub min_confidence: f64,
}

/// The streamed arrays of a map.
struct Arrays {
    label: NpyStream<i8>,
    mean: NpyStream<f64>,
    amplitude: NpyStream<f64>,
    periods: NpyStream<u32>,
    final_state: NpyStream<f64>,
    poincare: NpyStream<f64>,
    lyapunov: Option<NpyStream<f64>>,
}

/// Writes every output of the map of `spec` into `dir`, reading its records band by band;
/// `settings` (an object) goes into `meta.json` with the results. Memory: one band of records plus
/// the label and period grids of the images (5 bytes per cell, 13 with `--lyapunov`, 9 more for an
/// ensemble). The ordinary arrays of an ensemble map hold member 0 (the map's initial condition);
/// the ensemble outputs are described in [`super::Ensemble`]'s module, and `figure.png` then shows
/// the mode with the cells below `min_confidence` hatched.
pub fn write_outputs(
    dir: &Path,
    spec: &MapSpec,
    plan: &Plan,
    records: &dyn RecordBands,
    run: RunInfo<'_>,
    settings: Value,
) -> Result<MapSummary> {
    let RunInfo {
        wall_s,
        engine,
        computed_steps,
        min_confidence,
    } = run;
    let shape = [spec.im.n, spec.f.n];
    let (rows, cols) = (shape[0], shape[1]);
    let mut arrays = Arrays {
        label: NpyStream::create(&dir.join("label.npy"), &shape)?,
        mean: NpyStream::create(&dir.join("mean_theta.npy"), &shape)?,
        amplitude: NpyStream::create(&dir.join("amplitude.npy"), &shape)?,
        periods: NpyStream::create(&dir.join("periods.npy"), &shape)?,
        final_state: NpyStream::create(&dir.join("final_state.npy"), &[rows, cols, 2])?,
        poincare: NpyStream::create(&dir.join("poincare.npy"), &[rows, cols, 2])?,
        lyapunov: if plan.lyapunov {
            Some(NpyStream::create(&dir.join("lyapunov.npy"), &shape)?)
        } else {
            None
        },
    };
    let steps: Vec<u64> = spec
        .f
        .centres()
        .iter()
        .map(|&f| plan.steps(f).get() as u64)
        .collect();
    let (mut labels, mut periods, mut lyapunov) = (
        Vec::with_capacity(rows * cols),
        Vec::with_capacity(rows * cols),
        Vec::new(),
    );
    let k = spec.members();
    let mut ensemble = if spec.ensemble.is_ordinary() {
        None
    } else {
        Some(EnsembleArrays::create(dir, shape)?)
    };
    let lasts: Vec<u32> = spec
        .f
        .centres()
        .iter()
        .map(|&f| plan.schedule(f).last)
        .collect();
    let mut instance_steps = 0u64;
    for b in 0..records.bands() {
        let all = records.band(b)?;
        let first = labels.len();
        instance_steps += all
            .iter()
            .enumerate()
            .map(|(i, r)| r.periods as u64 * steps[(first + i / k) % cols])
            .sum::<u64>();
        if let Some(e) = ensemble.as_mut() {
            let verdicts: Vec<_> = all
                .chunks(k)
                .enumerate()
                .map(|(i, members)| verdict(members, plan, lasts[(first + i) % cols]))
                .collect();
            e.append(&verdicts)?;
        }
        let band: Vec<Record> = if k == 1 {
            all
        } else {
            all.iter().step_by(k).copied().collect()
        };
        arrays.label.append(band.iter().map(|r| r.label))?;
        arrays.mean.append(band.iter().map(|r| r.mean_theta))?;
        arrays.amplitude.append(band.iter().map(|r| r.amplitude))?;
        arrays.periods.append(band.iter().map(|r| r.periods))?;
        arrays
            .final_state
            .append(band.iter().flat_map(|r| r.final_state))?;
        arrays
            .poincare
            .append(band.iter().flat_map(|r| r.poincare))?;
        if let Some(l) = arrays.lyapunov.as_mut() {
            l.append(band.iter().map(|r| r.lyapunov))?;
            lyapunov.extend(band.iter().map(|r| r.lyapunov));
        }
        labels.extend(band.iter().map(|r| r.label));
        periods.extend(band.iter().map(|r| r.periods));
    }
    anyhow::ensure!(
        labels.len() == rows * cols,
        "map assembly: {} records for {} cells",
        labels.len(),
        rows * cols
    );
    let Arrays {
        label,
        mean,
        amplitude,
        periods: periods_npy,
        final_state,
        poincare,
        lyapunov: lyapunov_npy,
    } = arrays;
    label.finish()?;
    mean.finish()?;
    amplitude.finish()?;
    periods_npy.finish()?;
    final_state.finish()?;
    poincare.finish()?;
    if let Some(l) = lyapunov_npy {
        l.finish()?;
    }

    // The axes: the cells' centres, f along the columns and I_m along the rows (row 0 lowest).
    io::npy::write(&dir.join("f.npy"), &spec.f.centres(), &[cols])?;
    io::npy::write(&dir.join("im.npy"), &spec.im.centres(), &[rows])?;

    let counts: Vec<(i8, usize)> = (-1..=10i8)
        .map(|l| (l, labels.iter().filter(|&&x| x == l).count()))
        .collect();
    let total = labels.len() as f64;
    io::csv::write_rows(
        &dir.join("summary.csv"),
        &["label", "name", "cells", "share"],
        counts.iter().filter(|&&(_, n)| n > 0).map(|&(l, n)| {
            vec![
                l.to_string(),
                label_name(l),
                n.to_string(),
                format!("{:.6}", n as f64 / total),
            ]
        }),
    )?;

    write_raw(
        &dir.join("map.png"),
        &ColorGrid::from_values(rows, cols, &labels, label_color),
    )?;
    let ensemble = match ensemble {
        Some(e) => Some(e.finish(k, min_confidence)?),
        None => None,
    };
    let frame = Frame::of(spec);
    match &ensemble {
        Some((modes, confidences, _)) if k > 1 => figures::periodicity(
            &dir.join("figure.png"),
            &frame,
            modes,
            Some(Uncertain {
                members: k,
                min_confidence,
                confidences,
            }),
            None,
        )?,
        _ => figures::periodicity(&dir.join("figure.png"), &frame, &labels, None, None)?,
    }
    drop(labels);
    if let Some((_, confidences, _)) = &ensemble {
        figures::confidence(&dir.join("confidence.png"), &frame, confidences, k, None)?;
    }
    let ensemble = ensemble.map(|(_, _, s)| s);
    let periods: Vec<f64> = periods.into_iter().map(f64::from).collect();
    figures::continuous(
        &dir.join("periods.png"),
        &frame,
        &periods,
        figures::finite_range(&periods),
        ("Periods integrated", "periods"),
        None,
    )?;
    if plan.lyapunov {
        figures::lyapunov(&dir.join("lyapunov.png"), &frame, &lyapunov, None)?;
    }

    let mut settings = settings;
    if spec.current == CurrentKind::Square {
        settings["effective_duty"] = effective_duty(spec, &steps);
    }
    let computed_steps = computed_steps.unwrap_or(instance_steps);
    let summary = MapSummary {
        shape,
        counts,
        instance_steps,
        computed_steps,
        wall_s,
        engine: engine.to_string(),
        ensemble,
    };
    let counts_json: Value = summary
        .counts
        .iter()
        .filter(|&&(_, n)| n > 0)
        .map(|&(l, n)| (label_name(l), json!(n)))
        .collect::<serde_json::Map<_, _>>()
        .into();
    io::sidecar::write(
        &dir.join("meta.json"),
        &spec.params,
        json!({
            "command": "map",
            "settings": settings,
            "plan": plan,
            "axes": {
                "shape": shape,
                "rows": {"name": "I_m", "unit": "A", "min": spec.im.min, "max": spec.im.max, "n": spec.im.n},
                "cols": {"name": "f", "unit": "Hz", "min": spec.f.min, "max": spec.f.max, "n": spec.f.n},
                "convention": "values at cell centres MIN + (i + 1/2)(MAX - MIN)/N; row 0 = lowest I_m; map.png has the lowest I_m at the bottom",
            },
            "labels": {"1..10": "period", "0": "chaotic (no period <= 10)", "-1": "diverged"},
            "palette": {"period-1": "cyan", "period-2": "red", "period-3": "magenta", "period-4": "green", "period-5..10": "black", "chaotic": "blue", "diverged": "grey (150,150,150)", "pending": "white"},
            "results": {
                "counts": counts_json,
                "engine": engine,
                "wall_time_s": wall_s,
                "instance_steps": instance_steps,
                "instance_steps_computed_this_run": computed_steps,
                "instance_steps_per_s": summary.rate(),
                "ensemble": summary.ensemble.as_ref().map(|e| json!({
                    "members": e.members,
                    "min_confidence": e.min_confidence,
                    "uncertain_share": e.uncertain_share,
                    "certain_share": e.certain_share,
                    "transient_limited_share": e.transient_limited_share,
                    "mode_tie_rule": "the tied label met first in member order (member 0 = the map's ic first)",
                    "transient_limited": format!("some runs chaotic at the cap and others periodic, or mode chaotic with median Lyapunov exponent < {} 1/s", super::LYAPUNOV_CLEARLY_POSITIVE),
                })),
            },
        }),
    )?;
    Ok(summary)
}

/// The square current's duty as integrated: N varies with f, so the least and greatest
/// `on_steps / N` over the map's frequency columns (`steps` holds N per column).
fn effective_duty(spec: &MapSpec, steps: &[u64]) -> Value {
    let current = crate::model::Current {
        kind: spec.current,
        amplitude: 0.0,
        duty: spec.duty,
    };
    let duties = steps.iter().map(|&n| current.effective_duty(n as u32));
    let (min, max) = duties.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    json!({"min": min, "max": max, "over": "the map's frequency columns (N varies with f)"})
}
