//! A map's annotated figures (figure.png, the continuous maps, floquet.png), drawn the same way
//! when the map is written and when curves are drawn over an existing map
//! ([`crate::products::overlay`]).

use super::MapSpec;
use crate::job::AxisSpec;
use crate::model::{CurrentKind, TorqueModel};
use crate::render::map_image::{write_layers, ColorGrid, Key, Layers, MapFigure};
use crate::render::overlay::Overlay;
use crate::render::palette::{label_color, label_legend, viridis};
use anyhow::{Context, Result};
use serde::Deserialize;
use serde_json::Value;
use std::path::Path;

/// What a map's figures show besides their values: physics for the title and the two axes.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Frame {
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The f axis, Hz (columns).
    #[serde(rename = "f_Hz")]
    pub f: AxisSpec,
    /// The I_m axis, A (rows, row 0 lowest).
    #[serde(rename = "im_A")]
    pub im: AxisSpec,
}

impl Frame {
    /// The frame of the map of `spec`.
    pub fn of(spec: &MapSpec) -> Self {
        Frame {
            model: spec.model,
            current: spec.current,
            duty: spec.duty,
            f: spec.f,
            im: spec.im,
        }
    }

    /// The frame recorded in a map's `meta.json` settings.
    pub fn from_settings(settings: &Value) -> Result<Self> {
        Frame::deserialize(settings)
            .context("meta.json settings lack the map's model, current, duty, f_Hz or im_A")
    }

    /// (rows, cols) = (n_Im, n_f).
    pub fn shape(&self) -> (usize, usize) {
        (self.im.n, self.f.n)
    }

    /// "model charges, sine current" (with the duty of a square current).
    pub fn title(&self) -> String {
        format!(
            "model {}, {} current{}",
            self.model.name(),
            self.current.name(),
            if self.current == CurrentKind::Square {
                format!(" (duty {})", self.duty)
            } else {
                String::new()
            }
        )
    }

    /// The periodicity figure's frame: axes, title and the label legend.
    pub fn base(&self) -> MapFigure {
        MapFigure {
            title: format!("Periodicity: {}", self.title()),
            x_label: "f (Hz)".into(),
            y_label: "I_m (A)".into(),
            x_range: (self.f.min, self.f.max),
            y_range: (self.im.min, self.im.max),
            key: Key::Legend(
                label_legend()
                    .into_iter()
                    .map(|(c, s)| (c, s.to_string()))
                    .collect(),
            ),
        }
    }
}

/// How an ensemble map's figure.png marks its uncertain cells.
#[derive(Clone, Copy, Debug)]
pub struct Uncertain<'a> {
    /// Members per cell.
    pub members: usize,
    /// Cells below this confidence are hatched.
    pub min_confidence: f64,
    /// Each cell's confidence.
    pub confidences: &'a [f64],
}

/// figure.png: the labels in the paper's palette (an ensemble map: the most frequent label, its
/// uncertain cells hatched), with the overlay's curves on top.
pub fn periodicity(
    path: &Path,
    frame: &Frame,
    labels: &[i8],
    uncertain: Option<Uncertain<'_>>,
    overlay: Option<&Overlay>,
) -> Result<()> {
    let (rows, cols) = frame.shape();
    let grid = ColorGrid::from_values(rows, cols, labels, label_color);
    let mut fig = frame.base();
    let marked: Option<Vec<bool>> = uncertain.map(|u| {
        fig.title = format!(
            "Most frequent label of {} runs: {}",
            u.members,
            frame.title()
        );
        if let Key::Legend(entries) = &mut fig.key {
            entries.push((
                [255, 255, 255],
                format!("confidence < {}", u.min_confidence),
            ));
        }
        u.confidences
            .iter()
            .map(|&c| c < u.min_confidence)
            .collect()
    });
    write_layers(
        path,
        &fig,
        &grid,
        Layers {
            marked: marked.as_deref(),
            overlay,
        },
    )
}

/// A continuous map figure: `values` on viridis over `(lo, hi)` with a colour bar labelled `unit`,
/// titled "`what`: model …".
pub fn continuous(
    path: &Path,
    frame: &Frame,
    values: &[f64],
    (lo, hi): (f64, f64),
    (what, unit): (&str, &str),
    overlay: Option<&Overlay>,
) -> Result<()> {
    let (rows, cols) = frame.shape();
    let grid = ColorGrid::from_values(rows, cols, values, |v| viridis((v - lo) / (hi - lo)));
    let fig = MapFigure {
        title: format!("{what}: {}", frame.title()),
        key: Key::ColorBar {
            min: lo,
            max: hi,
            label: unit.to_string(),
        },
        ..frame.base()
    };
    write_over(path, &fig, &grid, overlay)
}

/// Writes a figure without marked cells, with `overlay`'s curves on top.
fn write_over(
    path: &Path,
    fig: &MapFigure,
    grid: &ColorGrid,
    overlay: Option<&Overlay>,
) -> Result<()> {
    write_layers(
        path,
        fig,
        grid,
        Layers {
            marked: None,
            overlay,
        },
    )
}

/// The colour range of a continuous figure: the finite values' extent (one unit wide when they
/// are all equal, 0..1 when there are none).
pub fn finite_range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if lo.is_finite() {
        (lo, if hi > lo { hi } else { lo + 1.0 })
    } else {
        (0.0, 1.0)
    }
}

/// lyapunov.png: the largest Lyapunov exponent of every cell.
pub fn lyapunov(
    path: &Path,
    frame: &Frame,
    values: &[f64],
    overlay: Option<&Overlay>,
) -> Result<()> {
    continuous(
        path,
        frame,
        values,
        finite_range(values),
        ("Largest Lyapunov exponent", "λ (1/s)"),
        overlay,
    )
}

/// confidence.png: the share of an ensemble's `members` runs with the most frequent label.
pub fn confidence(
    path: &Path,
    frame: &Frame,
    confidences: &[f64],
    members: usize,
    overlay: Option<&Overlay>,
) -> Result<()> {
    continuous(
        path,
        frame,
        confidences,
        (0.0, 1.0),
        (
            &format!("Confidence (share of {members} runs with the mode)"),
            "confidence",
        ),
        overlay,
    )
}

/// floquet.png: |μ|max on viridis from its smallest value to max(1, largest); white where NaN.
pub fn floquet(
    path: &Path,
    frame: &Frame,
    max_abs: &[f64],
    overlay: Option<&Overlay>,
) -> Result<()> {
    let finite = max_abs.iter().copied().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    let hi = finite.fold(1.0f64, f64::max);
    let lo = if lo.is_finite() && lo < hi { lo } else { 0.0 };
    let (rows, cols) = frame.shape();
    let grid = ColorGrid::from_values(rows, cols, max_abs, |v| viridis((v - lo) / (hi - lo)));
    let fig = MapFigure {
        title: format!(
            "Largest Floquet multiplier |μ|max: model {}, {} current (white: not periodic or Newton failed)",
            frame.model.name(),
            frame.current.name()
        ),
        key: Key::ColorBar {
            min: lo,
            max: hi,
            label: "|μ|max".into(),
        },
        ..frame.base()
    };
    write_over(path, &fig, &grid, overlay)
}
