//! Map images: the raw image (one pixel per cell) and the annotated figure (axes, ticks, units,
//! title, legend or colour bar), lowest row at the bottom like the paper's figures.

use super::overlay::{self, Canvas, Overlay};
use super::palette::{viridis, Rgb};
use super::plot::{encode_png, ensure_font, FONT};
use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;

/// A grid of colours, row 0 at the bottom (shape rows × cols).
#[derive(Clone, Debug)]
pub struct ColorGrid {
    /// Number of rows (y cells).
    pub rows: usize,
    /// Number of columns (x cells).
    pub cols: usize,
    /// Row-major colours, row 0 = lowest y.
    pub cells: Vec<Rgb>,
}

impl ColorGrid {
    /// Colours a row-major array of values.
    pub fn from_values<T: Copy>(
        rows: usize,
        cols: usize,
        values: &[T],
        color: impl Fn(T) -> Rgb,
    ) -> Self {
        ColorGrid {
            rows,
            cols,
            cells: values.iter().map(|&v| color(v)).collect(),
        }
    }

    /// Raw RGB pixels, one per cell, top row of the image = highest y.
    pub fn raw_rgb(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.rows * self.cols * 3);
        for r in (0..self.rows).rev() {
            for c in 0..self.cols {
                out.extend_from_slice(&self.cells[r * self.cols + c]);
            }
        }
        out
    }
}

/// Writes the raw image (one pixel per cell) as PNG.
pub fn write_raw(path: &Path, grid: &ColorGrid) -> Result<()> {
    let png = encode_png(&grid.raw_rgb(), (grid.cols as u32, grid.rows as u32))?;
    crate::io::atomic::write_atomic(path, &png)
}

/// What explains the colours beside the map.
#[derive(Clone, Debug)]
pub enum Key {
    /// Discrete entries: colour swatch and text.
    Legend(Vec<(Rgb, String)>),
    /// A colour bar of viridis from `min` to `max` with a label (unit included).
    ColorBar {
        /// Value at the bottom.
        min: f64,
        /// Value at the top.
        max: f64,
        /// Label of the bar.
        label: String,
    },
}

/// An annotated map figure.
#[derive(Clone, Debug)]
pub struct MapFigure {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// x extent of the grid (cell edges).
    pub x_range: (f64, f64),
    /// y extent of the grid (cell edges).
    pub y_range: (f64, f64),
    /// The legend or colour bar.
    pub key: Key,
}

const SIZE: (u32, u32) = (1100, 800);

/// Width of the key beside the plot, pixels.
const KEY_WIDTH: u32 = 230;

/// How a marked cell is drawn: its colour mixed with white and crossed by dark diagonal lines
/// (one pixel in [`HATCH_PERIOD`] along each anti-diagonal).
fn hatch_pixel(c: Rgb, xx: i32, yy: i32) -> Rgb {
    if (xx + yy).rem_euclid(HATCH_PERIOD) == 0 {
        [40, 40, 40]
    } else {
        c.map(|v| ((v as u16 + 2 * 255) / 3) as u8)
    }
}

/// Pixels between the hatch lines of marked cells.
const HATCH_PERIOD: i32 = 6;

/// What is drawn over a map's cells.
#[derive(Clone, Copy, Debug, Default)]
pub struct Layers<'a> {
    /// Cells to hatch and dim (a map's uncertain cells); the last legend entry's swatch is
    /// hatched the same way (its key).
    pub marked: Option<&'a [bool]>,
    /// Curves drawn over the cells, with their legend entries below the key.
    pub overlay: Option<&'a Overlay>,
}

/// Renders the figure to PNG bytes.
pub fn render(fig: &MapFigure, grid: &ColorGrid) -> Result<Vec<u8>> {
    render_layers(fig, grid, Layers::default())
}

/// Renders the figure with the cells where `marked` is true hatched and dimmed (a map's uncertain
/// cells); the last legend entry's swatch is hatched the same way (its key).
pub fn render_marked(
    fig: &MapFigure,
    grid: &ColorGrid,
    marked: Option<&[bool]>,
) -> Result<Vec<u8>> {
    render_layers(
        fig,
        grid,
        Layers {
            marked,
            overlay: None,
        },
    )
}

