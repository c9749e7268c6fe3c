//! Small one-dimensional numerics shared by the analysis modules: a safeguarded Newton root finder
//! on a bracket, bracket scanning on a grid, and golden-section maximisation.

/// Absolute tolerance on θ (rad) for the root finder and the maximiser.
pub const THETA_TOL: f64 = 1e-13;

/// The root of `f` in the bracket `[lo, hi]` (`f(lo)`, `f(hi)` of opposite signs, or one zero) by
/// Newton steps with derivative `df`, falling back to bisection whenever a step leaves the bracket
/// or does not halve it. Returns `None` when `[lo, hi]` is not a bracket.
pub fn newton_bracketed(
    f: impl Fn(f64) -> f64,
    df: impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
) -> Option<f64> {
    let (flo, fhi) = (f(lo), f(hi));
    if flo == 0.0 {
        return Some(lo);
    }
    if fhi == 0.0 {
        return Some(hi);
    }
    if flo.signum() == fhi.signum() || !flo.is_finite() || !fhi.is_finite() {
        return None;
    }
    // Orient so that f(lo) < 0 < f(hi).
    if flo > 0.0 {
        std::mem::swap(&mut lo, &mut hi);
    }
    let mut x = 0.5 * (lo + hi);
    let mut last_width = (hi - lo).abs();
    for _ in 0..200 {
        let fx = f(x);
        if fx == 0.0 {
            return Some(x);
        }
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let d = df(x);
        let newton = x - fx / d;
        let inside = newton.is_finite() && (newton - lo) * (newton - hi) < 0.0;
        let width = (hi - lo).abs();
        let next = if inside && (newton - x).abs() < 0.5 * last_width {
            newton
        } else {
            0.5 * (lo + hi)
        };
        last_width = width;
        if (next - x).abs() < THETA_TOL || width < THETA_TOL {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

/// Every bracket `[g[k], g[k+1]]` of the grid `g` across which `f` changes sign (or is zero at the
/// left end).
pub fn sign_changes(f: impl Fn(f64) -> f64, grid: &[f64]) -> Vec<(f64, f64)> {
    let values: Vec<f64> = grid.iter().map(|&x| f(x)).collect();
    grid.windows(2)
        .zip(values.windows(2))
        .filter(|(_, v)| v[0] == 0.0 || v[0].signum() != v[1].signum())
        .map(|(g, _)| (g[0], g[1]))
        .collect()
}

/// The grid used to scan for roots on `(0, hi]`: 200 points log-spaced from 1e-7 rad to 1e-2 rad
/// (side equilibria are born at θ = 0), then uniform steps of at most 5e-4 rad up to `hi`.
pub fn positive_theta_grid(hi: f64) -> Vec<f64> {
    let mut g: Vec<f64> = (0..200)
        .map(|k| 1e-7 * 1e5_f64.powf(k as f64 / 199.0))
        .filter(|&x| x < hi)
        .collect();
    let start = g.last().copied().unwrap_or(0.0);
    let n = ((hi - start) / 5e-4).ceil().max(1.0) as usize;
    g.extend((1..=n).map(|k| start + (hi - start) * k as f64 / n as f64));
    g
}

/// The maximiser of `f` on `[lo, hi]`: the best of a 4000-point grid, refined by golden-section
/// search between its neighbours (assumes `f` unimodal there).
pub fn maximise(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    const GRID: usize = 4000;
    let at = |k: usize| lo + (hi - lo) * k as f64 / GRID as f64;
    let best = (0..=GRID)
        .max_by(|&a, &b| f(at(a)).total_cmp(&f(at(b))))
        .unwrap_or(0);
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(GRID)));
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    while (b - a).abs() > THETA_TOL {
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
        c = b - r * (b - a);
        d = a + r * (b - a);
    }
    0.5 * (a + b)
}
