//! Seeds of curves: the points of a `bifurcations.json`, and the boundaries of a map (adjacent
//! cells labelled p and 2p, or p and chaotic), located by continuing the p-cell's orbit in one
//! parameter towards its neighbour's centre; and whether a seed lies on a curve already traced.

use super::super::branch::{continue_orbit, Direction};
use super::super::error::OrbitError;
use super::super::settings::ContinuationSettings;
use super::super::shooting::shoot_least;
use super::super::strobe::{Parameter, Strobe};
use super::super::BifurcationKind;
use super::sources::{BifurcationsFile, MapCells};
use super::trace::{Curve, ParamBox, Seed};
use crate::integrate::StepsPerPeriod;
use crate::model::Current;

/// The seeds of a `bifurcations.json`: its points of the given kinds inside `bx` (those with a
/// note are skipped: they repeat a parent's period doubling), with `n` steps per period.
pub fn seeds_of_file(
    file: &BifurcationsFile,
    kinds: &[BifurcationKind],
    bx: &ParamBox,
    n: StepsPerPeriod,
) -> (Vec<Seed>, Vec<String>) {
    let mut seeds = Vec::new();
    let mut skipped = Vec::new();
    for e in &file.entries {
        let name = format!(
            "{} bifurcations[{}] ({} P{} at f = {} Hz, I_m = {} A)",
            file.path.display(),
            e.index,
            e.kind.short(),
            e.period,
            value(e.f),
            value(e.im)
        );
        if !kinds.contains(&e.kind) {
            continue;
        }
        if e.note.is_some() {
            skipped.push(format!(
                "{name}: a period-2p branch meeting its parent (the parent's own point is the seed)"
            ));
            continue;
        }
        if !bx.contains(e.f, e.im) {
            skipped.push(format!("{name}: outside the box"));
            continue;
        }
        let current = Current {
            kind: file.current,
            amplitude: e.im,
            duty: file.duty,
        };
        match Strobe::new(file.params.clone(), file.model, current, e.f, n) {
            Ok(map) => seeds.push(Seed {
                kind: e.kind,
                period: e.period,
                map,
                state: e.state,
                fixed: e.axis.other(),
                origin: name,
            }),
            Err(err) => skipped.push(format!("{name}: {err}")),
        }
    }
    (seeds, skipped)
}

/// A seed's value as its name gives it: in full where plain (`0.2835441185310009`), in short
/// exponent form where plain would run to hundreds of digits (`1e308`).
fn value(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) {
        v.to_string()
    } else {
        crate::io::text::num(v)
    }
}

/// Two adjacent map cells across a label boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellPair {
    /// (row, column) of the cell labelled p.
    pub a: (usize, usize),
    /// (row, column) of its neighbour, labelled 2p or chaotic.
    pub b: (usize, usize),
    /// The parameter the two differ in.
    pub axis: Parameter,
    /// Their labels.
    pub labels: [i8; 2],
}

/// Whether labels `p` and `q` are a boundary a curve of period p can explain (q = 2p or chaotic).
fn boundary(p: i8, q: i8) -> bool {
    p >= 1 && (q == 2 * p || q == 0)
}

/// The boundary pairs of a row-major (rows, cols) label grid (row 0 lowest I_m), row by row.
pub fn boundary_pairs(label: &[i8], rows: usize, cols: usize) -> Vec<CellPair> {
    let mut out = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let here = label[r * cols + c];
            let next = [
                (c + 1 < cols).then(|| ((r, c + 1), Parameter::F)),
                (r + 1 < rows).then(|| ((r + 1, c), Parameter::Im)),
            ];
            for ((r2, c2), axis) in next.into_iter().flatten() {
                let there = label[r2 * cols + c2];
                let pair = if boundary(here, there) {
                    Some(((r, c), (r2, c2), [here, there]))
                } else if boundary(there, here) {
                    Some(((r2, c2), (r, c), [there, here]))
                } else {
                    None
                };
                if let Some((a, b, labels)) = pair {
                    out.push(CellPair { a, b, axis, labels });
                }
            }
        }
    }
    out
}

/// The (f, I_m) centre of cell (row, col).
pub fn centre(cells: &MapCells, (r, c): (usize, usize)) -> (f64, f64) {
    (cells.f.centre(c), cells.im.centre(r))
}