/// Renders the figure with its [`Layers`] to PNG bytes.
pub fn render_layers(fig: &MapFigure, grid: &ColorGrid, layers: Layers<'_>) -> Result<Vec<u8>> {
    let marked = layers.marked;
    super::plot::check_range("x", fig.x_range)?;
    super::plot::check_range("y", fig.y_range)?;
    ensure_font();
    let (w, h) = SIZE;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let err = |e: String| anyhow!("drawing failed: {e}");
    let legend = layers.overlay.map(overlay_legend);
    // Below a colour bar, an overlay legend taller than the room left lifts the bar's bottom.
    let lift = match (&legend, &fig.key) {
        (Some(l), Key::ColorBar { .. }) => (l.height - (h as i32 - 8 - BAR_LEGEND_TOP)).max(0),
        _ => 0,
    };
    let bar_bottom = BAR_BOTTOM - lift;
    let (px, py) = {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let (main, side) = root.split_horizontally(w - KEY_WIDTH);
        let mut chart = ChartBuilder::on(&main)
            .caption(&fig.title, (FONT, 22))
            .margin(14)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(fig.x_range.0..fig.x_range.1, fig.y_range.0..fig.y_range.1)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&fig.x_label)
            .y_desc(&fig.y_label)
            .x_label_formatter(&super::legend::tick)
            .y_label_formatter(&super::legend::tick)
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 19))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        draw_key(&side, &fig.key, bar_bottom).map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
        chart.plotting_area().get_pixel_range()
    };
    // Blit the grid into the plotting area (nearest cell per pixel, row 0 at the bottom).
    let (x0, x1, y0, y1) = (
        px.start.max(0),
        px.end.min(w as i32),
        py.start.max(0),
        py.end.min(h as i32),
    );
    let (pw, ph) = ((x1 - x0).max(1) as usize, (y1 - y0).max(1) as usize);
    for yy in y0..y1 {
        let from_top = (yy - y0) as usize;
        let row = grid.rows - 1 - (from_top * grid.rows / ph).min(grid.rows - 1);
        for xx in x0..x1 {
            let col = ((xx - x0) as usize * grid.cols / pw).min(grid.cols - 1);
            let cell = row * grid.cols + col;
            let mut c = grid.cells[cell];
            if marked.is_some_and(|m| m[cell]) {
                c = hatch_pixel(c, xx, yy);
            }
            let o = ((yy as u32 * w + xx as u32) * 3) as usize;
            buf[o..o + 3].copy_from_slice(&c);
        }
    }
    if let (Some(ov), Some(legend)) = (layers.overlay, &legend) {
        let top = match &fig.key {
            Key::Legend(entries) => 70 + 34 * entries.len() as i32 + 16,
            Key::ColorBar { .. } => BAR_LEGEND_TOP - lift,
        };
        draw_overlay(&mut buf, fig, (x0, x1, y0, y1), ov, legend, top)?;
    }
    if let (Some(_), Key::Legend(entries)) = (marked, &fig.key) {
        // The swatch of the last entry (drawn by `draw_key` at x 10..34, y 70 + 34 i ..+22).
        let y = 70 + 34 * (entries.len() as i32 - 1);
        let x = (w - KEY_WIDTH) as i32;
        let c = entries.last().map_or([255; 3], |e| e.0);
        for yy in y + 1..y + 22 {
            for xx in x + 11..x + 34 {
                let o = ((yy as u32 * w + xx as u32) * 3) as usize;
                buf[o..o + 3].copy_from_slice(&hatch_pixel(c, xx, yy));
            }
        }
    }
    encode_png(&buf, SIZE)
}

/// Top and bottom of a colour bar in the key column, and where an overlay legend below it starts.
const BAR_TOP: i32 = 70;
const BAR_BOTTOM: i32 = 650;
const BAR_LEGEND_TOP: i32 = 680;

/// Font size of the overlay legend, the left edge of its text in the key column, and the height of
/// an entry's first line and of each further line.
const OVERLAY_FONT: i32 = 16;
const OVERLAY_TEXT_X: i32 = 46;
const ENTRY_HEIGHT: i32 = 30;
const LINE_HEIGHT: i32 = 20;

/// An overlay legend laid out for the key column: each entry's text broken into lines that fit.
struct OverlayLegend {
    lines: Vec<Vec<String>>,
    height: i32,
}

/// Breaks each overlay legend entry into lines no wider than the key column leaves beside the
/// swatch (at spaces: "PD of P1, P2, ..." goes on over several lines instead of off the edge).
fn overlay_legend(ov: &Overlay) -> OverlayLegend {
    ensure_font();
    let font = (FONT, OVERLAY_FONT).into_font();
    let room = KEY_WIDTH as i32 - OVERLAY_TEXT_X - 6;
    let width = |s: &str| font.box_size(s).map_or(0, |(w, _)| w as i32);
    let lines: Vec<Vec<String>> = ov
        .legend
        .iter()
        .map(|(_, label)| {
            let mut lines: Vec<String> = vec![];
            for word in label.split(' ') {
                match lines.last_mut() {
                    Some(line) if width(&format!("{line} {word}")) <= room => {
                        line.push(' ');
                        line.push_str(word);
                    }
                    _ => lines.push(word.to_string()),
                }
            }
            lines
        })
        .collect();
    let height = lines
        .iter()
        .map(|l| ENTRY_HEIGHT + LINE_HEIGHT * (l.len() as i32 - 1).max(0))
        .sum();
    OverlayLegend { lines, height }
}

