//! The paper's statics and harmonic balance (sections 2.2–2.4, 3.1, 4.1), checked in f64.
//!
//! Tolerances are the measured agreement rounded up, stated per test.

use magpend::analysis::conversion::{self, Charges, Fitted};
use magpend::analysis::equilibria::{
    self, balance, balance_slope, equilibria, pitchfork_threshold,
};
use magpend::analysis::harmonic_balance::simulated_amplitude;
use magpend::analysis::harmonic_balance::{self as hb, A2Reading, Drive, Omega};
use magpend::analysis::{potential, torque_shape};
use magpend::integrate::StepsPerPeriod;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::trajectory::TrajectorySpec;
use std::f64::consts::PI;

const MODELS: [TorqueModel; TorqueModel::ALL.len()] = TorqueModel::ALL;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Section 2.2, Fig 2, eqs. (8a)–(8b): θ1, θ2, Γ1m, Γ2m in closed form equal the numeric maxima.
#[test]
fn sec2_2_fig2_eq8_active_zone_closed_forms_match_numeric_maxima() {
    let p = Params::paper();
    for model in MODELS {
        for i in [1.0, 0.3, -0.5] {
            let Some(cf) = torque_shape::closed_form(&p, model, i) else {
                continue;
            };
            let nu = torque_shape::numeric(&p, model, i);
            assert!(
                (cf.theta_peak - nu.theta_peak).abs() < 1e-7,
                "{model:?} {cf:?} {nu:?}"
            );
            assert!(rel(nu.peak, cf.peak) < 1e-12, "{model:?} {cf:?} {nu:?}");
        }
    }
    let c = torque_shape::closed_form(&p, TorqueModel::Charges, 1.0).expect("eq. 8");
    assert!((c.theta_peak - 0.05659).abs() < 1e-5 && (c.peak - 0.27391).abs() < 1e-5);
    let f = torque_shape::closed_form(&p, TorqueModel::Fitted, 1.0).expect("eq. 8");
    assert!((f.theta_peak - 0.09534).abs() < 1e-5 && (f.peak - 0.27056).abs() < 1e-5);
}

/// Section 2.3, Figs 3–4: one stable equilibrium θ = 0 for I ≤ I* (so for every I ≤ 0), three
/// for I > I* with θ = 0 unstable and the side pair stable.
#[test]
fn sec2_3_fig3_fig4_one_stable_equilibrium_then_pitchfork() {
    let p = Params::paper();
    for model in MODELS {
        let i_star = pitchfork_threshold(&p, model);
        for i in [-1.0, -0.3, 0.0, 0.5 * i_star] {
            let eq = equilibria(&p, model, i, PI);
            assert_eq!(eq.len(), 1, "{model:?} I = {i}: {eq:?}");
            assert!(eq[0].theta == 0.0 && eq[0].stable());
        }
        for i in [1.5 * i_star, 0.1, 1.0, 2.0] {
            let eq = equilibria(&p, model, i, PI);
            assert_eq!(eq.len(), 3, "{model:?} I = {i}: {eq:?}");
            assert!(!eq[1].stable() && eq[1].theta == 0.0);
            assert!(eq[0].stable() && eq[2].stable());
            assert!((eq[0].theta + eq[2].theta).abs() < 1e-12 && eq[2].theta > 0.0);
            assert!(balance(&p, model, i, eq[2].theta).abs() < 1e-14);
        }
    }
}