/// The bifurcation between the cells of `pair`: the p-cell's orbit (Newton–shooting from its final
/// state, reduced to its least period) continued along the pair's axis towards the other centre;
/// the first point of a kind in `kinds` where it loses stability.
pub fn locate_pair(
    cells: &MapCells,
    pair: &CellPair,
    n: StepsPerPeriod,
    kinds: &[BifurcationKind],
    s: &ContinuationSettings,
) -> Result<Seed, OrbitError> {
    let (fa, ia) = centre(cells, pair.a);
    let (fb, ib) = centre(cells, pair.b);
    let current = Current {
        kind: cells.current,
        amplitude: ia,
        duty: cells.duty,
    };
    let map = Strobe::new(cells.params.clone(), cells.model, current, fa, n)?;
    let idx = pair.a.0 * cells.f.n + pair.a.1;
    let orbit = shoot_least(
        &map,
        cells.final_state[idx],
        pair.labels[0] as usize,
        &s.newton,
    )?;
    let (from, to) = match pair.axis {
        Parameter::F => (fa, fb),
        Parameter::Im => (ia, ib),
    };
    let direction = if to > from {
        Direction::Up
    } else {
        Direction::Down
    };
    let branch = continue_orbit(
        &orbit,
        pair.axis,
        (from.min(to), from.max(to)),
        direction,
        s,
    )?;
    let bif = branch
        .bifurcations
        .iter()
        .find(|b| b.note.is_none() && kinds.contains(&b.kind) && b.stable_before && !b.stable_after)
        .ok_or_else(|| {
            OrbitError::Invalid(format!(
                "no loss of stability of the period-{} orbit between the centres (a basin escape or a transient)",
                orbit.period
            ))
        })?;
    Ok(Seed {
        kind: bif.kind,
        period: bif.period,
        map: map.with(pair.axis, bif.parameter),
        state: bif.points[0],
        fixed: pair.axis.other(),
        origin: format!(
            "map cells (row {}, col {}) label {} | (row {}, col {}) label {}",
            pair.a.0, pair.a.1, pair.labels[0], pair.b.0, pair.b.1, pair.labels[1]
        ),
    })
}

/// Whether the segments p0–p1 and q0–q1 of the plane intersect.
fn segments_cross(p0: (f64, f64), p1: (f64, f64), q0: (f64, f64), q1: (f64, f64)) -> bool {
    let orient = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
        (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
    };
    let (d1, d2) = (orient(q0, q1, p0), orient(q0, q1, p1));
    let (d3, d4) = (orient(p0, p1, q0), orient(p0, p1, q1));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && (d1 != 0.0 || d2 != 0.0)
}

/// Whether `curve` crosses the segment between the centres of `pair`'s cells.
pub fn crosses_pair(curve: &Curve, cells: &MapCells, pair: &CellPair) -> bool {
    let (a, b) = (centre(cells, pair.a), centre(cells, pair.b));
    curve
        .points
        .windows(2)
        .any(|w| segments_cross(a, b, (w[0].f, w[0].im), (w[1].f, w[1].im)))
}

/// Largest distance of a seed from a curve's polyline (Hz and A, and rad and rad/s over 2πf for the
/// orbit) for it to lie on the curve.
pub const ON_CURVE_TOL: f64 = 2e-3;

/// Whether `seed` lies on `curve` (same kind and period, within [`ON_CURVE_TOL`] of a segment in
/// the plane with one of the orbit's points there): `Some(false)`, or `Some(true)` when it is on
/// the mirror image (θ, ω) → (−θ, −ω) of the curve's orbit (the same curve in the plane).
pub fn on_curve(curve: &Curve, seed: &Seed) -> Option<bool> {
    if curve.kind != seed.kind || curve.period != seed.period {
        return None;
    }
    let (f, im) = (seed.map.f, seed.map.current.amplitude);
    let w = 2.0 * std::f64::consts::PI * f;
    let near = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot((a[1] - b[1]) / w) < ON_CURVE_TOL;
    let pts = &curve.points;
    let segs: Vec<(usize, usize)> = if pts.len() == 1 {
        vec![(0, 0)]
    } else {
        (0..pts.len() - 1).map(|i| (i, i + 1)).collect()
    };
    for (i, j) in segs {
        let (p, q) = (&pts[i], &pts[j]);
        let (df, di) = (q.f - p.f, q.im - p.im);
        let len2 = df * df + di * di;
        let t = if len2 > 0.0 {
            (((f - p.f) * df + (im - p.im) * di) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if (p.f + t * df - f).hypot(p.im + t * di - im) >= ON_CURVE_TOL {
            continue;
        }
        for k in 0..p.cycle.len().min(q.cycle.len()) {
            let x = [
                p.cycle[k][0] + t * (q.cycle[k][0] - p.cycle[k][0]),
                p.cycle[k][1] + t * (q.cycle[k][1] - p.cycle[k][1]),
            ];
            if near(x, seed.state) {
                return Some(false);
            }
            if near([-x[0], -x[1]], seed.state) {
                return Some(true);
            }
        }
    }
    None
}
