//! How well traced bifurcation curves explain a map's colour boundaries: the share of the map's
//! boundary cell pairs between two labels (e.g. period 1 | period 2) that lie within a distance,
//! in cells, of a curve.
//!
//! A boundary pair is two cells that share an edge (left–right or below–above) and carry the two
//! labels; its position is the midpoint of their centres. Distances are measured in cell units
//! (x in cell widths, y in cell heights), so "within 1.5 cells" means the same on any grid.

use serde::Serialize;

/// The map's grid: `rows` × `cols` cells over `x_range` × `y_range` (cell edges), row 0 lowest y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Cells along y.
    pub rows: usize,
    /// Cells along x.
    pub cols: usize,
    /// x extent (edges).
    pub x_range: (f64, f64),
    /// y extent (edges).
    pub y_range: (f64, f64),
}

impl Grid {
    /// A data point in cell units (the centre of cell (r, c) is (c + ½, r + ½)).
    pub fn to_cells(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            (x - self.x_range.0) / (self.x_range.1 - self.x_range.0) * self.cols as f64,
            (y - self.y_range.0) / (self.y_range.1 - self.y_range.0) * self.rows as f64,
        )
    }
}

/// What the comparison found for one pair of labels.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairAgreement {
    /// The two labels, e.g. [1, 2].
    pub labels: [i8; 2],
    /// Boundary cell pairs between them.
    pub pairs: usize,
    /// Of those, the pairs within `within_cells` of a curve.
    pub near: usize,
    /// The distance, cells.
    pub within_cells: f64,
}

impl PairAgreement {
    /// `near / pairs`, or `None` when the map has no such boundary.
    pub fn share(&self) -> Option<f64> {
        (self.pairs > 0).then(|| self.near as f64 / self.pairs as f64)
    }
}

/// The midpoints (cell units) of the boundary pairs between labels `a` and `b` of the row-major
/// `labels` (row 0 lowest y).
pub fn boundary_pairs(grid: &Grid, labels: &[i8], [a, b]: [i8; 2]) -> Vec<(f64, f64)> {
    let (rows, cols) = (grid.rows, grid.cols);
    let is_pair = |p: i8, q: i8| (p == a && q == b) || (p == b && q == a);
    let mut out = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let here = labels[r * cols + c];
            if c + 1 < cols && is_pair(here, labels[r * cols + c + 1]) {
                out.push((c as f64 + 1.0, r as f64 + 0.5));
            }
            if r + 1 < rows && is_pair(here, labels[(r + 1) * cols + c]) {
                out.push((c as f64 + 0.5, r as f64 + 1.0));
            }
        }
    }
    out
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - qx).powi(2) + (p.1 - qy).powi(2)).sqrt()
}

/// Distance (cell units) from `p` to the nearest of `curves` (polylines in cell units; a
/// single-point curve counts as a point); infinite when there is none.
pub fn distance_to_curves(p: (f64, f64), curves: &[Vec<(f64, f64)>]) -> f64 {
    curves
        .iter()
        .flat_map(|c| {
            let single = (c.len() == 1).then(|| segment_distance(p, c[0], c[0]));
            c.windows(2)
                .map(move |w| segment_distance(p, w[0], w[1]))
                .chain(single)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The share of the boundary pairs between `labels_pair` that lie within `within_cells` of one of
/// `curves` (polylines in data coordinates; non-finite vertices are dropped).
pub fn agreement(
    grid: &Grid,
    labels: &[i8],
    labels_pair: [i8; 2],
    curves: &[Vec<(f64, f64)>],
    within_cells: f64,
) -> PairAgreement {
    let in_cells: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            c.iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&p| grid.to_cells(p))
                .collect()
        })
        .collect();
    let pairs = boundary_pairs(grid, labels, labels_pair);
    let near = pairs
        .iter()
        .filter(|&&p| distance_to_curves(p, &in_cells) <= within_cells)
        .count();
    PairAgreement {
        labels: labels_pair,
        pairs: pairs.len(),
        near,
        within_cells,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 10 × 20 cells over f 0..2, I 0..1: period 1 left of x = 1.0 (column 10), period 2 right.
    fn split_map() -> (Grid, Vec<i8>) {
        let grid = Grid {
            rows: 10,
            cols: 20,
            x_range: (0.0, 2.0),
            y_range: (0.0, 1.0),
        };
        let labels = (0..200).map(|i| if i % 20 < 10 { 1 } else { 2 }).collect();
        (grid, labels)
    }

    #[test]
    fn a_vertical_boundary_has_one_pair_per_row() {
        let (grid, labels) = split_map();
        let pairs = boundary_pairs(&grid, &labels, [1, 2]);
        assert_eq!(pairs.len(), 10);
        assert!(pairs.iter().all(|p| p.0 == 10.0));
        assert!(boundary_pairs(&grid, &labels, [2, 4]).is_empty());
    }

    #[test]
    fn a_curve_on_the_boundary_explains_all_of_it_and_one_far_away_none() {
        let (grid, labels) = split_map();
        let on = vec![vec![(1.0, -0.1), (1.0, 1.1)]];
        let a = agreement(&grid, &labels, [1, 2], &on, 1.5);
        assert_eq!((a.pairs, a.near), (10, 10));
        assert_eq!(a.share(), Some(1.0));
        // 0.2 Hz = 2 cells away: outside 1.5 cells.
        let off = vec![vec![(1.2, -0.1), (1.2, 1.1)]];
        assert_eq!(agreement(&grid, &labels, [1, 2], &off, 1.5).near, 0);
        // 0.1 Hz = 1 cell away: inside.
        let close = vec![vec![(1.1, -0.1), (1.1, 1.1)]];
        assert_eq!(agreement(&grid, &labels, [1, 2], &close, 1.5).near, 10);
    }

    #[test]
    fn a_curve_covering_half_the_boundary_explains_half() {
        let (grid, labels) = split_map();
        // From y = 0 to y = 0.35: rows 0–4 have midpoints at 0.5..4.5 cells; 3.5 + 1.5 = 5.0 reach.
        let half = vec![vec![(1.0, 0.0), (1.0, 0.35)]];
        let a = agreement(&grid, &labels, [1, 2], &half, 1.5);
        assert_eq!(a.near, 5);
        assert_eq!(a.share(), Some(0.5));
    }

    #[test]
    fn no_boundary_has_no_share() {
        let (grid, _) = split_map();
        let ones = vec![1i8; 200];
        assert_eq!(agreement(&grid, &ones, [1, 2], &[], 1.5).share(), None);
    }
}
