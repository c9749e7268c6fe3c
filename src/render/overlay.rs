//! Curves drawn over a map figure (e.g. bifurcation curves over a periodicity map): white lines
//! with a black edge, so they read over every colour of the paper's palette, one dash pattern per
//! kind of curve.

use super::palette::Rgb;

/// How a curve is dashed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    /// An unbroken line.
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
}

impl Dash {
    /// (on, off) lengths along the line, pixels; `None` for a solid line.
    fn pattern(self) -> Option<(f64, f64)> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some((13.0, 7.0)),
            Dash::Dotted => Some((3.0, 5.0)),
        }
    }

    /// Whether the point at arclength `s` pixels from the curve's start is drawn.
    fn on(self, s: f64) -> bool {
        self.pattern()
            .is_none_or(|(on, off)| s.rem_euclid(on + off) < on)
    }
}

/// One polyline in data coordinates (x, y) of the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayCurve {
    /// Its vertices in order.
    pub points: Vec<(f64, f64)>,
    /// Its dash pattern.
    pub dash: Dash,
}

/// Curves and their legend entries (one per dash pattern used).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    /// The curves.
    pub curves: Vec<OverlayCurve>,
    /// Legend entries: a dash pattern and what it means.
    pub legend: Vec<(Dash, String)>,
}

/// Radius of the black edge and of the white core of a line, pixels.
const EDGE_RADIUS: f64 = 2.3;
const CORE_RADIUS: f64 = 1.0;
const EDGE: Rgb = [0, 0, 0];
const CORE: Rgb = [255, 255, 255];

/// An RGB buffer of `size` pixels (row-major, 3 bytes per pixel) and the rectangle drawing may
/// touch, pixels `[x0, x1) × [y0, y1)`.
pub struct Canvas<'a> {
    /// The pixels.
    pub buf: &'a mut [u8],
    /// Width and height of the buffer.
    pub size: (u32, u32),
    /// The clip rectangle (x0, x1, y0, y1).
    pub clip: (i32, i32, i32, i32),
}

impl Canvas<'_> {
    fn disc(&mut self, (cx, cy): (f64, f64), r: f64, color: Rgb) {
        let (x0, x1, y0, y1) = self.clip;
        let ri = r.ceil() as i32;
        let (px, py) = (cx.round() as i32, cy.round() as i32);
        for yy in (py - ri).max(y0)..(py + ri + 1).min(y1) {
            for xx in (px - ri).max(x0)..(px + ri + 1).min(x1) {
                let (dx, dy) = (xx as f64 - cx, yy as f64 - cy);
                if dx * dx + dy * dy <= r * r {
                    let o = ((yy as u32 * self.size.0 + xx as u32) * 3) as usize;
                    self.buf[o..o + 3].copy_from_slice(&color);
                }
            }
        }
    }

    /// Stamps discs of radius `r` along the drawn (dash "on") parts of a pixel-space polyline.
    fn stroke(&mut self, pts: &[(f64, f64)], dash: Dash, r: f64, color: Rgb) {
        let mut s = 0.0;
        if pts.len() == 1 {
            self.disc(pts[0], r, color);
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let steps = (len / 0.5).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                if dash.on(s + t * len) {
                    self.disc((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)), r, color);
                }
            }
            s += len;
        }
    }

    /// Draws a pixel-space polyline: the black edge first, then the white core.
    pub fn line(&mut self, pts: &[(f64, f64)], dash: Dash) {
        self.stroke(pts, dash, EDGE_RADIUS, EDGE);
        self.stroke(pts, dash, CORE_RADIUS, CORE);
    }
}

/// Maps data coordinates to pixels: `x_range` onto `[x0, x1)`, `y_range` onto `[y1, y0)` (y up).
pub fn to_pixels(
    (x, y): (f64, f64),
    x_range: (f64, f64),
    y_range: (f64, f64),
    (x0, x1, y0, y1): (i32, i32, i32, i32),
) -> (f64, f64) {
    let u = (x - x_range.0) / (x_range.1 - x_range.0);
    let v = (y - y_range.0) / (y_range.1 - y_range.0);
    (
        x0 as f64 + u * (x1 - x0) as f64,
        y1 as f64 - v * (y1 - y0) as f64,
    )
}

