//! Identification of the rig's parameters (`magpend fit`): exact sensitivities against central
//! differences, recovery of known parameters from synthetic records made without the engine's
//! RK4, and the refusal of what the records cannot determine.

#[path = "fit_support/records.rs"]
mod records;

use magpend::experiment::fit::sensitivity::{trajectory, trajectory_with_sensitivities};
use magpend::model::{Current, CurrentKind, Key, Params, TorqueModel};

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
                        common.iter().copied().chain([Key::K, Key::Q, Key::R, Key::L]).collect(),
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
        12 => widen(trajectory_with_sensitivities::<14>(p, model, current, f, dt, keys, x0, t)),
        10 => widen(trajectory_with_sensitivities::<12>(p, model, current, f, dt, keys, x0, t)),
        2 => widen(trajectory_with_sensitivities::<4>(p, model, current, f, dt, keys, x0, t)),
        _ => unreachable!(),
    };
    let plain = trajectory(p, model, current, f, dt, x0, t).unwrap();
    assert!(plain.0.iter().zip(&theta).all(|(a, b)| (a - b).abs() < 1e-13));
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
        let unit = if col < 2 { 1.0 } else { p.get(keys[col - 2]).unwrap() };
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
            let big = exact[range.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let error = |h: f64| {
                let central = |h: f64| -> Vec<f64> {
                    let (a, b) = (run(h), run(-h));
                    a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h * unit)).collect()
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
                if range.start == 0 { "θ(t_i)" } else { "end state" },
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

