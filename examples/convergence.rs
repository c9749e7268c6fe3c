//! Step-size convergence study behind the default `dt_max` (README, "Step size").
//!
//! For a few periodic orbits, integrates 200 periods from (0.1, 0) with N and 2N steps per period
//! and prints the change of the stroboscopic point. Run: `cargo run --release --example convergence`.

use magpend::integrate::StepsPerPeriod;
use magpend::model::{Charges, Coeffs, Current, CurrentKind, Driven, Fitted, Params, TorqueLaw};

fn endpoint<L: TorqueLaw>(p: &Params, current: Current, f: f64, n: u32, periods: u64) -> [f64; 2] {
    Driven::<f64, L>::new(Coeffs::new(p), current, f, StepsPerPeriod::exact(n))
        .periods([0.1, 0.0], periods)
}

fn run(model: &str, p: &Params, c: Current, f: f64, n: u32, x: [f64; 2], periods: u64) -> [f64; 2] {
    let sys = |law_charges: bool| -> [f64; 2] {
        if law_charges {
            Driven::<f64, Charges>::new(Coeffs::new(p), c, f, StepsPerPeriod::exact(n))
                .periods(x, periods)
        } else {
            Driven::<f64, Fitted>::new(Coeffs::new(p), c, f, StepsPerPeriod::exact(n))
                .periods(x, periods)
        }
    };
    sys(model == "charges")
}

fn main() {
    let p = Params::paper();
    // The criterion: 200 periods from (0.1, 0) on the period-2 orbit of Fig 6A.
    let c = Current {
        kind: CurrentKind::Sine,
        amplitude: 0.2,
        duty: 0.5,
    };
    println!("A. charges, sine, f = 3.2 Hz, I_m = 0.2 A: |theta_N - theta_2N| after 200 periods from (0.1, 0)");
    for dt in [1e-3, 5e-4, 2.5e-4, 1.25e-4] {
        let n = StepsPerPeriod::for_frequency(3.2, dt, 2).get();
        let a = endpoint::<Charges>(&p, c, 3.2, n, 200);
        let b = endpoint::<Charges>(&p, c, 3.2, 2 * n, 200);
        println!(
            "   N = {n:<6} dt = {:.3e} s   {:.3e} rad",
            1.0 / (3.2 * n as f64),
            (a[0] - b[0]).abs()
        );
    }
    // Local accuracy where the motion is fastest: one period from a point on the attractor
    // (reached after 400 periods at a fine step), N against 2N.
    println!("B. one period from a point on the attractor, |theta_N - theta_2N| (rad) and max |omega| seen");
    let cases = [
        ("charges", CurrentKind::Sine, 3.2, 0.55),
        ("charges", CurrentKind::Sine, 1.1, 0.55),
        ("charges", CurrentKind::Sine, 2.0, 5.0),
        ("charges", CurrentKind::Sine, 8.0, 4.0),
        ("charges", CurrentKind::Square, 0.5, 5.0),
        ("fitted", CurrentKind::Sine, 2.0, 5.0),
    ];
    for (model, kind, f, im) in cases {
        let c = Current {
            kind,
            amplitude: im,
            duty: 0.5,
        };
        let fine = StepsPerPeriod::for_frequency(f, 3e-5, 2).get();
        let x0 = run(model, &p, c, f, fine, [0.1, 0.0], 400);
        print!("   {model:<8} {:<6} f = {f:<4} I_m = {im:<5}", kind.name());
        for dt in [1e-3, 5e-4, 2.5e-4, 1.25e-4] {
            let n = StepsPerPeriod::for_frequency(f, dt, 2).get();
            let a = run(model, &p, c, f, n, x0, 1);
            let b = run(model, &p, c, f, 2 * n, x0, 1);
            print!("  dt {dt:.2e}: {:.1e}", (a[0] - b[0]).abs());
        }
        println!("   (start omega {:.1} rad/s)", x0[1]);
    }
}
