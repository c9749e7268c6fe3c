//! The SIMD polynomial math against std/libm over the input ranges the pendulum uses.

use magpend::integrate::vmath::*;

fn grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |k| lo + (hi - lo) * k as f64 / n as f64)
}

#[test]
fn f64_sin_cos_within_4e16_absolute() {
    let mut worst: f64 = 0.0;
    for x in grid(-1000.0, 1000.0, 2_000_003) {
        let (s, c) = sin_cos_f64(x);
        worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
    }
    assert!(worst <= 4e-16, "worst {worst:e}");
}

#[test]
fn f64_exp_within_4e16_relative() {
    let mut worst: f64 = 0.0;
    for x in grid(-700.0, 700.0, 1_400_001) {
        worst = worst.max(((exp_f64(x) - x.exp()) / x.exp()).abs());
    }
    assert!(worst <= 4e-16, "worst {worst:e}");
}

#[test]
fn f64_tanh_within_4e16_absolute() {
    let mut worst: f64 = 0.0;
    for x in grid(-400.0, 400.0, 800_001).chain(grid(-1e-3, 1e-3, 10_000)) {
        worst = worst.max((tanh_f64(x) - x.tanh()).abs());
    }
    assert!(worst <= 4e-16, "worst {worst:e}");
}

#[test]
fn f32_functions_within_stated_bounds() {
    let (mut ws, mut we, mut wt): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for x in grid(-100.0, 100.0, 400_001) {
        let xf = x as f32;
        let xd = xf as f64;
        let (s, c) = sin_cos_f32(xf);
        ws = ws
            .max((s as f64 - xd.sin()).abs())
            .max((c as f64 - xd.cos()).abs());
        wt = wt.max((tanh_f32(xf) as f64 - xd.tanh()).abs());
    }
    for x in grid(-80.0, 80.0, 400_001) {
        let xd = (x as f32) as f64;
        we = we.max(((exp_f32(x as f32) as f64 - xd.exp()) / xd.exp()).abs());
    }
    assert!(ws <= 2.5e-7, "sin/cos worst {ws:e}");
    assert!(we <= 2.5e-7, "exp worst {we:e}");
    assert!(wt <= 2.5e-7, "tanh worst {wt:e}");
}