/// Section 2.3: the threshold I* from f'(0) = 0 is where θ = 0 changes stability and the side
/// equilibria are born (I* ≈ 8.48 mA for `charges`, 16.12 mA for `fitted`, not 0).
#[test]
fn sec2_3_pitchfork_threshold_matches_linear_stability_change() {
    let p = Params::paper();
    let i_star = pitchfork_threshold(&p, TorqueModel::Charges);
    assert!((i_star - 8.4818e-3).abs() < 1e-7, "{i_star}");
    let i_star = pitchfork_threshold(&p, TorqueModel::Fitted);
    assert!((i_star - 1.61196e-2).abs() < 1e-7, "{i_star}");
    for model in MODELS {
        let i_star = pitchfork_threshold(&p, model);
        let stable_at = |i: f64| {
            equilibria::eigenvalues(&p, balance_slope(&p, model, i, 0.0))
                .iter()
                .all(|l| l.re < 0.0)
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if stable_at(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(rel(lo, i_star) < 1e-12, "{model:?}: {lo} vs {i_star}");
        assert_eq!(equilibria(&p, model, i_star * (1.0 - 1e-3), PI).len(), 1);
        assert_eq!(equilibria(&p, model, i_star * (1.0 + 1e-3), PI).len(), 3);
    }
}

/// Eqs. (11)–(14): the 6th-order series roots. Fitted: within 1e-4 of the exact root up to 2 A.
/// Charges: within 0.1% just above I*, but 18% low at 1 A (the expansion needs θ² ≪ ε).
#[test]
fn sec2_3_eq13_eq14_series_roots_accuracy() {
    let p = Params::paper();
    let exact = |m, i| equilibria(&p, m, i, PI)[2].theta;
    for i in [0.02, 0.1, 0.5, 1.0, 2.0] {
        let m = TorqueModel::Fitted;
        assert!(
            rel(equilibria::series_side_root(&p, m, i), exact(m, i)) < 1e-4,
            "{i}"
        );
    }
    let m = TorqueModel::Charges;
    assert!(rel(equilibria::series_side_root(&p, m, 0.01), exact(m, 0.01)) < 1e-3);
    let e1 = rel(equilibria::series_side_root(&p, m, 1.0), exact(m, 1.0));
    assert!(e1 > 0.15 && e1 < 0.2, "{e1}");
    assert!(equilibria::series_side_root(&p, m, -0.5).is_nan());
}

/// Eq. 17's U(0) for `model`, NaN for a law the paper does not cover; the paper's two laws must
/// have it (so that the checks on it cannot be skipped for them).
fn eq17_of(p: &Params, model: TorqueModel, i: f64) -> f64 {
    let eq17 = potential::barrier_eq17(p, model, i);
    let paper_law = matches!(model, TorqueModel::Charges | TorqueModel::Fitted);
    assert!(
        eq17.is_finite() || !paper_law,
        "eq. 17 gives {eq17} for {model:?} at {i} A"
    );
    eq17
}

/// Eqs. (15)–(17), Fig 5: dU/dθ is the restoring torque minus the drive (eq. 15 has the sign of
/// eqs. 3–4), the side equilibria are minima of U, θ = 0 a maximum, and eq. 17 equals U(0), not
/// the barrier U(0) − U(θs).
#[test]
fn sec2_3_eq15_eq17_potentials_side_equilibria_are_minima() {
    let p = Params::paper();
    for model in MODELS {
        for i in [-0.5, 0.2, 1.0] {
            for t in [-0.3, -0.05, 0.02, 0.1, 0.4] {
                let h = 1e-6;
                let du = (potential::potential(&p, model, i, t + h)
                    - potential::potential(&p, model, i, t - h))
                    / (2.0 * h);
                let f = balance(&p, model, i, t);
                assert!(
                    (du - f).abs() < 1e-7 * (1.0 + f.abs()),
                    "{model:?} {i} {t}: {du} {f}"
                );
            }
            // Eq. 17 exists for the paper's laws (NaN for a law it does not cover).
            let eq17 = eq17_of(&p, model, i);
            if eq17.is_finite() {
                assert!((potential::potential(&p, model, i, 0.0) - eq17).abs() < 1e-15);
            }
        }
        let i = 0.5;
        let eq = equilibria(&p, model, i, PI);
        let u = |t| potential::potential(&p, model, i, t);
        for e in [eq[0], eq[2]] {
            assert!(u(e.theta - 1e-3) > u(e.theta) && u(e.theta + 1e-3) > u(e.theta));
        }
        assert!(u(1e-3) < u(0.0) && u(-1e-3) < u(0.0));
        let barrier = potential::barrier_measured(&p, model, i).unwrap();
        assert!(barrier > 0.0);
        let eq17 = eq17_of(&p, model, i);
        if eq17.is_finite() {
            assert!((barrier - eq17).abs() > 0.01);
        }
        assert!(potential::barrier_measured(&p, model, -0.1).is_none());
    }
}

/// Eq. (8) and the text after Table 1: the conversions invert each other, Table 1's (σ, ε) give
/// back r = 0.1 m, Q = 40 A·m; but Table 1's (a, b) map to ε ≈ 9.11e-3, not Table 1's 3.21e-3.
#[test]
fn sec2_2_eq8_model_conversion_round_trips() {
    let p = Params::paper();
    let ch = Charges {
        sigma: p.sigma(),
        epsilon: p.epsilon(),
    };
    let g = conversion::geometry(ch, 1.2, 1425.0);
    assert!(
        (g.r - 0.1).abs() < 1e-12 && (g.q - 40.0).abs() < 1e-9,
        "{g:?}"
    );
    let back = conversion::charges_from_fitted(conversion::fitted_from_charges(ch));
    assert!(rel(back.sigma, ch.sigma) < 1e-10 && rel(back.epsilon, ch.epsilon) < 1e-10);
    let from_table = conversion::charges_from_fitted(Fitted { a: p.a, b: p.b });
    assert!(
        (from_table.epsilon - 9.114e-3).abs() < 1e-6,
        "{from_table:?}"
    );
    let zone = |m| torque_shape::closed_form(&p, m, 1.0).expect("eq. 8");
    let mut q = p.clone();
    q.charges = magpend::model::params::ChargeGeometry::Direct {
        sigma: from_table.sigma,
        epsilon: from_table.epsilon,
    };
    let z1 = torque_shape::closed_form(&q, TorqueModel::Charges, 1.0).expect("eq. 8");
    let z2 = zone(TorqueModel::Fitted);
    assert!((z1.theta_peak - z2.theta_peak).abs() < 1e-12 && rel(z1.peak, z2.peak) < 1e-12);
}

/// Section 3.1, eqs. (18)–(21) at f = 3.2 Hz: the Galerkin balance of eq. (18) with ansatz (19)
/// agrees with eq. (21) within 3% (measured ≤ 2.6% for 0.05–0.8 A) when ω in eq. (20) is the
/// response frequency πf; with ω = 2πf the printed formula is a factor 3–15 lower.
#[test]
fn sec3_1_eq21_matches_galerkin_with_omega_read_as_response_frequency() {
    let p = Params::paper();
    let f = 3.2;
    for im in [0.05, 0.2, 0.5, 0.8] {
        let g = hb::galerkin(&p, Drive::Sine, im, f);
        assert_eq!(g.len(), 1, "{im}: {g:?}");
        let resp = hb::quartic_roots(hb::sine_coefficients(&p, im, Omega::Response.value(f)))[0];
        let forc = hb::quartic_roots(hb::sine_coefficients(&p, im, Omega::Forcing.value(f)))[0];
        assert!(
            rel(resp, g[0].theta_m) < 0.03,
            "{im}: {resp} vs {}",
            g[0].theta_m
        );
        assert!(
            g[0].theta_m / forc > 3.0,
            "{im}: {forc} vs {}",
            g[0].theta_m
        );
    }
}

/// Section 4.1, eq. (125B): A2's leading term must read 4η²(1 − 9φ²). At φ = 0 it makes eq. (125)
/// eq. (20) exactly; against the Galerkin balance of eq. (123) it is within 2.5% where the
/// printed 4η is off by 8–36% (f = 2 Hz with φ = π/4, f = 3.2 Hz with φ = 0).
#[test]
fn sec4_1_eq125b_galerkin_supports_eta_squared_in_a2() {
    let p = Params::paper();
    let (f, im) = (3.2, 0.3);
    let w = Omega::Response.value(f);
    let e = p.epsilon();
    let sine = hb::sine_coefficients(&p, im * 2.0 / PI, w);
    let (sq, _) = hb::square_coefficients(&p, im, w, 0.0, A2Reading::EtaSquared);
    for k in 0..3 {
        assert!(rel(sq[k] * e, sine[k]) < 1e-12, "{k}: {sq:?} {sine:?}");
    }
    for (f, im, phi) in [
        (2.0, 1.0, PI / 4.0),
        (2.0, 2.0, PI / 4.0),
        (3.2, 0.5, 0.0),
        (3.2, 1.0, 0.0),
    ] {
        let w = Omega::Response.value(f);
        let g = hb::galerkin(&p, Drive::Square { phi }, im, f);
        let sym = g
            .iter()
            .filter(|s| s.theta0.abs() < 1e-6)
            .map(|s| s.theta_m)
            .fold(0.0, f64::max);
        // The printed root nearest the Galerkin amplitude, for either reading.
        let nearest = |r| {
            let (a, _) = hb::square_coefficients(&p, im, w, phi, r);
            let [x, y] = hb::quartic_roots(a);
            if y.is_nan() || rel(x, sym) < rel(y, sym) {
                x
            } else {
                y
            }
        };
        let (sq2, sq1) = (nearest(A2Reading::EtaSquared), nearest(A2Reading::Printed));
        assert!(
            rel(sq2, sym) < 0.025,
            "f {f} I {im}: eta^2 {sq2} vs galerkin {sym}"
        );
        assert!(
            rel(sq1, sym) > 0.08,
            "f {f} I {im}: eta {sq1} vs galerkin {sym}"
        );
    }
}

fn spec(kind: CurrentKind, im: f64, ic: [f64; 2]) -> TrajectorySpec {
    spec_at(3.2, kind, im, ic)
}

/// Model charges at `f` Hz: 100 s of transient, 20 periods recorded.
fn spec_at(f: f64, kind: CurrentKind, im: f64, ic: [f64; 2]) -> TrajectorySpec {
    TrajectorySpec {
        model: TorqueModel::Charges,
        current: Current {
            kind,
            amplitude: im,
            duty: 0.5,
        },
        f,
        ic,
        transient_periods: (100.0 * f).round() as u64,
        periods: 20,
        n: StepsPerPeriod::for_frequency(f, 2.5e-4, 400),
    }
}

/// Sections 3.1 and 4.1 at f = 3.2 Hz against simulation (model charges, 100 s transient, 20
/// periods measured), as the paper's Figs 6 and 19 compare them. The motion there is one-sided
/// (mean ≈ ±0.36–0.52 rad for the sine, ±0.20–0.44 for the square), which the sine ansatz (19)
/// has no mean term for, so the agreement of eq. 21 as printed is a regression pin of the paper's
/// comparison, not a test of the ansatz (the symmetric regime is tested below). Measured: sine,
/// eq. 21 as printed (ω = 2πf) vs simulated θm for 0.5–1 A: 9–13%; square, eq. 126 as printed with
/// the φ = 0 fallback vs θm: ≤ 9% for 0.3–1 A; the Galerkin side branch's θ0 vs the simulated
/// mean: ≤ 12.5% for 0.17–1 A. Tolerance 15% throughout. Controls: the other reading of ω (πf)
/// in eqs. 21 and 126, and the Galerkin branch of smaller |θ0| for the mean, miss by far more
/// than 15% and must fail the same bar.
#[test]
fn sec3_1_fig6_sec4_1_fig19_harmonic_balance_vs_simulation_at_3_2_hz() {
    let p = Params::paper();
    let f = 3.2;
    for im in [0.5, 0.8, 1.0] {
        let (sim, _) = simulated_amplitude(&p, &spec(CurrentKind::Sine, im, [0.1, 0.0]));
        let root = |w: Omega| hb::quartic_roots(hb::sine_coefficients(&p, im, w.value(f)))[0];
        let printed = root(Omega::Forcing);
        assert!(rel(printed, sim) < 0.15, "sine {im}: {printed} vs {sim}");
        let other = root(Omega::Response);
        assert!(rel(other, sim) > 0.15, "sine {im}: ω = πf {other} vs {sim}");
    }
    for im in [0.17, 0.3, 0.6, 1.0] {
        let (sim_m, sim_mean) =
            simulated_amplitude(&p, &spec(CurrentKind::Square, im, [0.3, -0.5]));
        let g = hb::galerkin(&p, Drive::Square { phi: PI / 4.0 }, im, f);
        let side = g.iter().map(|s| s.theta0).fold(0.0, f64::max);
        assert!(
            rel(side, sim_mean.abs()) < 0.15,
            "square {im}: θ0 {side} vs {sim_mean}"
        );
        let other_branch = g
            .iter()
            .map(|s| s.theta0.abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            rel(other_branch, sim_mean.abs()) > 0.15,
            "square {im}: the other branch's θ0 {other_branch} must miss the mean {sim_mean}"
        );
        if im >= 0.3 {
            let amplitude = |w: Omega| {
                let (a, _) = hb::square_coefficients(&p, im, w.value(f), 0.0, A2Reading::Printed);
                hb::quartic_roots(a)[0]
            };
            let printed = amplitude(Omega::Forcing);
            assert!(
                rel(printed, sim_m) < 0.15,
                "square {im}: θm {printed} vs {sim_m}"
            );
            let other = amplitude(Omega::Response);
            assert!(
                rel(other, sim_m) > 0.15,
                "square {im}: θm with ω = πf {other} vs {sim_m}"
            );
        }
    }
}

/// Section 4.1, Figs 19a and 20a: at f = 1.3 Hz (square current) eq. 127 gives θ0 = 0, and the
/// simulated motion is symmetric about θ = 0 from both of Fig 20b's initial conditions, where
/// the ansatz (124) applies as the paper uses it. Measured (this machine, 2026-12-18): |simulated
/// mean| = 9.9e-5 rad at 0.1 A (100 s leave some transient; from the maps' (0.1, 0) it is still
/// 8.9e-3 there, so that start is left out), 1.6e-13 at 0.3 A (Fig 20a) and 5.6e-12 at 1 A, while
/// the Galerkin balance's one-sided branch has |θ0| = 0.107, 0.188, 0.336 rad. Asserted: eq. 127
/// gives 0, and |mean| < 1e-3 rad (10× the largest measured, a hundredth of the smallest
/// one-sided |θ0|), which the one-sided branch, the wrong reading of which solution the motion
/// follows, must fail.
///
/// The amplitude is not asserted tightly: the one-harmonic ansatz misses the simulated θm here
/// by 7–40% (Galerkin symmetric branch 0.241 / 0.427 / 0.765 rad vs simulated 0.395 / 0.412 /
/// 0.595 rad), and by 25–35% even against a direct simulation of the truncated eq. (18) itself at
/// 3.2 Hz (this machine, 2026-12-18): the motion, with |θ| well beyond √ε ≈ 0.057 rad where the
/// torque lives, is far from one harmonic.
#[test]
fn sec4_1_fig20a_symmetric_motion_at_1_3_hz_has_the_zero_mean_of_eq127() {
    let p = Params::paper();
    let f = 1.3;
    let mut worst = 0.0f64;
    for im in [0.1, 0.3, 1.0] {
        let [_, theta0] = hb::printed_square(&p, im, Omega::Forcing.value(f), A2Reading::Printed);
        assert_eq!(theta0, 0.0, "eq. 127 at {im} A");
        let side = hb::galerkin(&p, Drive::Square { phi: PI / 4.0 }, im, f)
            .iter()
            .map(|s| s.theta0.abs())
            .fold(0.0, f64::max);
        for ic in [[-0.3, 0.5], [0.3, -0.5]] {
            let (_, mean) = simulated_amplitude(&p, &spec_at(f, CurrentKind::Square, im, ic));
            eprintln!("{im} A from {ic:?}: mean {mean:.2e}, one-sided branch |θ0| {side:.3}");
            assert!(mean.abs() < 1e-3, "{im} A from {ic:?}: mean {mean}");
            assert!(
                (side - mean.abs()) > 1e-3,
                "{im} A: the one-sided branch θ0 = {side} must miss the symmetric mean {mean}"
            );
            worst = worst.max(mean.abs());
        }
    }
    eprintln!("f = 1.3 Hz, square: |simulated mean| ≤ {worst:.2e} rad");
}
