//! Identification of the rig's parameters (`magpend fit`): exact sensitivities against central
//! differences, recovery of known parameters from synthetic records made without the engine's
//! RK4 (the demo experiment), the failure of a wrong model or a wrong fixed parameter, the
//! refusal of what the records cannot determine, and the product's guarantees (folder, cost).

#[path = "fit_support/records.rs"]
mod records;

use magpend::experiment::fit::sensitivity::{trajectory, trajectory_with_sensitivities};
use magpend::experiment::fit::{fit, FitError, FitSettings};
use magpend::experiment::synth::demo_truth;
use magpend::model::{Current, CurrentKind, Key, Params, TorqueModel};
use magpend::products::driver::{Dest, ProductError};
use magpend::products::fit::{run, FitReport, FitSpec};
use magpend::Counter;
use std::path::{Path, PathBuf};

/// Sample times over 2 s at about 200 Hz, uneven, from t = 0.4013 s.
fn uneven_times() -> Vec<f64> {
    (0..400)
        .map(|i| 0.4013 + i as f64 * 0.005 + 0.0013 * ((i * 7919 % 13) as f64 / 13.0))
        .collect()
}

/// Invariant: θ at uneven sample times and the end state, differentiated on dual numbers in the
/// initial state and in every key the model uses (charges: k, Q, r, ℓ through σ, ε, and σ, ε
/// given directly; fitted: a, b), equal central differences of the f64 trajectory to 1e-5
/// relative (per column, against its largest entry), for both models and both currents.
#[test]
fn parameter_sensitivities_from_dual_numbers_match_central_differences() {
    let base = Params::paper();
    let common = [
        Key::J,
        Key::Beta,
        Key::C,
        Key::Gamma,
        Key::Mc,
        Key::Ms,
        Key::Vs,
        Key::Chi,
    ];
    let t = uneven_times();
    for model in TorqueModel::ALL {
        for kind in [CurrentKind::Sine, CurrentKind::Square] {
            let current = Current {
                kind,
                amplitude: 0.4,
                duty: 0.5,
            };
            let sets: Vec<(Params, Vec<Key>)> = match model {
                TorqueModel::Charges => vec![
                    (
                        base.clone(),
                        common
                            .iter()
                            .copied()
                            .chain([Key::K, Key::Q, Key::R, Key::L])
                            .collect(),
                    ),
                    (base.with_direct_charges(), vec![Key::Sigma, Key::Epsilon]),
                ],
                TorqueModel::Fitted => vec![(
                    base.clone(),
                    common.iter().copied().chain([Key::A, Key::B]).collect(),
                )],
            };
            for (p, keys) in sets {
                check_columns(&p, model, &current, &keys, &t);
            }
        }
    }
}

/// Compares every column of [`trajectory_with_sensitivities`] with central differences.
fn check_columns(p: &Params, model: TorqueModel, current: &Current, keys: &[Key], t: &[f64]) {
    let (f, dt, x0) = (Some(2.7), 2.5e-4, [0.25, -1.1]);
    let n = keys.len();
    let (theta, d, _, d_end) = match n {
        12 => widen(trajectory_with_sensitivities::<14>(
            p, model, current, f, dt, keys, x0, t,
        )),
        10 => widen(trajectory_with_sensitivities::<12>(
            p, model, current, f, dt, keys, x0, t,
        )),
        2 => widen(trajectory_with_sensitivities::<4>(
            p, model, current, f, dt, keys, x0, t,
        )),
        _ => unreachable!(),
    };
    let plain = trajectory(p, model, current, f, dt, x0, t).unwrap();
    assert!(plain
        .0
        .iter()
        .zip(&theta)
        .all(|(a, b)| (a - b).abs() < 1e-13));
    for col in 0..2 + n {
        // θ and the end state with column `col`'s unknown moved by `step` (relative for keys).
        let run = |step: f64| {
            let (mut q, mut x) = (p.clone(), x0);
            if col < 2 {
                x[col] += step;
            } else {
                let key = keys[col - 2];
                let v = p.get(key).unwrap();
                q.set(key, v * (1.0 + step)).unwrap();
            }
            let (mut th, e) = trajectory(&q, model, current, f, dt, x, t).unwrap();
            th.extend_from_slice(&e);
            th
        };
        // Central differences at h and h/2, Richardson-extrapolated (error O(h⁴)), at several h:
        // a small h loses to the round-off the trajectory amplifies (its sensitivities reach
        // 1e5), a large one to the truncation, and which h is best depends on the column; the
        // differences must converge to the exact column at one of them.
        let unit = if col < 2 {
            1.0
        } else {
            p.get(keys[col - 2]).unwrap()
        };
        let exact: Vec<f64> = d
            .iter()
            .map(|r| r[col])
            .chain(d_end.iter().map(|r| r[col]))
            .collect();
        let name = if col < 2 {
            ["theta0", "omega0"][col]
        } else {
            keys[col - 2].name()
        };
        // θ at the samples, then θ and ω at the end.
        for range in [0..t.len(), t.len()..t.len() + 2] {
            let big = exact[range.clone()]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let error = |h: f64| {
                let central = |h: f64| -> Vec<f64> {
                    let (a, b) = (run(h), run(-h));
                    a.iter()
                        .zip(&b)
                        .map(|(a, b)| (a - b) / (2.0 * h * unit))
                        .collect()
                };
                let (d1, d2) = (central(h), central(h / 2.0));
                range
                    .clone()
                    .map(|i| (exact[i] - (4.0 * d2[i] - d1[i]) / 3.0).abs())
                    .fold(0.0, f64::max)
                    / big
            };
            let mut best = f64::INFINITY;
            for h in [1e-4, 1e-3, 1e-5, 1e-6] {
                best = best.min(error(h));
                if best < 1e-7 {
                    break;
                }
            }
            assert!(
                big > 0.0 && best < 1e-7,
                "{model:?} {:?} ∂{}/∂{name}: error {best:.2e} of {big:.3e} at the best step",
                current.kind,
                if range.start == 0 {
                    "θ(t_i)"
                } else {
                    "end state"
                },
            );
        }
    }
}

