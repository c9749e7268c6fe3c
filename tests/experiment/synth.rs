//! The synthetic records' integrator against the engine's RK4 at a tiny step (two independent
//! integrators of the same vector field), and what a synthetic record carries.

use magpend::experiment::synth::{demo_truth, states_at, synthesize, DormandPrince, SynthSpec};
use magpend::experiment::{Drive, DriveKind};
use magpend::model::{Coeffs, Driven};
use magpend::{Params, StepsPerPeriod, TorqueModel};

/// The engine's RK4 with N steps per period: the state at the end of each of `periods` periods.
fn rk4_strobe(
    p: &Params,
    model: TorqueModel,
    drive: &Drive,
    x0: [f64; 2],
    periods: u64,
    n: u32,
) -> Vec<[f64; 2]> {
    let f = drive.f.unwrap();
    magpend::with_torque_law!(model, L => {
        let sys = Driven::<f64, L>::new(Coeffs::new(p), drive.current(), f, StepsPerPeriod::exact(n));
        let mut x = x0;
        (0..periods).map(|_| { x = sys.periods(x, 1); x }).collect()
    })
}

#[test]
fn dormand_prince_agrees_with_a_fine_rk4_on_both_currents_and_models() {
    let p = demo_truth();
    for (model, kind, im, duty) in [
        (TorqueModel::Charges, DriveKind::Sine, 0.5, 0.5),
        (TorqueModel::Fitted, DriveKind::Square, 0.3, 0.3),
    ] {
        let drive = Drive {
            kind,
            f: Some(3.2),
            im,
            duty,
        };
        let times: Vec<f64> = (1..=6).map(|k| k as f64 / 3.2).collect();
        let (dp, steps) = states_at(
            &p,
            model,
            &drive,
            0.0,
            [0.3, -0.5],
            &times,
            &DormandPrince::default(),
        )
        .unwrap();
        // duty 0.3 of N = 20000 is exactly 6000 steps: the same switch time.
        let rk = rk4_strobe(&p, model, &drive, [0.3, -0.5], 6, 20_000);
        for (a, b) in dp.iter().zip(&rk) {
            assert!(
                (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-8,
                "{model:?} {kind:?}: {a:?} vs {b:?}"
            );
        }
        assert!(steps > 100, "{steps}");
    }
}

#[test]
fn a_synthetic_record_is_labelled_quantised_and_sampled_as_asked() {
    let spec = SynthSpec {
        model: TorqueModel::Charges,
        drive: Drive {
            kind: DriveKind::Sine,
            f: Some(3.2),
            im: 0.23,
            duty: 0.5,
        },
        ic: [0.1, 0.0],
        start: 12.34,
        transient: 5.0,
        duration: 2.0,
        rate: 200.0,
        jitter: 0.3,
        resolution: Some(std::f64::consts::TAU / 1000.0),
        noise: 0.0,
        seed: 7,
    };
    let s = synthesize(&demo_truth(), &spec).unwrap();
    let r = &s.record;
    assert!(
        r.is_synthetic() && r.comments[0].contains("NOT MEASURED"),
        "{:?}",
        r.comments
    );
    assert_eq!(r.t[0], 12.34);
    assert!(
        (r.span() - 2.0).abs() < 1.5 / 200.0 && (r.len() as f64 - 401.0).abs() < 10.0,
        "{} {}",
        r.span(),
        r.len()
    );
    let q = std::f64::consts::TAU / 1000.0;
    for (m, e) in r.theta.iter().zip(&s.theta) {
        assert!((m / q - (m / q).round()).abs() < 1e-9 && (m - e).abs() <= 0.5 * q + 1e-12);
    }
    // Uneven: the intervals spread over ±30%.
    let d: Vec<f64> = r.t.windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = d
        .iter()
        .fold((1.0f64, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(lo < 0.8 / 200.0 && hi > 1.2 / 200.0, "{lo} {hi}");
    // Written as counts and read back: the same record.
    let text = r.to_csv(Some(1000.0));
    let back = magpend::experiment::Record::parse(&text, "x.csv", Some(1000.0)).unwrap();
    assert!(back.is_synthetic());
    assert!(back
        .theta
        .iter()
        .zip(&r.theta)
        .all(|(a, b)| (a - b).abs() < 1e-12));
}
