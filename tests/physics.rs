//! Physics invariants and the paper's stated constants (section 2, Table 1).

use magpend::integrate::{rk4_step, StepsPerPeriod};
use magpend::model::field::{acceleration, energy, rhs};
use magpend::model::friction::stribeck;
use magpend::model::laws::charges::charges_per_amp;
use magpend::model::laws::fitted::fitted_per_amp;
use magpend::model::{Charges, Coeffs, Current, CurrentKind, Driven, Fitted, Params};

#[test]
fn table1_sigma_epsilon_and_natural_frequency_sec2() {
    let p = Params::paper();
    assert!(
        (p.sigma() - 1.6135e-3).abs() < 5e-8,
        "sigma = {}",
        p.sigma()
    );
    assert!(
        (p.epsilon() - 3.2051e-3).abs() < 5e-8,
        "epsilon = {}",
        p.epsilon()
    );
    assert!(
        (p.natural_frequency() - 1.68).abs() < 0.005,
        "f0 = {}",
        p.natural_frequency()
    );
}

#[test]
fn torques_are_odd_in_theta_and_friction_odd_in_omega() {
    let p = Params::paper();
    let co = Coeffs::<f64>::new(&p);
    let (sigma, eps) = Charges::sigma_eps(&co);
    let (two_a_over_b, inv_b) = Fitted::two_a_over_b_inv_b(&co);
    for k in 0..400 {
        let th = -3.0 + 6.0 * k as f64 / 399.0;
        let (s, c) = th.sin_cos();
        let (sm, cm) = (-th).sin_cos();
        let g1 = charges_per_amp(sigma, eps, s, c);
        let g1m = charges_per_amp(sigma, eps, sm, cm);
        assert!(
            (g1 + g1m).abs() <= 1e-14 * g1.abs().max(1e-300),
            "Γ1 not odd at {th}"
        );
        let g2 = fitted_per_amp(two_a_over_b, inv_b, th);
        assert_eq!(g2, -fitted_per_amp(two_a_over_b, inv_b, -th));
        let w = 20.0 * th;
        let fs = stribeck(co.mc, co.ms_minus_mc, co.inv_vs, co.chi, w);
        assert_eq!(fs, -stribeck(co.mc, co.ms_minus_mc, co.inv_vs, co.chi, -w));
    }
}

#[test]
fn charges_torque_matches_eq3_direct_form() {
    // The cancellation-free denominator must equal (1 + ε − cos θ)^{3/2} of eq. (3).
    let p = Params::paper();
    let (sigma, eps) = (p.sigma(), p.epsilon());
    for k in 1..300 {
        let th = -3.1 + 6.2 * k as f64 / 300.0;
        let direct = sigma * th.sin() / (1.0 + eps - th.cos()).powf(1.5);
        let (s, c) = th.sin_cos();
        let ours = charges_per_amp(sigma, eps, s, c);
        assert!(
            (ours - direct).abs() <= 1e-9 * direct.abs().max(1e-12),
            "θ = {th}: {ours} vs {direct}"
        );
    }
}

/// β = Mc = Ms = 0 and no current: E = ½Jω² + ½Cθ² − γ cos θ is conserved to RK4 accuracy.
#[test]
fn energy_conserved_without_friction_or_current() {
    let mut p = Params::paper();
    p.beta = 0.0;
    p.mc = 0.0;
    p.ms = 0.0;
    let co = Coeffs::<f64>::new(&p);
    let drift = |h: f64| {
        let mut x = [1.2f64, 0.0];
        let e0 = energy(&p, x[0], x[1]);
        let steps = (20.0 / h) as usize;
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            x = rk4_step(&x, h, &|_, y: &[f64; 2]| rhs::<f64, Charges>(&co, y, 0.0));
            worst = worst.max((energy(&p, x[0], x[1]) - e0).abs());
        }
        worst / e0.abs()
    };
    // Steps of 1e-3 and 5e-4 s (the default is 2.5e-4 s); at 2e-3 s the drift is 5.2e-8.
    let (d1, d2) = (drift(1e-3), drift(5e-4));
    assert!(d1 < 1e-8, "relative energy drift {d1}");
    // The drift is a truncation error: it falls like h^4.
    assert!(d1 / d2 > 10.0, "drift ratio {}", d1 / d2);
}

