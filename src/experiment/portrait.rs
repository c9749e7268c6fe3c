//! How far apart two phase portraits are: the symmetric mean nearest-point distance in
//! (θ, ω/Ω).
//!
//! For curves A and B sampled densely (points (θ, ω)), with Ω a frequency that puts ω on the
//! scale of θ (the linear natural angular frequency √((C + γ)/J): a harmonic θ = A sin Ωt has
//! ω/Ω of amplitude A too):
//!
//! ```text
//! D(A, B) = ½ [ mean_{a ∈ A} min_{b ∈ B} |a − b| + mean_{b ∈ B} min_{a ∈ A} |a − b| ],
//! |a − b| = √((θa − θb)² + ((ωa − ωb)/Ω)²)   (rad)
//! ```
//!
//! Zero when the portraits coincide; a part of either that the other lacks (a missed branch of
//! a cycle, a wider chaotic band) adds its distance. The sampling of each curve must be dense
//! against D itself (a spacing of 1 ms at some 5 rad/s is 5e-3 rad).

/// The symmetric mean nearest-point distance of `a` and `b` (points (θ, ω)) with ω scaled by
/// `1/omega_scale`, rad; NaN when either is empty.
pub fn distance(a: &[[f64; 2]], b: &[[f64; 2]], omega_scale: f64) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let scaled = |p: &[[f64; 2]]| -> Vec<[f64; 2]> {
        let mut v: Vec<[f64; 2]> = p.iter().map(|x| [x[0], x[1] / omega_scale]).collect();
        v.sort_by(|x, y| x[0].total_cmp(&y[0]));
        v
    };
    let (a, b) = (scaled(a), scaled(b));
    0.5 * (mean_nearest(&a, &b) + mean_nearest(&b, &a))
}

/// The mean over `from` of the distance to the nearest point of `to` (both sorted by θ).
fn mean_nearest(from: &[[f64; 2]], to: &[[f64; 2]]) -> f64 {
    let total: f64 = from.iter().map(|p| nearest(p, to)).sum();
    total / from.len() as f64
}

/// The distance from `p` to the nearest point of `to` (sorted by θ): a walk outwards from p's θ
/// that stops once the θ gap alone exceeds the best distance found.
fn nearest(p: &[f64; 2], to: &[[f64; 2]]) -> f64 {
    let start = to.partition_point(|q| q[0] < p[0]);
    let mut best = f64::INFINITY;
    let d = |q: &[f64; 2]| ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
    for q in &to[start..] {
        if q[0] - p[0] > best {
            break;
        }
        best = best.min(d(q));
    }
    for q in to[..start].iter().rev() {
        if p[0] - q[0] > best {
            break;
        }
        best = best.min(d(q));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(r: f64, n: usize, omega: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [r * a.cos(), omega * r * a.sin()]
            })
            .collect()
    }

    #[test]
    fn concentric_circles_are_their_radii_apart_and_a_curve_is_nothing_from_itself() {
        let (a, b) = (circle(0.3, 4000, 10.0), circle(0.35, 5000, 10.0));
        assert!((distance(&a, &b, 10.0) - 0.05).abs() < 1e-4);
        assert!(distance(&a, &a, 10.0) < 1e-12);
        // A missing half of one curve counts from the other side only.
        let half: Vec<[f64; 2]> = a.iter().copied().filter(|p| p[1] >= 0.0).collect();
        let d = distance(&a, &half, 10.0);
        assert!(d > 0.05 && d < 0.3, "{d}");
        assert!(distance(&a, &[], 10.0).is_nan());
    }
}
