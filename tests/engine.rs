//! The CPU engine on the paper's claims (sections 3–4, Figs 6A, 7, 20b), its determinism across
//! thread counts, and its SIMD f64 path against scalar libm-based code.

mod common;

use magpend::classify::{CHAOTIC, DIVERGED};
use magpend::engine::cpu::Precision;
use magpend::integrate::StepsPerPeriod;
use magpend::job::plan::Transient;
use magpend::job::{AxisSpec, Instance, Job, Plan, Record};
use magpend::model::field::Coeffs;
use magpend::model::system::Driven;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::orbit::{shoot, NewtonSettings, Strobe};

fn job(model: TorqueModel, current: CurrentKind, f: f64, im: f64, ics: &[[f64; 2]]) -> Job {
    Job {
        params: Params::paper(),
        model,
        current,
        duty: 0.5,
        instances: ics
            .iter()
            .map(|&ic| Instance {
                f,
                amplitude: im,
                ic,
            })
            .collect(),
    }
}

fn run(job: &Job, plan: &Plan, threads: usize) -> Vec<Record> {
    common::cpu_records(job, plan, Precision::F64, Some(threads))
}

/// The default plan without the simulated-time cap, up to `max_periods`.
fn long_plan(max_periods: u32, lyapunov: bool) -> Plan {
    let mut plan = Plan {
        lyapunov,
        ..Plan::default()
    };
    plan.transient = Transient::Adaptive {
        min_periods: 100,
        max_periods,
        max_time: f64::INFINITY,
        check_every: 8,
    };
    plan
}

/// Section 3.1, Fig 6A: model charges, sine, f = 3.2 Hz, I_m = 0.2 A settles on period 2 (the
/// paper: the pendulum oscillates at half the excitation frequency) with λ < 0. The amplitude
/// θm = 0.862 rad is this code's own value, pinned against regressions (the paper states none;
/// tests/orbit.rs checks the orbit by Newton–shooting).
#[test]
fn sec3_1_fig6a_charges_is_period_2_with_negative_lyapunov_and_pinned_amplitude() {
    let r = run(
        &job(
            TorqueModel::Charges,
            CurrentKind::Sine,
            3.2,
            0.2,
            &[[0.1, 0.0]],
        ),
        &long_plan(3000, true),
        1,
    )[0];
    assert_eq!(r.label, 2, "{r:?}");
    assert!(
        r.periods < 400,
        "settles within a few hundred periods: {r:?}"
    );
    assert!(r.lyapunov < -0.1, "a periodic orbit contracts: {r:?}");
    assert!(
        (r.amplitude - 0.862).abs() < 0.01,
        "θm pinned at 0.862 rad (this code's value), got {r:?}"
    );
}

/// Fig 6A with model fitted: what we find is chaos (no period ≤ 10 over 3000 periods, λ > 0).
#[test]
fn sec3_1_fig6a_fitted_is_chaotic() {
    let r = run(
        &job(
            TorqueModel::Fitted,
            CurrentKind::Sine,
            3.2,
            0.2,
            &[[0.1, 0.0]],
        ),
        &long_plan(3000, true),
        1,
    )[0];
    assert_eq!(r.label, CHAOTIC, "{r:?}");
    assert_eq!(r.periods, 3000);
    assert!(r.lyapunov > 0.3, "{r:?}");
}

/// Section 3.1, Fig 7: sine, f = 1.1 Hz, I_m = 0.55 A. Model fitted is chaotic for good: λ stays
/// positive over 3000 periods (2700 s).
#[test]
fn sec3_1_fig7_fitted_is_chaotic_with_persistent_positive_lyapunov() {
    let r = run(
        &job(
            TorqueModel::Fitted,
            CurrentKind::Sine,
            1.1,
            0.55,
            &[[0.1, 0.0]],
        ),
        &long_plan(3000, true),
        1,
    )[0];
    assert_eq!(r.label, CHAOTIC, "{r:?}");
    assert_eq!(r.periods, 3000);
    assert!(r.lyapunov > 1.0, "{r:?}");
}

/// Fig 7 with model charges: the paper's chaos is a long transient. From (0.1, 0) the orbit looks
/// chaotic for some 1850 periods (≈ 1680 s), then settles on a one-sided period-1 orbit
/// (mean θ ±0.187 rad; which side is decided by round-off during the transient) with λ < 0.
#[test]
fn sec3_1_fig7_charges_chaos_is_a_long_transient_ending_in_period_1() {
    let r = run(
        &job(
            TorqueModel::Charges,
            CurrentKind::Sine,
            1.1,
            0.55,
            &[[0.1, 0.0]],
        ),
        &long_plan(3000, true),
        1,
    )[0];
    assert_eq!(r.label, 1, "{r:?}");
    assert!(r.periods > 1500 && r.periods < 2500, "{r:?}");
    assert!((r.mean_theta.abs() - 0.187).abs() < 0.005, "{r:?}");
    assert!(r.lyapunov < 0.0, "{r:?}");
    // The default plan (300 s of simulated time) stops inside the transient and calls it chaotic.
    let short = run(
        &job(
            TorqueModel::Charges,
            CurrentKind::Sine,
            1.1,
            0.55,
            &[[0.1, 0.0]],
        ),
        &Plan::default(),
        1,
    )[0];
    assert_eq!(short.label, CHAOTIC, "{short:?}");
}

