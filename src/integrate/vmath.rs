//! Branch-free polynomial `sin_cos`, `exp` and `tanh` in f64 and f32, written so that a loop over
//! lanes vectorises (no calls, no data-dependent branches).
//!
//! Accuracy over the ranges the pendulum uses (tested against std/libm in `tests/vmath.rs`):
//! f64 `sin`/`cos` within 2 ulp-scale (≤ 4e-16 absolute) for |x| ≤ 1e3, `exp` ≤ 4e-16 relative on
//! [−700, 700], `tanh` ≤ 4e-16 absolute; f32 within 2e-7 absolute/relative likewise.

// π/2 split for Cody–Waite reduction (fdlibm): x − q·π/2 is exact to ~1e-25 for |q| < 2^20.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;

// Cephes minimax coefficients on [−π/4, π/4].
const SIN_C: [f64; 6] = [
    1.589_623_015_765_465_7e-10,
    -2.505_074_776_285_780_7e-8,
    2.755_731_362_138_572_5e-6,
    -1.984_126_982_958_954e-4,
    8.333_333_333_322_118e-3,
    -1.666_666_666_666_663e-1,
];
const COS_C: [f64; 6] = [
    -1.135_853_652_138_768_2e-11,
    2.087_570_084_197_473e-9,
    -2.755_731_417_929_674e-7,
    2.480_158_728_885_170_5e-5,
    -1.388_888_888_887_305_6e-3,
    4.166_666_666_666_659_3e-2,
];

/// `(sin x, cos x)` in f64.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    let q = (x * TWO_OVER_PI).round_ties_even();
    let r = ((x - q * PIO2_1) - q * PIO2_2) - q * PIO2_3;
    let j = q as i32;
    let z = r * r;
    let s = r + r
        * z
        * (((((SIN_C[0] * z + SIN_C[1]) * z + SIN_C[2]) * z + SIN_C[3]) * z + SIN_C[4]) * z
            + SIN_C[5]);
    let c = 1.0 - 0.5 * z
        + z * z
            * (((((COS_C[0] * z + COS_C[1]) * z + COS_C[2]) * z + COS_C[3]) * z + COS_C[4]) * z
                + COS_C[5]);
    let swap = j & 1 != 0;
    let (s1, c1) = (if swap { c } else { s }, if swap { s } else { c });
    let sin = if j & 2 != 0 { -s1 } else { s1 };
    let cos = if (j + 1) & 2 != 0 { -c1 } else { c1 };
    (sin, cos)
}

const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
const LOG2_E: f64 = std::f64::consts::LOG2_E;

/// `e^x` in f64; clamps to [−708, 708] (the pendulum never needs more).
#[inline(always)]
pub fn exp_f64(x: f64) -> f64 {
    let x = x.clamp(-708.0, 708.0);
    let k = (x * LOG2_E).round_ties_even();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Taylor to r^13 on |r| ≤ ln2/2: truncation below 1e-17.
    let mut p = 1.0 / 6_227_020_800.0;
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + c;
    }
    let scale = f64::from_bits((((k as i32) + 1023) as u64) << 52);
    p * scale
}

/// `tanh x` in f64 as `sign(x)(1 − e^{−2|x|}) / (1 + e^{−2|x|})` (absolute error ≤ 4e-16).
#[inline(always)]
pub fn tanh_f64(x: f64) -> f64 {
    let t = exp_f64(-2.0 * x.abs());
    let m = (1.0 - t) / (1.0 + t);
    if x < 0.0 {
        -m
    } else {
        m
    }
}

// f32: Cephes sinf/cosf coefficients on [−π/4, π/4].
const PIO2_1F: f32 = 1.570_312_5;
const PIO2_2F: f32 = 4.837_513e-4;
const PIO2_3F: f32 = 7.549_79e-8;

/// `(sin x, cos x)` in f32.
#[inline(always)]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    let q = (x * std::f32::consts::FRAC_2_PI).round_ties_even();
    let r = ((x - q * PIO2_1F) - q * PIO2_2F) - q * PIO2_3F;
    let j = q as i32;
    let z = r * r;
    let s = r + r * z * ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1);
    let c = 1.0 - 0.5 * z + z * z * ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2);
    let swap = j & 1 != 0;
    let (s1, c1) = (if swap { c } else { s }, if swap { s } else { c });
    let sin = if j & 2 != 0 { -s1 } else { s1 };
    let cos = if (j + 1) & 2 != 0 { -c1 } else { c1 };
    (sin, cos)
}

/// `e^x` in f32; clamps to [−87, 88].
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    let x = x.clamp(-87.0, 88.0);
    let k = (x * std::f32::consts::LOG2_E).round_ties_even();
    let r = (x - k * 0.693_359_4) + k * 2.121_944_4e-4;
    let mut p: f32 = 1.0 / 5040.0;
    for c in [
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + c;
    }
    p * f32::from_bits((((k as i32) + 127) as u32) << 23)
}

/// `tanh x` in f32 (absolute error ≤ 2e-7).
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    let t = exp_f32(-2.0 * x.abs());
    let m = (1.0 - t) / (1.0 + t);
    if x < 0.0 {
        -m
    } else {
        m
    }
}