/// Draws every curve of `overlay` onto `canvas`, whose clip rectangle shows `x_range` × `y_range`.
/// Vertices that are not finite break a curve into pieces.
pub fn draw(canvas: &mut Canvas<'_>, overlay: &Overlay, x_range: (f64, f64), y_range: (f64, f64)) {
    for c in &overlay.curves {
        for piece in c
            .points
            .split(|p| !(p.0.is_finite() && p.1.is_finite()))
            .filter(|p| !p.is_empty())
        {
            let px: Vec<(f64, f64)> = piece
                .iter()
                .map(|&p| to_pixels(p, x_range, y_range, canvas.clip))
                .collect();
            canvas.line(&px, c.dash);
        }
    }
}

/// Draws a legend swatch: a short horizontal line of `dash` from `(x, y)`, `len` pixels long.
pub fn swatch(canvas: &mut Canvas<'_>, (x, y): (i32, i32), len: i32, dash: Dash) {
    let pts = [(x as f64, y as f64), ((x + len) as f64, y as f64)];
    canvas.line(&pts, dash);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(w: u32, h: u32) -> Vec<u8> {
        vec![128; (w * h * 3) as usize]
    }

    #[test]
    fn dash_patterns_differ() {
        assert!((0..100).all(|s| Dash::Solid.on(s as f64)));
        let on = |d: Dash| (0..200).filter(|&s| d.on(s as f64)).count();
        assert!(on(Dash::Dashed) > on(Dash::Dotted));
        assert!(on(Dash::Dotted) > 0 && on(Dash::Dotted) < 200);
    }

    #[test]
    fn a_line_has_a_white_core_and_a_black_edge_and_stays_in_the_clip() {
        let (w, h) = (60u32, 40u32);
        let mut buf = blank(w, h);
        let mut c = Canvas {
            buf: &mut buf,
            size: (w, h),
            clip: (10, 50, 5, 35),
        };
        let overlay = Overlay {
            curves: vec![OverlayCurve {
                points: vec![(-1.0, 0.5), (2.0, 0.5)],
                dash: Dash::Solid,
            }],
            legend: vec![],
        };
        draw(&mut c, &overlay, (0.0, 1.0), (0.0, 1.0));
        let px = |x: u32, y: u32| {
            let o = ((y * w + x) * 3) as usize;
            [buf[o], buf[o + 1], buf[o + 2]]
        };
        // y = 0.5 maps to pixel row 20; its core is white, two rows off black.
        assert_eq!(px(30, 20), CORE);
        assert_eq!(px(30, 22), EDGE);
        assert_eq!(px(30, 10), [128; 3]);
        // Nothing outside the clip rectangle.
        assert_eq!(px(5, 20), [128; 3]);
        assert_eq!(px(55, 20), [128; 3]);
    }

    #[test]
    fn non_finite_vertices_break_a_curve() {
        let (w, h) = (40u32, 40u32);
        let mut buf = blank(w, h);
        let mut c = Canvas {
            buf: &mut buf,
            size: (w, h),
            clip: (0, 40, 0, 40),
        };
        let overlay = Overlay {
            curves: vec![OverlayCurve {
                points: vec![
                    (0.1, 0.5),
                    (0.3, 0.5),
                    (f64::NAN, 0.5),
                    (0.7, 0.5),
                    (0.9, 0.5),
                ],
                dash: Dash::Solid,
            }],
            legend: vec![],
        };
        draw(&mut c, &overlay, (0.0, 1.0), (0.0, 1.0));
        let o = ((20 * w + 20) * 3) as usize;
        assert_eq!(&buf[o..o + 3], &[128; 3], "the gap at x = 0.5 stays empty");
    }
}
