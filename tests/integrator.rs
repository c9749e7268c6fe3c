//! RK4 order of convergence, including across the square current's switches.

use magpend::integrate::StepsPerPeriod;
use magpend::model::{Charges, Coeffs, Current, CurrentKind, Driven, Fitted, Params, TorqueLaw};

/// States at 16 checkpoints over two periods (every N/8 steps; N a multiple of 16), from (0.3, 0).
fn checkpoints<L: TorqueLaw>(c: Current, f: f64, n: u32) -> Vec<[f64; 2]> {
    let p = Params::paper();
    let sys = Driven::<f64, L>::new(Coeffs::new(&p), c, f, StepsPerPeriod::exact(n));
    assert_eq!(n % 16, 0);
    let mut x = [0.3, 0.0];
    let mut out = vec![];
    for _ in 0..2 {
        for k in 0..n {
            x = sys.step(&x, k);
            if (k + 1) % (n / 8) == 0 {
                out.push(x);
            }
        }
    }
    out
}

/// Global error, max over the checkpoints of max(|Δθ|, |Δω|/10), against a 32× finer reference.
fn error<L: TorqueLaw>(c: Current, f: f64, n: u32) -> f64 {
    let reference = checkpoints::<L>(c, f, 32 * n);
    checkpoints::<L>(c, f, n)
        .iter()
        .zip(&reference)
        .map(|(x, r)| (x[0] - r[0]).abs().max((x[1] - r[1]).abs() / 10.0))
        .fold(0.0, f64::max)
}

/// Error ratio when the step halves.
fn ratio<L: TorqueLaw>(c: Current, f: f64, n: u32) -> f64 {
    error::<L>(c, f, n) / error::<L>(c, f, 2 * n)
}

#[test]
fn rk4_is_fourth_order_on_a_smooth_case() {
    let c = Current {
        kind: CurrentKind::Sine,
        amplitude: 0.05,
        duty: 0.5,
    };
    let r = ratio::<Fitted>(c, 1.0, 256);
    assert!((r - 16.0).abs() < 2.5, "error ratio {r}, expected about 16");
}

#[test]
fn rk4_keeps_fourth_order_across_square_switches() {
    // The switches lie on step boundaries, so the order survives the discontinuity.
    let c = Current {
        kind: CurrentKind::Square,
        amplitude: 0.05,
        duty: 0.5,
    };
    let r = ratio::<Fitted>(c, 1.0, 256);
    assert!((r - 16.0).abs() < 2.5, "error ratio {r}, expected about 16");
}

#[test]
fn default_step_converges_on_the_fig6a_orbit() {
    // Issue criterion: the stroboscopic point after 200 periods changes by < 1e-6 rad when N doubles.
    let c = Current {
        kind: CurrentKind::Sine,
        amplitude: 0.2,
        duty: 0.5,
    };
    let n = StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400).get();
    let p = Params::paper();
    let run = |n| {
        Driven::<f64, Charges>::new(Coeffs::new(&p), c, 3.2, StepsPerPeriod::exact(n))
            .periods([0.1, 0.0], 200)
    };
    let (a, b) = (run(n), run(2 * n));
    assert!(
        (a[0] - b[0]).abs() < 1e-6,
        "change {:e}",
        (a[0] - b[0]).abs()
    );
}

#[test]
fn rk4_is_fourth_order_on_model_charges() {
    // The charges torque is sharp (|θ| ≲ 0.1 rad): the asymptotic regime starts near N = 800 at 1 Hz.
    let c = Current {
        kind: CurrentKind::Sine,
        amplitude: 0.5,
        duty: 0.5,
    };
    let r = ratio::<Charges>(c, 1.0, 1024);
    assert!((r - 16.0).abs() < 3.0, "error ratio {r}, expected about 16");
}
