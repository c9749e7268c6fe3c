//! The paper's palette for periodicity maps, and a perceptual colormap for continuous maps.

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Period 1: cyan.
pub const PERIOD_1: Rgb = [0, 255, 255];
/// Period 2: red.
pub const PERIOD_2: Rgb = [255, 0, 0];
/// Period 3: magenta.
pub const PERIOD_3: Rgb = [255, 0, 255];
/// Period 4: green.
pub const PERIOD_4: Rgb = [0, 200, 0];
/// Periods 5–10: black.
pub const PERIOD_5_TO_10: Rgb = [0, 0, 0];
/// Chaotic (no period ≤ 10): blue.
pub const CHAOTIC: Rgb = [0, 0, 255];
/// Diverged (non-finite or runaway state): mid grey, not one of the six.
pub const DIVERGED: Rgb = [150, 150, 150];
/// Not yet computed: white.
pub const PENDING: Rgb = [255, 255, 255];

/// The colour of a label (1..=10 period, 0 chaotic, −1 diverged, anything else pending).
pub fn label_color(label: i8) -> Rgb {
    match label {
        1 => PERIOD_1,
        2 => PERIOD_2,
        3 => PERIOD_3,
        4 => PERIOD_4,
        5..=10 => PERIOD_5_TO_10,
        0 => CHAOTIC,
        -1 => DIVERGED,
        _ => PENDING,
    }
}

/// Legend entries of the label palette, in display order.
pub fn label_legend() -> Vec<(Rgb, &'static str)> {
    vec![
        (PERIOD_1, "period 1"),
        (PERIOD_2, "period 2"),
        (PERIOD_3, "period 3"),
        (PERIOD_4, "period 4"),
        (PERIOD_5_TO_10, "period 5-10"),
        (CHAOTIC, "chaotic"),
        (DIVERGED, "diverged"),
    ]
}

// Viridis at 9 stops (matplotlib's, public domain), linearly interpolated.
const VIRIDIS: [Rgb; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// Viridis at `t` in [0, 1] (clamped; NaN gives the pending colour).
pub fn viridis(t: f64) -> Rgb {
    if !t.is_finite() {
        return PENDING;
    }
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let u = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    [0, 1, 2].map(|c| (a[c] as f64 + u * (b[c] as f64 - a[c] as f64)).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_palette() {
        assert_eq!(label_color(1), [0, 255, 255]);
        assert_eq!(label_color(7), [0, 0, 0]);
        assert_eq!(label_color(0), [0, 0, 255]);
        assert_ne!(label_color(-1), label_color(0));
        assert_eq!(viridis(0.0), VIRIDIS[0]);
        assert_eq!(viridis(1.0), VIRIDIS[8]);
    }
}
