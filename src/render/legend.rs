//! Where an x–y figure's legend goes, and how its marks and tick labels are drawn: the legend box
//! takes the first place inside the plot (upper right first) that covers no drawn data, in one
//! column or, failing that, in two or three; it stays at the upper right when every layout covers
//! some; dashed series get dashed legend marks; ticks never read "-0.0".

use super::plot::{Mark, Series, FONT};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::element::{DashedPathElement, MultiLineText};
use plotters::prelude::*;
use plotters::style::TextStyle;

/// Font size of the legend's entries, pixels.
pub const LEGEND_FONT: i32 = 16;

/// plotters' defaults for the legend box: the width of the mark column and the inner margin.
const MARK_AREA: i32 = 30;
const MARGIN: i32 = 10;

/// The places tried for the legend, in order of preference.
const PLACES: [SeriesLabelPosition; 8] = [
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::LowerRight,
    SeriesLabelPosition::LowerLeft,
    SeriesLabelPosition::MiddleRight,
    SeriesLabelPosition::MiddleLeft,
    SeriesLabelPosition::UpperMiddle,
    SeriesLabelPosition::LowerMiddle,
];

/// An entry of the legend: its text, and how its series is drawn.
#[derive(Clone, Copy, Debug)]
pub struct Entry<'a> {
    /// The text.
    pub label: &'a str,
    /// The series' mark.
    pub mark: Mark,
    /// The series' colour.
    pub color: RGBColor,
}

/// How the legend is laid out: entries in `columns` columns (filled top to bottom, left to right)
/// in a box at `place` inside the plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Number of columns (1: plotters' own legend).
    pub columns: usize,
    /// Where the box goes.
    pub place: SeriesLabelPosition,
}

fn text_style() -> TextStyle<'static> {
    super::plot::ensure_font();
    (FONT, LEGEND_FONT).into_font().into()
}

/// The entries of each of `columns` columns, filled top to bottom, left to right.
fn split<T>(items: &[T], columns: usize) -> std::slice::Chunks<'_, T> {
    items.chunks(items.len().div_ceil(columns.max(1)).max(1))
}

/// The text block of one column, as plotters lays it out (line height 1.25 × the font size).
fn column_text<'a>(
    labels: impl Iterator<Item = &'a str>,
) -> MultiLineText<'static, (i32, i32), &'a str> {
    let mut text = MultiLineText::new((0, 0), text_style());
    for l in labels {
        text.push_line(l);
    }
    text
}

/// The legend box's size in pixels for these entries in `columns` columns (one column: exactly as
/// plotters lays it out).
fn box_size(labels: &[&str], columns: usize) -> Option<(i32, i32)> {
    let (mut w, mut h) = (0, 0);
    for col in split(labels, columns) {
        let (cw, ch) = column_text(col.iter().copied()).estimate_dimension().ok()?;
        w += cw + MARK_AREA + MARGIN;
        h = h.max(ch);
    }
    Some((w + MARGIN, h + 2 * MARGIN))
}

/// The top-left corner of a legend box of `size` at `place` inside an area of `area` pixels
/// (plotters' own layout: 5 pixels from the edges).
fn corner(place: &SeriesLabelPosition, (w, h): (i32, i32), (aw, ah): (i32, i32)) -> (i32, i32) {
    use SeriesLabelPosition::*;
    let x = match place {
        UpperLeft | MiddleLeft | LowerLeft => 5,
        UpperMiddle | MiddleMiddle | LowerMiddle => (aw - w) / 2,
        UpperRight | MiddleRight | LowerRight => aw - w - 5,
        Coordinate(x, _) => *x,
    };
    let y = match place {
        UpperLeft | UpperMiddle | UpperRight => 5,
        MiddleLeft | MiddleMiddle | MiddleRight => (ah - h) / 2,
        LowerLeft | LowerMiddle | LowerRight => ah - h - 5,
        Coordinate(_, y) => *y,
    };
    (x, y)
}

/// The pixels (relative to the plot area) that the series cover: every point of a dotted series
/// (with its radius) and points every 2 pixels along the lines.
pub fn covered(
    series: &[Series],
    to_px: impl Fn((f64, f64)) -> (i32, i32),
) -> Vec<(i32, i32, i32)> {
    let mut out = vec![];
    for s in series {
        let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
        match s.mark {
            Mark::Dots(r) => out.extend(s.points.iter().filter(|p| finite(p)).map(|&p| {
                let (x, y) = to_px(p);
                (x, y, r as i32)
            })),
            Mark::Line(w) | Mark::Dashed(w) => {
                let half = (w as i32 + 1) / 2;
                for pair in s.points.windows(2) {
                    if !(finite(&pair[0]) && finite(&pair[1])) {
                        continue;
                    }
                    let (a, b) = (to_px(pair[0]), to_px(pair[1]));
                    let len = ((b.0 - a.0) as f64).hypot((b.1 - a.1) as f64);
                    let n = (len / 2.0).ceil().clamp(1.0, 4096.0) as i32;
                    for k in 0..=n {
                        let t = k as f64 / n as f64;
                        let x = a.0 as f64 + t * (b.0 - a.0) as f64;
                        let y = a.1 as f64 + t * (b.1 - a.1) as f64;
                        out.push((x.round() as i32, y.round() as i32, half));
                    }
                }
            }
        }
    }
    out
}

