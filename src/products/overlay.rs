//! Bifurcation curves (`magpend curves`'s `curves.json`) drawn over a map's figures
//! (`map --overlay`, `magpend overlay`), and the share of the map's period-doubling boundaries
//! they explain.
//!
//! - Curves are white lines with a black edge, one dash pattern per kind: fold solid,
//!   period doubling dashed, Neimark–Sacker dotted; a legend entry per kind names the periods.
//! - Figures redrawn: `figure.png` (an ensemble map's with its uncertain cells hatched, as the map
//!   drew it), and `floquet.png`, `lyapunov.png`, `confidence.png` where the map has them.
//! - Agreement: the share of the P1|P2 and P2|P4 boundary cell pairs of the figure's labels that lie
//!   within [`WITHIN_CELLS`] cells of a period-doubling curve
//!   ([`crate::analysis::boundary_agreement`]).

use super::driver::{self, Dest, ProductError};
use super::map::figures::{self, Frame, Uncertain};
use super::map::{load_map, read_grid};
use crate::analysis::boundary_agreement::{agreement, Grid, PairAgreement};
use crate::observe::Observer;
use crate::orbit::BifurcationKind;
use crate::render::overlay::{Dash, Overlay, OverlayCurve};
use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Boundary pairs this close to a period-doubling curve, in cells, count as explained by it.
pub const WITHIN_CELLS: f64 = 1.5;

/// One curve of a `curves.json`: what the overlay and the agreement need of it.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedCurve {
    /// Fold, period doubling or Neimark–Sacker.
    pub kind: BifurcationKind,
    /// Period of the orbit with the critical multiplier.
    pub period: usize,
    /// Its points (f in Hz, I_m in A), in order along the curve.
    pub points: Vec<(f64, f64)>,
}

/// Reads the curves of a `curves.json` (`magpend curves` output).
pub fn read_curves(path: &Path) -> Result<Vec<TracedCurve>> {
    let text = std::fs::read_to_string(path).with_context(|| {
        format!(
            "cannot read {}: expected a curves.json written by `magpend curves`",
            path.display()
        )
    })?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| anyhow!("{} is not JSON: {e}", path.display()))?;
    let Some(list) = doc["curves"].as_array() else {
        bail!(
            "{} has no \"curves\" list: expected a curves.json written by `magpend curves`",
            path.display()
        );
    };
    list.iter()
        .enumerate()
        .map(|(i, c)| curve_of(c).map_err(|e| anyhow!("{}: curve {i}: {e}", path.display())))
        .collect()
}