/// Section 4.1, Fig 20b: square current, f = 3.2 Hz, I_m = 0.17 A, from (−0.3, 0.5) and (0.3, −0.5):
/// two one-sided orbits with mean θ of opposite signs (the paper's claim), mirror images of each
/// other as θ → −θ demands. The mean ∓0.198 rad is this code's own value, pinned against
/// regressions: the paper reads the curves as centred at ±0.235 rad, 0.037 rad (16%) further out
/// (see [`fig20b_orbits_by_newton_shooting`]).
#[test]
fn sec4_1_fig20b_square_one_sided_orbits_are_mirror_images_with_pinned_mean() {
    let j = job(
        TorqueModel::Charges,
        CurrentKind::Square,
        3.2,
        0.17,
        &[[-0.3, 0.5], [0.3, -0.5]],
    );
    let r = run(&j, &Plan::default(), 2);
    assert_eq!((r[0].label, r[1].label), (1, 1), "{r:?}");
    assert!(r[0].mean_theta < -0.15 && r[1].mean_theta > 0.15, "{r:?}");
    assert!((r[0].mean_theta + r[1].mean_theta).abs() < 1e-3, "{r:?}");
    assert!(
        (r[0].mean_theta + 0.198).abs() < 0.005,
        "mean θ pinned at −0.198 rad (this code's value): {r:?}"
    );
    assert!((r[0].amplitude - r[1].amplitude).abs() < 1e-3, "{r:?}");
}

/// Fig 20b's orbits by Newton–shooting on the engine's own discrete map (N = 1250 steps per
/// period, the default plan's), from the states after 300 periods from each initial condition:
/// period 1, converged to 1e-12, stable (a complex pair of multipliers, |μ| = 0.9398), exact
/// mirror images of each other, and the engine's records at those initial conditions (default
/// plan) on them: mean θ to 1e-5 rad (measured 4.1e-7; the engine stops once settled to its
/// period tolerance, and the remaining transient decays as |μ|^n), θ window range to 1e-3 rad
/// (measured 5.7e-5: the engine's θm is over its sampled window).
///
/// Measured (this machine, 2026-12-18): x0 = ∓(0.196209, −2.341548), mean θ = ∓0.1984724 rad,
/// θm = 0.1072088 rad; the paper reads ±0.235 rad off its figure, 0.037 rad (16%) further out
/// than the orbit of this model with Table 1's parameters (the Galerkin balance of eq. 123 gives
/// ±0.175, eq. 127 as printed 4.27 with ω = 2πf and 0 with ω = πf; so ±0.235 is not any reading
/// of the paper's formulas either).
#[test]
fn fig20b_orbits_by_newton_shooting() {
    let plan = Plan::default();
    let current = Current {
        kind: CurrentKind::Square,
        amplitude: 0.17,
        duty: 0.5,
    };
    let n = plan.steps(3.2);
    assert_eq!(n.get(), 1250);
    let m = Strobe::new(Params::paper(), TorqueModel::Charges, current, 3.2, n).unwrap();
    let ics = [[-0.3, 0.5], [0.3, -0.5]];
    let orbits: Vec<_> = ics
        .iter()
        .map(|&ic| {
            let x = m.iterate(ic, 300).unwrap();
            shoot(&m, x, 1, &NewtonSettings::default()).unwrap()
        })
        .collect();
    for o in &orbits {
        assert_eq!(o.period, 1);
        assert!(o.residual < 1e-12, "residual {}", o.residual);
        assert!(
            o.floquet.stable && o.floquet.max_abs < 0.95,
            "{:?}",
            o.floquet
        );
    }
    let (a, b) = (&orbits[0], &orbits[1]);
    let [xa, xb] = [a.points[0], b.points[0]];
    assert!(
        (xa[0] + xb[0]).abs() < 1e-12 && (xa[1] + xb[1]).abs() < 1e-12,
        "mirror images: {xa:?} {xb:?}"
    );
    assert!((a.mean_theta + b.mean_theta).abs() < 1e-12 && (a.theta_m - b.theta_m).abs() < 1e-12);
    assert!(
        (a.mean_theta + 0.19847236).abs() < 1e-7,
        "mean θ pinned at −0.19847236 rad: {}",
        a.mean_theta
    );
    // The paper's ±0.235 rad is not this orbit's mean.
    assert!((a.mean_theta.abs() - 0.235).abs() > 0.03);
    let records = run(
        &job(TorqueModel::Charges, CurrentKind::Square, 3.2, 0.17, &ics),
        &plan,
        1,
    );
    for (o, r) in orbits.iter().zip(&records) {
        assert_eq!(r.label, 1);
        assert!(
            (r.mean_theta - o.mean_theta).abs() < 1e-5,
            "engine mean {} vs orbit {}",
            r.mean_theta,
            o.mean_theta
        );
        assert!(
            (r.amplitude - o.theta_m).abs() < 1e-3,
            "engine θm {} vs orbit {}",
            r.amplitude,
            o.theta_m
        );
    }
    eprintln!(
        "Fig 20b orbits: x0 {xa:?} / {xb:?}, mean θ {:.7} / {:.7}, θm {:.7}, |μ| {:.4}; engine means {:.7} / {:.7}",
        a.mean_theta, b.mean_theta, a.theta_m, a.floquet.max_abs, records[0].mean_theta, records[1].mean_theta
    );
}

