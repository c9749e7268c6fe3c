//! Classification of records: quantised (0.36°) records of period 1, 2 and 4 and a chaotic one,
//! made by the synthetic integrator (not the engine) at drives where the engine finds those
//! labels, sampled at 200 Hz and 1 kHz (neither a multiple of f), clean and with 0.5° of noise;
//! and an engine trajectory sampled like a record classifies as the engine classified it.

use magpend::classify::detect_period;
use magpend::engine::{run_job, Counter};
use magpend::experiment::classify::classify;
use magpend::experiment::synth::{demo_truth, synthesize, SynthSpec, Synthetic};
use magpend::experiment::{Drive, DriveKind, Record};
use magpend::job::{Instance, Job, Plan};
use magpend::{CpuEngine, Current, CurrentKind, Params, Precision, TorqueModel, TrajectorySpec};
use std::f64::consts::TAU;

/// Encoder step of the paper's HEDS-6140: 0.36°.
const Q: f64 = TAU / 1000.0;

/// Drives of model charges with the demo's parameter set and their engine labels from (0.1, 0):
/// period 1 at 3.2 Hz, 500 mA (the paper's Fig 22b drive), period 2 at 3.2 Hz, 200 mA (Fig 6A's),
/// period 4 at 2.65 Hz, 200 mA, chaos at 1.1 Hz, 550 mA (Fig 22c's).
const DRIVES: [(f64, f64, i8); 4] = [(3.2, 0.5, 1), (3.2, 0.2, 2), (2.65, 0.2, 4), (1.1, 0.55, 0)];

fn sine(f: f64, im: f64) -> Drive {
    Drive {
        kind: DriveKind::Sine,
        f: Some(f),
        im,
        duty: 0.5,
    }
}

/// The engine's labels of the drives (CPU f64, default plan) with the periods each ran.
fn engine_labels(p: &Params) -> Vec<(i8, u32)> {
    let job = Job {
        params: p.clone(),
        model: TorqueModel::Charges,
        current: CurrentKind::Sine,
        duty: 0.5,
        instances: DRIVES
            .iter()
            .map(|&(f, im, _)| Instance {
                f,
                amplitude: im,
                ic: [0.1, 0.0],
            })
            .collect(),
    };
    let cpu = CpuEngine::new(Precision::F64, None).unwrap();
    run_job(&cpu, &job, &Plan::default(), &Counter::default())
        .unwrap()
        .iter()
        .map(|r| (r.label, r.periods))
        .collect()
}

/// 60 periods at `rate` after 150 s, starting 0.37 s after a period's start.
fn record(p: &Params, f: f64, im: f64, rate: f64) -> Synthetic {
    let spec = SynthSpec {
        model: TorqueModel::Charges,
        drive: sine(f, im),
        ic: [0.1, 0.0],
        start: 150.37,
        transient: 150.37,
        duration: 60.0 / f,
        rate,
        jitter: 0.0,
        resolution: Some(Q),
        noise: 0.0,
        seed: 11,
    };
    synthesize(p, &spec).unwrap()
}

#[test]
fn quantised_records_of_period_1_2_4_and_chaos_classify_right_clean_and_noisy() {
    let p = demo_truth();
    let engine = engine_labels(&p);
    for (&(f, im, want), (label, _)) in DRIVES.iter().zip(&engine) {
        assert_eq!(*label, want, "the engine's label at {f} Hz {im} A");
        for rate in [200.0, 1000.0] {
            let s = record(&p, f, im, rate);
            for (noise, r) in [
                (0.0, s.record.clone()),
                (
                    0.5f64.to_radians(),
                    s.remeasured(0.5f64.to_radians(), Some(Q), 5),
                ),
            ] {
                let c = classify(&r, f, 0.0, None).unwrap();
                assert_eq!(
                    c.label, want,
                    "{f} Hz {im} A at {rate} Hz, noise {noise:.4} rad: tol {:?}, sigma {:.2e}, {} points",
                    c.tol, c.noise, c.strobe.len()
                );
                assert!(c.strobe.len() >= 59, "{}", c.strobe.len());
                // The noise is measured: the quantisation's q/sqrt(12), or the added noise.
                let expected = (noise * noise + Q * Q / 12.0).sqrt();
                assert!(
                    (c.noise / expected - 1.0).abs() < 0.3,
                    "sigma {:.2e} vs {expected:.2e}",
                    c.noise
                );
                assert_eq!(c.resolution, Some(Q));
            }
        }
    }
}

/// θ at `times` by cubic Hermite interpolation of the engine's steps (θ and ω at each step).
fn hermite(t: &[f64], th: &[f64], om: &[f64], times: &[f64]) -> Vec<f64> {
    let dt = t[1] - t[0];
    times
        .iter()
        .map(|&s| {
            let k = (((s - t[0]) / dt).floor() as usize).min(t.len() - 2);
            let u = (s - t[k]) / dt;
            let (h00, h10, h01, h11) = (
                2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                u.powi(3) - 2.0 * u * u + u,
                -2.0 * u.powi(3) + 3.0 * u * u,
                u.powi(3) - u * u,
            );
            h00 * th[k] + h10 * dt * om[k] + h01 * th[k + 1] + h11 * dt * om[k + 1]
        })
        .collect()
}

#[test]
fn an_engine_trajectory_sampled_like_a_record_classifies_as_the_engine_did() {
    let p = demo_truth();
    for &(f, im, want) in &DRIVES {
        let spec = TrajectorySpec {
            model: TorqueModel::Charges,
            current: Current {
                kind: CurrentKind::Sine,
                amplitude: im,
                duty: 0.5,
            },
            f,
            ic: [0.1, 0.0],
            transient_periods: (150.0 * f) as u64,
            periods: 64,
            n: Plan::default().steps(f),
        };
        // The engine's RK4 (CPU f64) and its period test on its own strobe points.
        let tr = magpend::simulate(&p, &spec);
        let strobe: Vec<[f64; 2]> = tr.poincare.iter().map(|q| [q[1], q[2]]).collect();
        let label = detect_period(&strobe, Plan::default().tol).map_or(0, |p| p as i8);
        assert_eq!(label, want, "the engine's label at {f} Hz {im} A");
        // Uneven samples at about 333 Hz, no quantisation, on the engine's clock.
        let (t0, t1) = (tr.t[0], tr.t[tr.t.len() - 1]);
        let times: Vec<f64> = (0..)
            .map(|k| t0 + 0.0013 + k as f64 * 0.003 + 0.0007 * ((k * 7919) % 3) as f64)
            .take_while(|&s| s < t1)
            .collect();
        let theta = hermite(&tr.t, &tr.theta, &tr.omega, &times);
        let r = Record {
            source: "engine".into(),
            lines: (0..times.len()).collect(),
            t: times,
            theta,
            current: None,
            resolution: None,
            comments: vec![],
        };
        let c = classify(&r, f, 0.0, None).unwrap();
        assert_eq!(
            c.label, label,
            "{f} Hz {im} A: tol {:?} sigma {:.2e}",
            c.tol, c.noise
        );
    }
}