/// The sensitivities with their rows as vectors (any number of directions).
#[allow(clippy::type_complexity)]
fn widen<const D: usize>(
    run: Option<(Vec<f64>, Vec<[f64; D]>, [f64; 2], [[f64; D]; 2])>,
) -> (Vec<f64>, Vec<Vec<f64>>, [f64; 2], [Vec<f64>; 2]) {
    let (theta, d, end, de) = run.expect("the trajectory stays finite");
    (
        theta,
        d.into_iter().map(|r| r.to_vec()).collect(),
        end,
        de.map(|r| r.to_vec()),
    )
}

/// The demo experiment (synthetic records of model charges made by Dormand–Prince with the
/// parameters of its truth.toml, quantised to 0.36°).
fn demo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/experiment-demo/experiment.toml")
}

/// A fit of `keys` on the first 5 s of two of the demo's records (chaotic sine 3.2 Hz 0.5 A and
/// square 1.3 Hz 0.3 A: 1000 samples each), from Table 1 unless `params` is given.
fn fit_demo(out: &Path, keys: &[Key], model: TorqueModel, params: Option<PathBuf>) -> FitReport {
    let spec = FitSpec {
        model: Some(model),
        params,
        records: Some(vec!["sine-3.2Hz-500mA".into(), "square-1.3Hz-300mA".into()]),
        seconds: Some(5.0),
        ..FitSpec::new(demo(), keys.to_vec())
    };
    run(&spec, &Dest::new(out), &Counter::default()).expect("the fit runs")
}

/// Keys whose truth lies outside the reported 95% interval or more than 2% off the estimate.
fn missed(rep: &FitReport, truth: &Params) -> Vec<&'static str> {
    rep.result
        .estimates
        .iter()
        .filter(|e| {
            let t = truth.get(e.key).unwrap();
            let inside = e.interval.is_some_and(|(lo, hi)| lo <= t && t <= hi);
            !(e.identified && inside && ((e.value - t) / t).abs() < 0.02)
        })
        .map(|e| e.key.name())
        .collect()
}