fn curve_of(c: &Value) -> Result<TracedCurve> {
    let kind: BifurcationKind = serde_json::from_value(c["kind"].clone()).map_err(|_| {
        anyhow!(
            "kind {} is not a curve kind: expected \"fold\", \"period-doubling\" or \"neimark-sacker\"",
            c["kind"]
        )
    })?;
    let period = c["period"].as_u64().filter(|&p| p >= 1).ok_or_else(|| {
        anyhow!(
            "period {} is invalid: expected a whole number >= 1",
            c["period"]
        )
    })? as usize;
    let points = c["points"]
        .as_array()
        .ok_or_else(|| anyhow!("has no \"points\" list"))?
        .iter()
        .enumerate()
        .map(|(k, p)| match (p["f"].as_f64(), p["im"].as_f64()) {
            (Some(f), Some(im)) => Ok((f, im)),
            _ => Err(anyhow!("point {k} lacks numbers \"f\" and \"im\"")),
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(TracedCurve {
        kind,
        period,
        points,
    })
}

/// How a kind of curve is dashed.
pub fn dash_of(kind: BifurcationKind) -> Dash {
    match kind {
        BifurcationKind::Fold | BifurcationKind::BranchPoint => Dash::Solid,
        BifurcationKind::PeriodDoubling => Dash::Dashed,
        BifurcationKind::NeimarkSacker => Dash::Dotted,
    }
}

/// The overlay of `curves`: one legend entry per kind present, naming its periods.
pub fn overlay_of(curves: &[TracedCurve]) -> Overlay {
    let kinds = [
        BifurcationKind::Fold,
        BifurcationKind::BranchPoint,
        BifurcationKind::PeriodDoubling,
        BifurcationKind::NeimarkSacker,
    ];
    let legend = kinds
        .iter()
        .filter_map(|&k| {
            let mut periods: Vec<usize> = curves
                .iter()
                .filter(|c| c.kind == k)
                .map(|c| c.period)
                .collect();
            periods.sort_unstable();
            periods.dedup();
            (!periods.is_empty()).then(|| {
                let list: Vec<String> = periods.iter().map(|p| format!("P{p}")).collect();
                (dash_of(k), format!("{} of {}", k.short(), list.join(", ")))
            })
        })
        .collect();
    Overlay {
        curves: curves
            .iter()
            .map(|c| OverlayCurve {
                points: c.points.clone(),
                dash: dash_of(c.kind),
            })
            .collect(),
        legend,
    }
}

/// How well the period-doubling curves explain a map's P1|P2 and P2|P4 boundaries.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// P1|P2 boundary pairs near a period-doubling curve.
    pub p1_p2: PairAgreement,
    /// P2|P4 boundary pairs near a period-doubling curve.
    pub p2_p4: PairAgreement,
    /// Period-doubling curves compared with.
    pub pd_curves: usize,
}

impl Agreement {
    /// The sidecar's record: counts and shares (null where the map has no such boundary).
    pub fn to_json(&self) -> Value {
        let pair = |a: &PairAgreement| json!({"pairs": a.pairs, "near": a.near, "share": a.share(), "within_cells": a.within_cells});
        json!({
            "p1_p2": pair(&self.p1_p2),
            "p2_p4": pair(&self.p2_p4),
            "period_doubling_curves": self.pd_curves,
            "definition": "boundary cell pairs (edge neighbours labelled 1|2, or 2|4; position = midpoint of their centres) within within_cells cells of a period-doubling curve, distances in cell units",
        })
    }

    /// One line for the terminal.
    pub fn line(&self) -> String {
        let part = |name: &str, a: &PairAgreement| match a.share() {
            Some(s) => format!("{:.1}% of {} {name} boundary pairs", 100.0 * s, a.pairs),
            None => format!("no {name} boundary"),
        };
        format!(
            "within {} cells of the {} period-doubling curves: {}; {}",
            WITHIN_CELLS,
            self.pd_curves,
            part("P1|P2", &self.p1_p2),
            part("P2|P4", &self.p2_p4)
        )
    }
}

/// The agreement of `curves` with the row-major `labels` of the map framed by `frame`.
pub fn map_agreement(frame: &Frame, labels: &[i8], curves: &[TracedCurve]) -> Agreement {
    let (rows, cols) = frame.shape();
    let grid = Grid {
        rows,
        cols,
        x_range: (frame.f.min, frame.f.max),
        y_range: (frame.im.min, frame.im.max),
    };
    let pd: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .filter(|c| c.kind == BifurcationKind::PeriodDoubling)
        .map(|c| c.points.clone())
        .collect();
    Agreement {
        p1_p2: agreement(&grid, labels, [1, 2], &pd, WITHIN_CELLS),
        p2_p4: agreement(&grid, labels, [2, 4], &pd, WITHIN_CELLS),
        pd_curves: pd.len(),
    }
}

/// What drawing curves over a map made.
#[derive(Clone, Debug, PartialEq)]
pub struct MapOverlay {
    /// The figures written.
    pub figures: Vec<&'static str>,
    /// Curves drawn.
    pub curves: usize,
    /// The agreement with the map's boundaries.
    pub agreement: Agreement,
}

impl MapOverlay {
    /// The sidecar's record of the overlay.
    pub fn to_json(&self, curves_file: &Path) -> Value {
        json!({
            "curves_file": curves_file.display().to_string(),
            "curves": self.curves,
            "figures": self.figures,
            "style": "white lines with a black edge: fold solid, period doubling dashed, Neimark-Sacker dotted",
            "agreement": self.agreement.to_json(),
        })
    }
}

/// Draws `curves` over the figures of the map in `map_dir` and writes them into `out` (which may
/// be `map_dir` itself: its figures are then redrawn with the curves).
pub fn draw(map_dir: &Path, curves: &[TracedCurve], out: &Path) -> Result<MapOverlay> {
    let map = load_map(map_dir)?;
    let frame = Frame::of(&map.spec);
    let shape = [map.spec.im.n, map.spec.f.n];
    let overlay = overlay_of(curves);
    let ov = Some(&overlay);
    let meta: Value = serde_json::from_str(&std::fs::read_to_string(map_dir.join("meta.json"))?)?;
    let ensemble = &meta["results"]["ensemble"];
    let mut figures_written = vec!["figure.png"];
    let labels = if ensemble.is_object() {
        let members = ensemble["members"].as_u64().unwrap_or(1) as usize;
        let min_confidence = ensemble["min_confidence"].as_f64().unwrap_or(0.0);
        let modes = read_grid::<i8>(&map_dir.join("label_mode.npy"), shape)?;
        let confidences = read_grid::<f64>(&map_dir.join("confidence.npy"), shape)?;
        figures::periodicity(
            &out.join("figure.png"),
            &frame,
            &modes,
            Some(Uncertain {
                members,
                min_confidence,
                confidences: &confidences,
            }),
            ov,
        )?;
        figures::confidence(
            &out.join("confidence.png"),
            &frame,
            &confidences,
            members,
            ov,
        )?;
        figures_written.push("confidence.png");
        modes
    } else {
        figures::periodicity(&out.join("figure.png"), &frame, &map.layers.label, None, ov)?;
        map.layers.label
    };
    if let Some(l) = &map.layers.lyapunov {
        figures::lyapunov(&out.join("lyapunov.png"), &frame, l, ov)?;
        figures_written.push("lyapunov.png");
    }
    let floquet = map_dir.join("floquet_max.npy");
    if floquet.exists() {
        figures::floquet(
            &out.join("floquet.png"),
            &frame,
            &read_grid::<f64>(&floquet, shape)?,
            ov,
        )?;
        figures_written.push("floquet.png");
    }
    Ok(MapOverlay {
        figures: figures_written,
        curves: curves.len(),
        agreement: map_agreement(&frame, &labels, curves),
    })
}

/// `map --overlay`: draws `curves` (read from `curves_file`) over the map in `dir` in place and
/// records the overlay in its `meta.json`.
pub fn draw_in_place(dir: &Path, curves_file: &Path, curves: &[TracedCurve]) -> Result<MapOverlay> {
    let report = draw(dir, curves, dir)?;
    let path = dir.join("meta.json");
    let mut meta: Value = serde_json::from_str(&std::fs::read_to_string(&path)?)?;
    meta["overlay"] = report.to_json(curves_file);
    let text = serde_json::to_string_pretty(&meta)? + "\n";
    crate::io::atomic::write_atomic(&path, text.as_bytes())?;
    Ok(report)
}

/// What `magpend overlay` draws (the settings of its folder, too).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OverlaySpec {
    /// The map directory (written by `magpend map` or `magpend merge`).
    pub map: PathBuf,
    /// The curves (curves.json of `magpend curves`), in the map's (f, I_m) plane.
    pub curves: PathBuf,
}