/// Draws the overlay's curves clipped to the plotting area `clip`, and its `legend` in the key
/// column from `top` down.
fn draw_overlay(
    buf: &mut [u8],
    fig: &MapFigure,
    clip: (i32, i32, i32, i32),
    ov: &Overlay,
    legend: &OverlayLegend,
    top: i32,
) -> Result<()> {
    let (w, h) = SIZE;
    overlay::draw(
        &mut Canvas {
            buf,
            size: SIZE,
            clip,
        },
        ov,
        fig.x_range,
        fig.y_range,
    );
    let left = (w - KEY_WIDTH) as i32;
    let mut tops = vec![];
    let mut y = top;
    for lines in &legend.lines {
        tops.push(y);
        y += ENTRY_HEIGHT + LINE_HEIGHT * (lines.len() as i32 - 1).max(0);
    }
    let mut key = Canvas {
        buf,
        size: SIZE,
        clip: (left, w as i32, 0, h as i32),
    };
    for ((dash, _), y) in ov.legend.iter().zip(&tops) {
        overlay::swatch(&mut key, (left + 8, y + 11), 30, *dash);
    }
    let root = BitMapBackend::with_buffer(buf, SIZE).into_drawing_area();
    let text = (FONT, OVERLAY_FONT).into_font();
    let err = |e: String| anyhow!("drawing failed: {e}");
    for (lines, y) in legend.lines.iter().zip(&tops) {
        for (k, line) in lines.iter().enumerate() {
            root.draw(&Text::new(
                line.clone(),
                (left + OVERLAY_TEXT_X, y + 3 + LINE_HEIGHT * k as i32),
                text.clone(),
            ))
            .map_err(|e| err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Draws the key column: the legend entries, or a colour bar whose bottom is at `bar_bottom`.
fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    key: &Key,
    bar_bottom: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = (FONT, 17).into_font();
    match key {
        Key::Legend(entries) => {
            for (i, (c, label)) in entries.iter().enumerate() {
                let y = 70 + 34 * i as i32;
                let color = RGBColor(c[0], c[1], c[2]);
                area.draw(&Rectangle::new([(10, y), (34, y + 22)], color.filled()))?;
                area.draw(&Rectangle::new([(10, y), (34, y + 22)], BLACK))?;
                area.draw(&Text::new(label.clone(), (44, y + 3), text.clone()))?;
            }
        }
        Key::ColorBar { min, max, label } => {
            let (top, bottom) = (BAR_TOP, bar_bottom);
            for y in top..bottom {
                let t = (bottom - y) as f64 / (bottom - top) as f64;
                let c = viridis(t);
                area.draw(&PathElement::new(
                    vec![(20, y), (50, y)],
                    RGBColor(c[0], c[1], c[2]),
                ))?;
            }
            area.draw(&Rectangle::new([(20, top), (50, bottom)], BLACK))?;
            for i in 0..=5 {
                let t = i as f64 / 5.0;
                let y = bottom - ((bottom - top) as f64 * t) as i32;
                let v = min + t * (max - min);
                area.draw(&PathElement::new(vec![(50, y), (56, y)], BLACK))?;
                area.draw(&Text::new(
                    format_tick(v, min.abs().max(max.abs())),
                    (60, y - 8),
                    text.clone(),
                ))?;
            }
            area.draw(&Text::new(label.clone(), (10, top - 40), text))?;
        }
    }
    Ok(())
}

/// A colour-bar tick: in exponent form outside [1e-2, 1e4), else with four significant digits at
/// the bar's largest magnitude `scale` (three decimals below 10, none from 1000: a count of
/// periods reads "2970", not "2970.000").
fn format_tick(v: f64, scale: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.2e}")
    } else {
        let decimals = (3.0 - scale.log10().floor()).clamp(0.0, 3.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// Renders and writes the figure with marked cells hatched (see [`render_marked`]).
pub fn write_figure_marked(
    path: &Path,
    fig: &MapFigure,
    grid: &ColorGrid,
    marked: &[bool],
) -> Result<()> {
    crate::io::atomic::write_atomic(path, &render_marked(fig, grid, Some(marked))?)
}

/// Renders and writes the figure with its [`Layers`] atomically.
pub fn write_layers(
    path: &Path,
    fig: &MapFigure,
    grid: &ColorGrid,
    layers: Layers<'_>,
) -> Result<()> {
    crate::io::atomic::write_atomic(path, &render_layers(fig, grid, layers)?)
}

/// Renders and writes the figure atomically.
pub fn write_figure(path: &Path, fig: &MapFigure, grid: &ColorGrid) -> Result<()> {
    crate::io::atomic::write_atomic(path, &render(fig, grid)?)
}

#[cfg(test)]
mod tests {
    use super::format_tick;

    #[test]
    fn colour_bar_ticks_carry_the_decimals_their_step_needs() {
        // Counts of periods up to 2970: no decimals.
        assert_eq!(format_tick(2970.0, 2970.0), "2970");
        assert_eq!(format_tick(674.0, 2970.0), "674");
        // Up to 100 and 1000: two and one decimals.
        assert_eq!(format_tick(12.5, 40.0), "12.50");
        assert_eq!(format_tick(120.0, 140.0), "120.0");
        // Below 10 (exponents, confidences, angles): three, as always.
        assert_eq!(format_tick(6.05, 6.05), "6.050");
        assert_eq!(format_tick(0.0, 1.0), "0.000");
        assert_eq!(format_tick(-0.591, 6.05), "-0.591");
        assert_eq!(format_tick(2e-3, 0.1), "2.00e-3");
        assert_eq!(format_tick(2e4, 2e4), "2.00e4");
    }
}