/// With friction (and no current) the energy never increases.
#[test]
fn energy_never_increases_with_friction() {
    let p = Params::paper();
    let co = Coeffs::<f64>::new(&p);
    let mut x = [1.0f64, 3.0];
    let mut e = energy(&p, x[0], x[1]);
    let h = 2.5e-4;
    for step in 0..200_000 {
        x = rk4_step(&x, h, &|_, y: &[f64; 2]| rhs::<f64, Fitted>(&co, y, 0.0));
        let e_new = energy(&p, x[0], x[1]);
        assert!(
            e_new <= e + 1e-13 * e.abs(),
            "energy rose at step {step}: {e} -> {e_new}"
        );
        e = e_new;
    }
    assert!(x[1].abs() < 1e-3, "pendulum came to rest: {x:?}");
}

#[test]
fn acceleration_at_rest_balances_statics() {
    // At θ = 0, ω = 0 nothing acts; the restoring torque is −(Cθ + γ sin θ).
    let p = Params::paper();
    let co = Coeffs::<f64>::new(&p);
    assert_eq!(acceleration::<f64, Charges>(&co, 0.0, 0.0, 1.0), 0.0);
    let a = acceleration::<f64, Fitted>(&co, 0.3, 0.0, 0.0);
    assert!((a + (p.c * 0.3 + p.gamma * 0.3f64.sin()) / p.j).abs() < 1e-12);
}

#[test]
fn square_current_switches_exactly_on_step_boundaries() {
    for (duty, n) in [(0.5, 400u32), (0.25, 1000), (0.3, 1250)] {
        let c = Current {
            kind: CurrentKind::Square,
            amplitude: 1.5,
            duty,
        };
        let on = c.on_steps(n);
        assert_eq!(on, (duty * n as f64).round() as u32);
        for k in 0..n {
            let v = c.stage_values(k, n);
            assert!(v.iter().all(|&x| x == v[0]), "step {k} straddles a switch");
            assert_eq!(v[0] != 0.0, k < on);
        }
    }
    let n = StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400).get();
    assert_eq!(n % 2, 0);
    let c = Current {
        kind: CurrentKind::Square,
        amplitude: 1.0,
        duty: 0.5,
    };
    assert_eq!(c.on_steps(n) * 2, n, "d = 0.5 switches at exactly T/2");
}

/// The f32 path follows the f64 reference closely over a few periods, in both components
/// (charges, sine, 3.2 Hz, 0.2 A from (0.1, 0), 1250 steps per period, compared at each of the
/// first five periods). Measured (this machine, 2026-12-18): |Δθ| ≤ 5.1e-7 rad, |Δω| ≤ 5.7e-6
/// rad/s. Bounds: 10× those, rounded (5e-6 rad, 6e-5 rad/s), room for another order of
/// evaluation while an f32 path with a coefficient off by 1e-4 relative fails (checked: I_m moved
/// by 1e-4 relative in the f32 run; by 1e-5 it gives 3.2e-6 rad, 7.2e-5 rad/s).
#[test]
fn f32_path_tracks_f64_over_a_few_periods() {
    let p = Params::paper();
    let n = StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400);
    let current = |im: f64| Current {
        kind: CurrentKind::Sine,
        amplitude: im,
        duty: 0.5,
    };
    // The largest |Δθ|, |Δω| over the first five periods, f32 at amplitude `im32` vs f64 at 0.2 A.
    let worst = |im32: f64| {
        let a = Driven::<f64, Charges>::new(Coeffs::new(&p), current(0.2), 3.2, n);
        let b = Driven::<f32, Charges>::new(Coeffs::new(&p), current(im32), 3.2, n);
        let (mut x, mut y) = ([0.1f64, 0.0], [0.1f32, 0.0]);
        let mut err = [0.0f64; 2];
        for _ in 0..5 {
            x = a.periods(x, 1);
            y = b.periods(y, 1);
            for k in 0..2 {
                err[k] = err[k].max((x[k] - y[k] as f64).abs());
            }
        }
        err
    };
    let within = |e: [f64; 2]| e[0] < 5e-6 && e[1] < 6e-5;
    let e = worst(0.2);
    assert!(
        within(e),
        "f32 vs f64: |Δθ| {:.1e} rad, |Δω| {:.1e} rad/s",
        e[0],
        e[1]
    );
    let off = worst(0.2 * (1.0 + 1e-5));
    assert!(
        !within(off),
        "an f32 path with I_m off by 1e-5 passes: {off:?}"
    );
}
