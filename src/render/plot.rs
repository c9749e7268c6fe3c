//! Annotated x–y figures (axes, ticks, units, legend) rendered headlessly to PNG with plotters.

use super::legend;
use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The font family registered from `assets/fonts` (DejaVu Sans) for all figure text.
pub const FONT: &str = "sans-serif";

static FONT_ONCE: Once = Once::new();

/// Registers the bundled font with plotters (idempotent).
pub fn ensure_font() {
    FONT_ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes)
            .map_err(|_| ())
            .expect("bundled DejaVu Sans is a valid font");
    });
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug)]
pub enum Mark {
    /// Connected line of the given width.
    Line(u32),
    /// Filled dots of the given radius.
    Dots(u32),
    /// Dashed line (drawn as short segments).
    Dashed(u32),
}

/// One data series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Points (x, y); non-finite points break lines and are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub mark: Mark,
    /// Colour.
    pub color: RGBColor,
    /// Legend entry, if any.
    pub label: Option<String>,
}

/// An x–y figure.
#[derive(Clone, Debug)]
pub struct XyFigure {
    /// Title above the plot.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl XyFigure {
    /// A figure with default size and fitted ranges.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        XyFigure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: vec![],
            x_range: None,
            y_range: None,
            size: (900, 650),
        }
    }

    /// Adds a series.
    pub fn with(
        mut self,
        points: Vec<(f64, f64)>,
        mark: Mark,
        color: RGBColor,
        label: Option<&str>,
    ) -> Self {
        self.series.push(Series {
            points,
            mark,
            color,
            label: label.map(str::to_string),
        });
        self
    }
}

/// A range covering the finite values, padded by 4% (or ±1 around a constant).
pub fn fit_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        return (
            lo - 1.0_f64.max(lo.abs() * 0.1),
            hi + 1.0_f64.max(hi.abs() * 0.1),
        );
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Refuses an axis range that the plotting cannot draw: a bound or the span not finite, or
/// empty (plotters would loop for ever laying out ticks on an infinite span).
pub fn check_range(axis: &str, (lo, hi): (f64, f64)) -> Result<()> {
    if lo.is_finite() && hi.is_finite() && (hi - lo).is_finite() && hi > lo {
        Ok(())
    } else {
        Err(anyhow!(
            "cannot draw the {axis} axis from {} to {}: expected finite bounds with a finite span",
            crate::io::text::num(lo),
            crate::io::text::num(hi)
        ))
    }
}

/// The x and y ranges a figure is drawn with.
fn ranges(fig: &XyFigure) -> ((f64, f64), (f64, f64)) {
    let x = fig
        .x_range
        .unwrap_or_else(|| fit_range(fig.series.iter().flat_map(|s| s.points.iter().map(|p| p.0))));
    let y = fig
        .y_range
        .unwrap_or_else(|| fit_range(fig.series.iter().flat_map(|s| s.points.iter().map(|p| p.1))));
    (x, y)
}

/// Renders the figure into an RGB pixel buffer.
pub fn render_rgb(fig: &XyFigure) -> Result<Vec<u8>> {
    let (x, y) = ranges(fig);
    check_range(&fig.x_label, x)?;
    check_range(&fig.y_label, y)?;
    ensure_font();
    let (w, h) = fig.size;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow!("drawing failed: {e}"))?;
        draw_on(&root, fig).map_err(|e| anyhow!("drawing failed: {e}"))?;
        root.present().map_err(|e| anyhow!("drawing failed: {e}"))?;
    }
    Ok(buf)
}

fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &XyFigure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x_range, y_range) = ranges(fig);
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FONT, 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&legend::tick)
        .y_label_formatter(&legend::tick)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 19))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let inside = |p: &(f64, f64)| {
        p.0.is_finite()
            && p.1.is_finite()
            && p.0 >= x_range.0
            && p.0 <= x_range.1
            && p.1 >= y_range.0
            && p.1 <= y_range.1
    };
    let mut entries: Vec<legend::Entry<'_>> = vec![];
    for s in &fig.series {
        let color = s.color;
        let anno = match s.mark {
            Mark::Line(width) | Mark::Dashed(width) => {
                let style = color.stroke_width(width);
                let mut last = None;
                for seg in split_finite(&s.points) {
                    let pieces = match s.mark {
                        Mark::Dashed(_) => dashes(&seg, x_range, y_range),
                        _ => vec![seg],
                    };
                    for piece in pieces {
                        last = Some(chart.draw_series(LineSeries::new(piece, style))?);
                    }
                }
                last
            }
            Mark::Dots(r) => Some(
                chart.draw_series(
                    s.points
                        .iter()
                        .filter(|p| inside(p))
                        .map(|&p| Circle::new(p, r, color.filled())),
                )?,
            ),
        };
        if let (Some(anno), Some(label)) = (anno, &s.label) {
            entries.push(legend::Entry {
                label,
                mark: s.mark,
                color,
            });
            let mark = s.mark;
            anno.label(label.as_str())
                .legend(move |p| legend::mark(mark, color, p));
        }
    }
    if !entries.is_empty() {
        let (px, py) = chart.plotting_area().get_pixel_range();
        let marks = legend::covered(&fig.series, |p| {
            let (x, y) = chart.backend_coord(&p);
            (x - px.start, y - py.start)
        });
        let labels: Vec<&str> = entries.iter().map(|e| e.label).collect();
        let layout = legend::layout(&labels, chart.plotting_area().dim_in_pixel(), &marks);
        if layout.columns == 1 {
            chart
                .configure_series_labels()
                .label_font((FONT, legend::LEGEND_FONT))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(layout.place)
                .draw()?;
        } else {
            legend::draw_columns(&chart.plotting_area().strip_coord_spec(), &entries, &layout)?;
        }
    }
    Ok(())
}

/// Splits a polyline at non-finite points.
fn split_finite(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![];
    let mut cur = vec![];
    for &p in points {
        if p.0.is_finite() && p.1.is_finite() {
            cur.push(p);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Cuts a polyline into dashes about 1/80 of the plot's diagonal long (in axis-normalised units).
fn dashes(points: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let (sx, sy) = (xr.1 - xr.0, yr.1 - yr.0);
    let len = 1.0 / 80.0;
    let mut out = vec![];
    let mut cur = vec![];
    let mut acc = 0.0;
    let mut on = true;
    for w in points.windows(2) {
        if on && cur.is_empty() {
            cur.push(w[0]);
        }
        acc += (((w[1].0 - w[0].0) / sx).powi(2) + ((w[1].1 - w[0].1) / sy).powi(2)).sqrt();
        if on {
            cur.push(w[1]);
        }
        if acc >= len {
            acc = 0.0;
            if on {
                out.push(std::mem::take(&mut cur));
            }
            on = !on;
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Encodes an RGB buffer as PNG bytes.
pub fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>> {
    let mut out = vec![];
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| anyhow!("PNG encoding failed: {e}"))?;
    Ok(out)
}

use image::ImageEncoder;

/// Renders and writes the figure atomically as PNG.
pub fn write_png(path: &Path, fig: &XyFigure) -> Result<()> {
    let rgb = render_rgb(fig)?;
    crate::io::atomic::write_atomic(path, &encode_png(&rgb, fig.size)?)
}