/// `magpend overlay`: reads the curves of `spec.curves`, claims `dest.dir` for `overlay` (which
/// must not be the map directory) and draws the curves over the map's figures there, with
/// `overlay.json`.
///
/// No plan, no engine and no cost: nothing is integrated, figures are redrawn from the map's
/// arrays.
pub fn run(
    spec: &OverlaySpec,
    dest: &Dest<'_>,
    _observer: &dyn Observer,
) -> Result<MapOverlay, ProductError> {
    if dest.dir == spec.map {
        return Err(ProductError::invalid(format!(
            "--out {} is the map directory: expected another folder (or draw the curves while mapping with `map --overlay`)",
            dest.dir.display()
        )));
    }
    let curves = read_curves(&spec.curves).map_err(driver::invalid_input)?;
    let out = driver::claim(dest, "overlay", &driver::settings_of(spec))?;
    let map = load_map(&spec.map)?;
    let report = draw(&spec.map, &curves, dest.dir)?;
    crate::io::sidecar::write(
        &dest.dir.join("overlay.json"),
        &map.spec.params,
        json!({
            "command": "overlay",
            "settings": {
                "map_dir": spec.map.display().to_string(),
                "map": map.spec.settings(),
                "within_cells": WITHIN_CELLS,
            },
            "overlay": report.to_json(&spec.curves),
        }),
    )?;
    out.finish()?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(kind: BifurcationKind, period: usize) -> TracedCurve {
        TracedCurve {
            kind,
            period,
            points: vec![(1.0, 0.0), (2.0, 1.0)],
        }
    }

    #[test]
    fn one_legend_entry_per_kind_with_its_periods() {
        let ov = overlay_of(&[
            curve(BifurcationKind::PeriodDoubling, 2),
            curve(BifurcationKind::Fold, 1),
            curve(BifurcationKind::PeriodDoubling, 1),
            curve(BifurcationKind::PeriodDoubling, 1),
        ]);
        assert_eq!(
            ov.legend,
            vec![
                (Dash::Solid, "LP of P1".to_string()),
                (Dash::Dashed, "PD of P1, P2".to_string()),
            ]
        );
        assert_eq!(ov.curves.len(), 4);
    }

    #[test]
    fn a_curve_without_points_is_refused_by_name() {
        let c = json!({"kind": "fold", "period": 1});
        assert!(curve_of(&c).unwrap_err().to_string().contains("points"));
        let c = json!({"kind": "saddle", "period": 1, "points": []});
        assert!(curve_of(&c).unwrap_err().to_string().contains("\"saddle\""));
        let c = json!({"kind": "period-doubling", "period": 0, "points": []});
        assert!(curve_of(&c).unwrap_err().to_string().contains("period 0"));
    }
}