/// Invariant: from Table 1 (β, Mc, σ, ε 20–25% off), the demo's records give back the set that
/// made them: each of β, Mc, σ, ε within 2% and inside its reported 95% interval, the residuals
/// at the quantisation level, and a params.toml that `--params` reads back to the fitted set
/// (every other value the start's).
#[test]
fn fit_of_the_demo_experiment_recovers_its_truth_within_the_reported_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fit");
    let keys = [Key::Beta, Key::Mc, Key::Sigma, Key::Epsilon];
    let rep = fit_demo(&out, &keys, TorqueModel::Charges, None);
    let truth = demo_truth();
    assert!(rep.result.stop.converged(), "{:?}", rep.result.stop);
    assert!(
        missed(&rep, &truth).is_empty(),
        "missed {:?}: {:#?}",
        missed(&rep, &truth),
        rep.result.estimates
    );
    assert!(
        (0.9..1.1).contains(&rep.result.sigma_ratio),
        "residual sigma {} x noise",
        rep.result.sigma_ratio
    );
    assert_eq!(rep.synthetic.len(), 2);
    let back = Params::from_file(&out.join("params.toml")).unwrap();
    for e in &rep.result.estimates {
        assert_eq!(back.get(e.key), Some(e.value), "{}", e.key.name());
    }
    assert_eq!(back.j, Params::paper().j);
    for f in ["fit.json", "fit.csv", "fit.png", "meta.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

/// The same check fails a wrong fit: model fitted (its empirical torque law in place of the
/// charges') leaves residuals many times the quantisation, and a wrong fixed value (J 1.7% off,
/// not fitted) drags the fitted keys so that their intervals miss the truth.
#[test]
fn a_wrong_model_or_a_wrong_fixed_parameter_fails_the_recovery() {
    let dir = tempfile::tempdir().unwrap();
    let wrong = fit_demo(
        &dir.path().join("model"),
        &[Key::Beta, Key::Mc, Key::A, Key::B],
        TorqueModel::Fitted,
        None,
    );
    assert!(
        wrong.result.sigma_ratio > 5.0,
        "residual sigma {} x noise under the wrong model",
        wrong.result.sigma_ratio
    );
    let mut off = demo_truth();
    off.j *= 1.017;
    let path = dir.path().join("off.toml");
    std::fs::write(&path, off.to_toml("demo truth with J 1.7% off")).unwrap();
    let keys = [Key::Beta, Key::Mc, Key::Sigma, Key::Epsilon];
    let rep = fit_demo(
        &dir.path().join("j"),
        &keys,
        TorqueModel::Charges,
        Some(path),
    );
    assert!(
        missed(&rep, &demo_truth()).len() >= 2,
        "{:#?}",
        rep.result.estimates
    );
    assert!(rep.result.sigma_ratio > 1.5, "{}", rep.result.sigma_ratio);
}

/// Invariant: a free decay identifies β and Mc; asked for σ as well (the coil is off, σ moves
/// nothing) the fit is refused, naming σ.
#[test]
fn a_decay_identifies_damping_and_friction_and_refuses_sigma() {
    let truth = demo_truth();
    let decay = &records::recipes()[0];
    let rec = records::fit_record(&truth, TorqueModel::Charges, decay, 8.0);
    let start = Params::paper();
    let settings = FitSettings::default();
    let keys = [Key::Beta, Key::Mc];
    let r = fit(
        &start,
        TorqueModel::Charges,
        &keys,
        std::slice::from_ref(&rec),
        &settings,
        |_, _| true,
    )
    .expect("β and Mc are fitted");
    for e in &r.estimates {
        let t = truth.get(e.key).unwrap();
        let (lo, hi) = e.interval.expect("identified");
        assert!(
            lo <= t && t <= hi,
            "{}: {} not in {lo}..{hi}",
            e.key.name(),
            t
        );
    }
    let keys = [Key::Beta, Key::Mc, Key::Sigma];
    let e = fit(
        &start,
        TorqueModel::Charges,
        &keys,
        &[rec],
        &settings,
        |_, _| true,
    )
    .unwrap_err();
    assert!(
        matches!(&e, FitError::Unidentified { names, .. } if names.contains("sigma")),
        "{e}"
    );
}

/// The product's guarantees without the CLI: another product's folder is refused, and so are a
/// fit over the step limit, an experiment without trajectory records and segments too many for
/// the normal matrix, before anything is written.
#[test]
fn fit_refuses_another_products_folder_and_a_cost_over_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("other");
    magpend::io::outdir::claim(&other, "map", false)
        .unwrap()
        .finish()
        .unwrap();
    let spec = FitSpec {
        seconds: Some(2.0),
        records: Some(vec!["square-1.3Hz-300mA".into()]),
        ..FitSpec::new(demo(), vec![Key::Beta])
    };
    let e = run(&spec, &Dest::new(&other), &Counter::default()).unwrap_err();
    assert!(matches!(e, ProductError::Folder(_)), "{e}");
    let out = dir.path().join("out");
    let dest = Dest {
        max_steps: 1,
        ..Dest::new(&out)
    };
    let e = run(&spec, &dest, &Counter::default()).unwrap_err();
    assert!(matches!(e, ProductError::Cost(_)), "{e}");
    assert!(
        !out.exists(),
        "nothing is written before the cost is checked"
    );
    let e = run(
        &FitSpec {
            records: Some(vec!["upsweep-sine-1.1Hz".into()]),
            ..spec.clone()
        },
        &Dest::new(&out),
        &Counter::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no trajectory record"), "{e}");
    let mut tiny = spec.clone();
    tiny.settings.segment_seconds = 1e-4;
    let e = run(&tiny, &Dest::new(&out), &Counter::default()).unwrap_err();
    assert!(e.to_string().contains("segments of 0.0001 s"), "{e}");
    assert!(
        !out.exists(),
        "nothing is written before the spec is checked"
    );
}
