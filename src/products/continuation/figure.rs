//! `branch.png` of `continue`: Poincaré θ (top) and θm (bottom) of the branches along the
//! parameter, stable solid and unstable dashed, the bifurcation points marked, and a sweep drawn
//! on top.

use super::super::orbit::period_color;
use super::super::sweep::SweepDir;
use crate::io;
use crate::orbit::{BifurcationKind, Branch};
use crate::render::plot::{encode_png, render_rgb, Mark, XyFigure};
use anyhow::{bail, Result};
use plotters::style::RGBColor;
use std::path::Path;

/// The marker colour of a bifurcation kind.
pub fn kind_color(k: BifurcationKind) -> RGBColor {
    match k {
        BifurcationKind::Fold => RGBColor(0, 0, 0),
        BifurcationKind::PeriodDoubling => RGBColor(255, 140, 0),
        BifurcationKind::BranchPoint => RGBColor(140, 60, 200),
        BifurcationKind::NeimarkSacker => RGBColor(120, 70, 20),
    }
}

/// Draws Poincaré θ (top) and θm (bottom) of `branches` vs the parameter, stable solid and
/// unstable dashed, bifurcations marked, with an optional sweep drawn on top; writes `path`.
pub fn write_branch_png(
    path: &Path,
    title: &str,
    branches: &[Branch],
    range: (f64, f64),
    sweep: Option<&SweepDir>,
) -> Result<()> {
    let Some(first) = branches.first() else {
        bail!("no branch to draw");
    };
    let axis = first.axis;
    let mut top = XyFigure::new(
        format!("Continued branches: {title}"),
        axis.label(),
        "Poincaré θ (rad)",
    );
    let mut bottom = XyFigure::new(format!("Amplitude: {title}"), axis.label(), "θm (rad)");
    let size = (1000, 560);
    top.size = size;
    bottom.size = size;
    top.x_range = Some(range);
    bottom.x_range = Some(range);
    let mut labelled: Vec<String> = Vec::new();
    let mut once = |key: String| -> Option<String> {
        (!labelled.contains(&key)).then(|| {
            labelled.push(key.clone());
            key
        })
    };
    for br in branches {
        let color = period_color(br.period);
        // Runs of equal stability, each drawn once per Poincaré point.
        let mut start = 0;
        while start < br.points.len() {
            let stable = br.points[start].floquet.stable;
            let mut end = start;
            while end + 1 < br.points.len() && br.points[end + 1].floquet.stable == stable {
                end += 1;
            }
            // Overlap one point so that runs join.
            let stop = (end + 1).min(br.points.len() - 1);
            let seg = &br.points[start..=stop];
            let mark = if stable {
                Mark::Line(3)
            } else {
                Mark::Dashed(2)
            };
            let key = format!(
                "period {} {}",
                br.period,
                if stable { "stable" } else { "unstable" }
            );
            let label = once(key);
            for k in 0..br.period {
                let pts: Vec<(f64, f64)> =
                    seg.iter().map(|p| (p.parameter, p.points[k][0])).collect();
                top = top.with(
                    pts,
                    mark,
                    color,
                    if k == 0 { label.as_deref() } else { None },
                );
            }
            let amp: Vec<(f64, f64)> = seg.iter().map(|p| (p.parameter, p.theta_m)).collect();
            bottom = bottom.with(amp, mark, color, label.as_deref());
            start = end + 1;
        }
    }
    for br in branches {
        for b in &br.bifurcations {
            let key = b.kind.name().to_string();
            let label = once(key);
            let color = kind_color(b.kind);
            let pts: Vec<(f64, f64)> = b.points.iter().map(|x| (b.parameter, x[0])).collect();
            top = top.with(pts, Mark::Dots(6), color, label.as_deref());
            let thm = br
                .points
                .iter()
                .min_by(|x, y| (x.s - b.s).abs().total_cmp(&(y.s - b.s).abs()))
                .map_or(f64::NAN, |p| p.theta_m);
            bottom = bottom.with(
                vec![(b.parameter, thm)],
                Mark::Dots(6),
                color,
                label.as_deref(),
            );
        }
    }
    if let Some(sw) = sweep {
        for (name, color, r) in [
            ("up", RGBColor(70, 70, 70), 2),
            ("down", RGBColor(160, 160, 160), 2),
            ("independent", RGBColor(70, 70, 70), 2),
        ] {
            let pts: Vec<(f64, f64)> = sw
                .points
                .iter()
                .filter(|p| p.0 == name)
                .map(|p| (p.1, p.2))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let label = format!("sweep {name}");
            top = top.with(pts, Mark::Dots(r), color, Some(&label));
            if let Some(t) = sw.traces.iter().find(|t| t.name == name) {
                let amp: Vec<(f64, f64)> = t
                    .values
                    .iter()
                    .zip(&t.theta_m)
                    .map(|(&a, &b)| (a, b))
                    .collect();
                bottom = bottom.with(amp, Mark::Dots(r), color, Some(&label));
            }
        }
    }
    let mut rgb = render_rgb(&top)?;
    rgb.extend(render_rgb(&bottom)?);
    io::atomic::write_atomic(path, &encode_png(&rgb, (size.0, 2 * size.1))?)
}