/// A 16×16 map is bit-identical on 1 and 2 threads (and so is every field of every record).
#[test]
fn map_16x16_is_bit_identical_on_1_and_2_threads() {
    let j = magpend::products::map::MapSpec::builder()
        .params(Params::paper())
        .model(TorqueModel::Charges)
        .current(CurrentKind::Sine)
        .duty(0.5)
        .f_axis(AxisSpec {
            min: 0.2,
            max: 10.0,
            n: 16,
        })
        .im_axis(AxisSpec {
            min: 0.0,
            max: 5.0,
            n: 16,
        })
        .ic([0.1, 0.0])
        .build()
        .expect("a map")
        .job();
    let plan = Plan {
        transient: Transient::Adaptive {
            min_periods: 40,
            max_periods: 200,
            max_time: 60.0,
            check_every: 8,
        },
        lyapunov: true,
        ..Plan::default()
    };
    let a = run(&j, &plan, 1);
    let b = run(&j, &plan, 2);
    let bits = |r: &Record| {
        (
            r.label,
            r.periods,
            [
                r.mean_theta,
                r.amplitude,
                r.lyapunov,
                r.final_state[0],
                r.final_state[1],
                r.poincare[0],
                r.poincare[1],
            ]
            .map(f64::to_bits),
        )
    };
    assert_eq!(a.len(), 256);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(bits(x), bits(y), "cell {i}: {x:?} vs {y:?}");
    }
    assert!(a.iter().any(|r| r.label > 0) && a.iter().any(|r| r.label == CHAOTIC));
    assert!(a.iter().all(|r| r.label != DIVERGED));
}

/// The SIMD f64 engine (polynomial sin/cos/exp/tanh) follows scalar code calling libm: on periodic
/// orbits the states agree to 1e-10 after 40 periods; on the chaotic Fig 7 orbit (λ ≈ 2.7 1/s, so
/// round-off grows e-fold every 0.4 s) to 1e-8 after 4 periods.
#[test]
fn simd_f64_engine_matches_scalar_libm_integration() {
    let p = Params::paper();
    let cases = [
        (
            TorqueModel::Charges,
            CurrentKind::Sine,
            3.2,
            0.2,
            20,
            20,
            1e-10,
        ),
        (
            TorqueModel::Charges,
            CurrentKind::Square,
            3.2,
            0.17,
            20,
            20,
            1e-10,
        ),
        (
            TorqueModel::Fitted,
            CurrentKind::Square,
            0.7,
            1.5,
            0,
            4,
            1e-8,
        ),
        (
            TorqueModel::Fitted,
            CurrentKind::Sine,
            9.0,
            0.1,
            20,
            20,
            1e-10,
        ),
        (
            TorqueModel::Fitted,
            CurrentKind::Sine,
            1.1,
            0.55,
            0,
            4,
            1e-8,
        ),
    ];
    for (model, kind, f, im, transient, samples, tol) in cases {
        let plan = Plan {
            transient: Transient::Fixed { periods: transient },
            samples,
            ..Plan::default()
        };
        let r = run(&job(model, kind, f, im, &[[0.1, 0.0]]), &plan, 1)[0];
        let total = (transient + samples) as u64;
        assert_eq!(r.periods as u64, total);
        let c = Current {
            kind,
            amplitude: im,
            duty: 0.5,
        };
        let n = StepsPerPeriod::for_frequency(f, plan.dt_max, plan.min_steps);
        let x = magpend::with_torque_law!(model, L => {
            Driven::<f64, L>::new(Coeffs::new(&p), c, f, n).periods([0.1, 0.0], total)
        });
        let d = (r.final_state[0] - x[0])
            .abs()
            .max((r.final_state[1] - x[1]).abs() / 10.0);
        assert!(
            d < tol,
            "{model:?} {kind:?} f={f} I_m={im}: engine {:?} vs scalar {x:?} (d = {d:e})",
            r.final_state
        );
    }
}