/// The layout of the legend for `labels` in a plot area of `area` pixels whose data cover `marks`
/// (points with a radius, relative to the area): one column at the first of `PLACES` whose box
/// covers no mark; else two, then three columns (a wider, shorter box) at the first free place;
/// else one column at the upper right (where data lie everywhere, such as a phase portrait's loop
/// through all four corners, moving the box only trades what it hides).
pub fn layout(labels: &[&str], area: (u32, u32), marks: &[(i32, i32, i32)]) -> Layout {
    let area = (area.0 as i32, area.1 as i32);
    let free = |size: (i32, i32), place: &SeriesLabelPosition| {
        let (x0, y0) = corner(place, size, area);
        let (x1, y1) = (x0 + size.0, y0 + size.1);
        x0 >= 0
            && y0 >= 0
            && x1 <= area.0
            && y1 <= area.1
            && !marks
                .iter()
                .any(|&(x, y, r)| x + r >= x0 && x - r <= x1 && y + r >= y0 && y - r <= y1)
    };
    for columns in 1..=3.min(labels.len()) {
        let Some(size) = box_size(labels, columns) else {
            break;
        };
        if let Some(place) = PLACES.into_iter().find(|p| free(size, p)) {
            return Layout { columns, place };
        }
    }
    Layout {
        columns: 1,
        place: SeriesLabelPosition::UpperRight,
    }
}

/// Draws a legend of several columns on the plot area `area` (pixel coordinates), as plotters draws
/// its own: a white box with a black border, each entry's mark left of its text.
pub fn draw_columns<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[Entry<'_>],
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font_error = |_| DrawingAreaErrorKind::LayoutError;
    let labels: Vec<&str> = entries.iter().map(|e| e.label).collect();
    let Some(size) = box_size(&labels, layout.columns) else {
        return Ok(());
    };
    let (aw, ah) = area.dim_in_pixel();
    let (x0, y0) = corner(&layout.place, size, (aw as i32, ah as i32));
    let rect = [(x0, y0), (x0 + size.0, y0 + size.1)];
    area.draw(&Rectangle::new(rect, WHITE.mix(0.85).filled()))?;
    area.draw(&Rectangle::new(rect, BLACK))?;
    let mut x = x0 + MARGIN;
    for col in split(entries, layout.columns) {
        let mut text = column_text(col.iter().map(|e| e.label));
        let (cw, _) = text.estimate_dimension().map_err(font_error)?;
        text.relocate((x + MARK_AREA, y0 + MARGIN));
        area.draw(&text)?;
        for (((_, ya), (_, yb)), e) in text
            .compute_line_layout()
            .map_err(font_error)?
            .into_iter()
            .zip(col)
        {
            area.draw(&mark(e.mark, e.color, (x, (ya + yb) / 2)))?;
        }
        x += cw + MARK_AREA + MARGIN;
    }
    Ok(())
}

/// The legend mark of a series: a dot, a line, or a dashed line like the series'.
pub fn mark<'a, DB: DrawingBackend>(
    mark: Mark,
    color: RGBColor,
    (x, y): (i32, i32),
) -> DynElement<'a, DB, (i32, i32)> {
    match mark {
        Mark::Dots(_) => Circle::new((x + 10, y), 4, color.filled()).into_dyn(),
        Mark::Line(_) => {
            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)).into_dyn()
        }
        Mark::Dashed(_) => {
            DashedPathElement::new(vec![(x, y), (x + 20, y)], 8, 4, color.stroke_width(3))
                .into_dyn()
        }
    }
}

/// A tick label as plotters writes it, but never "-0.0" (a key point a rounding below zero).
pub fn tick(v: &f64) -> String {
    let s = RangedCoordf64::format(v);
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_at_minus_zero_reads_zero_and_others_are_unchanged() {
        assert_eq!(tick(&-0.0), "0.0");
        assert_eq!(tick(&-1e-17), RangedCoordf64::format(&1e-17));
        assert_eq!(tick(&-0.5), "-0.5");
        assert_eq!(tick(&0.25), RangedCoordf64::format(&0.25));
    }

    #[test]
    fn the_legend_leaves_the_upper_right_when_data_lie_there() {
        let area = (800, 500);
        let labels = ["period 1 stable", "period 2 stable"];
        let at = |marks: &[(i32, i32, i32)]| layout(&labels, area, marks);
        let one = |place| Layout { columns: 1, place };
        assert_eq!(at(&[]), one(SeriesLabelPosition::UpperRight));
        assert_eq!(
            at(&[(700, 20, 2), (790, 495, 2)]),
            one(SeriesLabelPosition::UpperLeft)
        );
        // Data in every corner but the lower left.
        let busy = [(20, 20, 2), (780, 20, 2), (780, 480, 2)];
        assert_eq!(at(&busy), one(SeriesLabelPosition::LowerLeft));
        // Data everywhere: the upper right, as without data.
        let full: Vec<(i32, i32, i32)> = (0..80)
            .flat_map(|i| (0..50).map(move |j| (10 * i, 10 * j, 1)))
            .collect();
        assert_eq!(at(&full), one(SeriesLabelPosition::UpperRight));
    }

    #[test]
    fn a_tall_legend_that_fits_nowhere_goes_into_columns() {
        let labels: Vec<String> = (1..=10).map(|i| format!("entry number {i}")).collect();
        let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
        let (_, h1) = box_size(&labels, 1).unwrap();
        let (w2, h2) = box_size(&labels, 2).unwrap();
        assert!(h2 < h1);
        // A plot area shorter than one column but wide enough for two.
        let area = (2 * w2 as u32, (h2 + 20) as u32);
        let l = layout(&labels, area, &[]);
        assert_eq!(l.columns, 2);
        assert_eq!(l.place, SeriesLabelPosition::UpperRight);
        // Data along the top right: the two columns go to the upper left.
        let l = layout(&labels, area, &[(2 * w2 - 10, 10, 2)]);
        assert_eq!((l.columns, l.place), (2, SeriesLabelPosition::UpperLeft));
    }
}
