//! The period classifier on synthetic stroboscopic sequences.

use magpend::classify::{detect_period, Tolerance};

fn cycle(points: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    (0..n).map(|i| points[i % points.len()]).collect()
}

fn distinct(p: usize) -> Vec<[f64; 2]> {
    (0..p).map(|k| [0.1 * k as f64, -0.2 * k as f64]).collect()
}

#[test]
fn finds_periods_1_2_3_7_10() {
    let tol = Tolerance::default();
    for p in [1usize, 2, 3, 7, 10] {
        assert_eq!(
            detect_period(&cycle(&distinct(p), 64), tol),
            Some(p as u8),
            "period {p}"
        );
    }
}

#[test]
fn noise_below_tolerance_is_still_periodic() {
    let tol = Tolerance::default();
    let base = distinct(3);
    let s: Vec<[f64; 2]> = (0..64)
        .map(|i| {
            let b = base[i % 3];
            let e = 2e-5 * ((i * 7919 % 13) as f64 / 13.0 - 0.5);
            [b[0] + e, b[1] + 10.0 * e]
        })
        .collect();
    assert_eq!(detect_period(&s, tol), Some(3));
}

#[test]
fn period_11_counts_as_chaos() {
    assert_eq!(
        detect_period(&cycle(&distinct(11), 64), Tolerance::default()),
        None
    );
}

#[test]
fn quasi_periodic_rotation_is_not_periodic() {
    // A rotation by the golden angle on a circle of radius 0.5: never returns within 1e-4.
    let phi = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let s: Vec<[f64; 2]> = (0..64)
        .map(|n| [0.5 * (n as f64 * phi).cos(), 0.5 * (n as f64 * phi).sin()])
        .collect();
    assert_eq!(detect_period(&s, Tolerance::default()), None);
}

#[test]
fn chaotic_logistic_map_is_not_periodic() {
    let mut x = 0.123_f64;
    let s: Vec<[f64; 2]> = (0..64)
        .map(|_| {
            x = 3.99 * x * (1.0 - x);
            [x, 0.0]
        })
        .collect();
    assert_eq!(detect_period(&s, Tolerance::default()), None);
}

#[test]
fn nan_is_never_periodic() {
    let mut s = cycle(&distinct(2), 64);
    s[40] = [f64::NAN, 0.0];
    assert_eq!(detect_period(&s, Tolerance::default()), None);
}

#[test]
fn slow_drift_below_tolerance_per_lag_passes_the_pairwise_test() {
    // Neighbours differ by 5e-6 rad (below tolerance) and the window spans 3e-4: the definition
    // (|x_{n+p} - x_n| < tol for every n) holds at p = 1, so this is period 1 by design.
    let s: Vec<[f64; 2]> = (0..64).map(|n| [0.3 + 5e-6 * n as f64, 0.0]).collect();
    assert_eq!(
        detect_period(&s, Tolerance::default()),
        Some(1),
        "pairwise test is per lag"
    );
}
