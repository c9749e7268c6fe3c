//! Periodic orbits by Newton–shooting and their Floquet multipliers: the paper's Fig 6A orbit
//! (section 3.1), the mirror symmetry θ → −θ, the monodromy as the exact derivative of the
//! discrete map, the least-period check and the typed errors.

use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::{run_job, Counter};
use magpend::integrate::StepsPerPeriod;
use magpend::job::{Instance, Job, Plan};
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::orbit::monodromy::flow_with_derivatives;
use magpend::orbit::shooting::{settle, shoot_least};
use magpend::orbit::{flow, shoot, NewtonSettings, OrbitError, Parameter, Strobe};
use magpend::trajectory::{simulate, TrajectorySpec};

fn map(model: TorqueModel, kind: CurrentKind, f: f64, im: f64) -> Strobe {
    let current = Current {
        kind,
        amplitude: im,
        duty: 0.5,
    };
    let n = StepsPerPeriod::for_frequency(f, 2.5e-4, 400);
    Strobe::new(Params::paper(), model, current, f, n).unwrap()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Section 3.1, Fig 6A (charges, sine, 3.2 Hz, 0.2 A): Newton from the state after 300 periods
/// finds the symmetric period-2 orbit, quadratically; its Poincaré points are those of a
/// 2000-period simulation; it is stable, and its Floquet exponent is the map's Lyapunov exponent.
#[test]
fn sec3_1_fig6a_newton_finds_the_symmetric_period_2_orbit() {
    let m = map(TorqueModel::Charges, CurrentKind::Sine, 3.2, 0.2);
    let x300 = m.iterate([0.1, 0.0], 300).unwrap();
    let o = shoot(&m, x300, 2, &NewtonSettings::default()).unwrap();
    assert_eq!(o.period, 2);
    assert!(o.residual < 1e-11, "residual {}", o.residual);
    assert!(o.iterations() <= 8, "history {:?}", o.history);
    // Quadratic convergence: each residual below 1e-3 is followed by one below 100 r².
    for w in o.history.windows(2) {
        if w[0] < 1e-3 {
            assert!(
                w[1] <= 100.0 * w[0] * w[0] + 1e-13,
                "not quadratic: {:?}",
                o.history
            );
        }
    }
    // Symmetric: x1 = −x0, mean θ 0.
    let [x0, x1] = [o.points[0], o.points[1]];
    assert!(dist(x1, [-x0[0], -x0[1]]) < 1e-10, "{:?}", o.points);
    assert!(o.mean_theta.abs() < 1e-9, "mean θ {}", o.mean_theta);
    // The Poincaré points of a 2000-period simulation from the same initial condition.
    let tr = simulate(
        &Params::paper(),
        &TrajectorySpec {
            model: m.model,
            current: m.current,
            f: m.f,
            ic: [0.1, 0.0],
            transient_periods: 2000,
            periods: 2,
            n: m.n,
        },
    );
    let sim: Vec<[f64; 2]> = tr.poincare[..2].iter().map(|p| [p[1], p[2]]).collect();
    for p in &o.points {
        let d = sim
            .iter()
            .map(|q| dist(*p, *q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 1e-9,
            "Poincaré point {p:?} vs simulation {sim:?}: {d:.2e}"
        );
    }
    assert!(
        o.floquet.stable && o.floquet.max_abs < 1.0,
        "{:?}",
        o.floquet
    );
    // The engine's largest Lyapunov exponent at that cell (default plan).
    let job = Job {
        params: Params::paper(),
        model: m.model,
        current: m.current.kind,
        duty: 0.5,
        instances: vec![Instance {
            f: 3.2,
            amplitude: 0.2,
            ic: [0.1, 0.0],
        }],
    };
    let plan = Plan {
        lyapunov: true,
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, Some(1)).unwrap();
    let r = run_job(&engine, &job, &plan, &Counter::default()).unwrap()[0];
    let floquet = o.floquet.max_abs.ln() / (2.0 / 3.2);
    assert!(
        (floquet - r.lyapunov).abs() < 2e-3,
        "ln|μ|max/(2T) = {floquet} vs the map's λ = {}",
        r.lyapunov
    );
    eprintln!(
        "Fig 6A orbit: Newton {:?}, |μ|max {:.8}, ln|μ|/(2T) {floquet:.6} vs engine λ {:.6} 1/s",
        o.history, o.floquet.max_abs, r.lyapunov
    );
}

/// Invariant: g(θ) and the friction are odd, so (θ, ω) → (−θ, −ω) at the same phase maps orbits
/// to orbits with the same monodromy, for any current. The mirror of a one-sided orbit is the other
/// one-sided orbit; the mirror of the symmetric period-2 orbit's x0 is its x1 (its own shift by half
/// its period 2T). The half-period-shifted mirror of a one-sided orbit is *not* an orbit with the
/// sine current (the shift reverses the current's sign).
#[test]
fn mirror_of_an_orbit_is_an_orbit_with_the_same_multipliers() {
    let s = NewtonSettings::default();
    for (kind, im, guess) in [
        (CurrentKind::Sine, 0.8, [0.49103322611, -6.1563175196]),
        (CurrentKind::Square, 0.17, [-0.19621, 2.34153]),
    ] {
        let m = map(TorqueModel::Charges, kind, 3.2, im);
        let o = shoot(&m, guess, 1, &s).unwrap();
        assert!(
            o.mean_theta.abs() > 0.15,
            "one-sided: mean θ {}",
            o.mean_theta
        );
        let x = o.points[0];
        let mirror = shoot(&m, [-x[0], -x[1]], 1, &s).unwrap();
        assert!(
            mirror.history[0] < 1e-11,
            "the mirror is already an orbit: {:?}",
            mirror.history
        );
        assert!(dist(mirror.points[0], [-x[0], -x[1]]) < 1e-12);
        assert!((mirror.mean_theta + o.mean_theta).abs() < 1e-10);
        for (a, b) in o
            .floquet
            .multipliers
            .iter()
            .zip(&mirror.floquet.multipliers)
        {
            assert!(
                (a.re - b.re).abs() < 1e-10 && (a.im - b.im).abs() < 1e-10,
                "{kind:?}: {a:?} vs {b:?}"
            );
        }
        if kind == CurrentKind::Sine {
            let half = m.trajectory(x, 1, m.n.get() / 2)[1];
            let y = [-half[0], -half[1]];
            let py = m.iterate(y, 1).unwrap();
            assert!(
                dist(py, y) > 1e-2,
                "the half-period-shifted mirror is no orbit: {:.2e}",
                dist(py, y)
            );
        }
    }
    let m = map(TorqueModel::Charges, CurrentKind::Sine, 3.2, 0.2);
    let o = shoot(&m, [0.4838605627, -7.2672502087], 2, &s).unwrap();
    let (x0, x1) = (o.points[0], o.points[1]);
    assert!(dist([-x0[0], -x0[1]], x1) < 1e-10);
}

/// Orbits of both models and both currents the derivative checks run at: (model, current, f in Hz,
/// I_m in A, state).
const DERIVATIVE_CASES: [(TorqueModel, CurrentKind, f64, f64, [f64; 2]); 4] = [
    (
        TorqueModel::Charges,
        CurrentKind::Sine,
        3.2,
        0.8,
        [0.491, -6.156],
    ),
    (
        TorqueModel::Charges,
        CurrentKind::Square,
        3.2,
        0.17,
        [-0.196, 2.342],
    ),
    (
        TorqueModel::Fitted,
        CurrentKind::Sine,
        3.2,
        0.2,
        [0.3, -4.0],
    ),
    (
        TorqueModel::Fitted,
        CurrentKind::Square,
        2.0,
        0.5,
        [0.1, 1.0],
    ),
];

/// Invariant: the monodromy matrix and the parameter derivatives from the variational equations
/// are the derivatives of the discrete map P^p (central differences agree to 1e-6 relative), for
/// both models and both currents; ∂P/∂f is taken with N fixed.
#[test]
fn monodromy_and_parameter_derivatives_match_finite_differences() {
    for (model, kind, f, im, x) in DERIVATIVE_CASES {
        let m = map(model, kind, f, im);
        let p = 2;
        let fl = flow(&m, x, p).unwrap();
        let plain = m.iterate(x, p).unwrap();
        assert!(
            dist(plain, fl.x) < 1e-12,
            "state of the extended RK4: {:?} vs {:?}",
            fl.x,
            plain
        );
        let central = |plus: [f64; 2], minus: [f64; 2], h: f64| {
            [
                (plus[0] - minus[0]) / (2.0 * h),
                (plus[1] - minus[1]) / (2.0 * h),
            ]
        };
        let check = |name: &str, exact: [f64; 2], fd: [f64; 2]| {
            let err = dist(exact, fd) / dist(exact, [0.0; 2]).max(1e-300);
            assert!(
                err < 1e-6,
                "{model:?} {kind:?} {name}: exact {exact:?} vs FD {fd:?} ({err:.1e})"
            );
        };
        for (j, h) in [(0, 1e-6), (1, 1e-5)] {
            let mut a = x;
            let mut b = x;
            a[j] += h;
            b[j] -= h;
            let fd = central(m.iterate(a, p).unwrap(), m.iterate(b, p).unwrap(), h);
            check(&format!("column {j}"), [fl.m[(0, j)], fl.m[(1, j)]], fd);
        }
        for (axis, h, exact) in [(Parameter::Im, 1e-6, fl.d_im), (Parameter::F, 1e-6, fl.d_f)] {
            let v = m.get(axis);
            let fd = central(
                m.with(axis, v + h).iterate(x, p).unwrap(),
                m.with(axis, v - h).iterate(x, p).unwrap(),
                h,
            );
            check(axis.name(), exact, fd);
        }
    }
}

/// Invariant: the derivatives of M in (θ, ω, f, I_m) from the dual-number run are those of the
/// discrete map (central differences of `flow`'s M agree to 1e-5 relative), its M and state are
/// `flow`'s, and det M as the product of the steps' determinants equals det of M's entries where
/// those are small enough to give it (1e-11).
#[test]
fn monodromy_derivatives_from_dual_numbers_match_finite_differences() {
    for (model, kind, f, im, x) in DERIVATIVE_CASES {
        let m = map(model, kind, f, im);
        let p = 2;
        let fl = flow(&m, x, p).unwrap();
        let (fd_flow, dm, ddet) = flow_with_derivatives(&m, x, p).unwrap();
        assert!(dist(fd_flow.x, fl.x) < 1e-12);
        assert!((fd_flow.m - fl.m).norm() < 1e-9 * fl.m.norm());
        assert!(
            (fl.det - fl.m.determinant()).abs() < 1e-11 * (1.0 + fl.m.norm_squared()),
            "{model:?} {kind:?}: det {} vs {}",
            fl.det,
            fl.m.determinant()
        );
        let at = |j: usize, h: f64| {
            let (mut xs, mut ms) = (x, m.clone());
            match j {
                0 | 1 => xs[j] += h,
                2 => ms = m.with(Parameter::F, f + h),
                _ => ms = m.with(Parameter::Im, im + h),
            }
            flow(&ms, xs, p).unwrap()
        };
        for (j, h) in [(0, 1e-6), (1, 1e-5), (2, 1e-6), (3, 1e-6)] {
            let (a, b) = (at(j, h), at(j, -h));
            let fd = (a.m - b.m) / (2.0 * h);
            let err = (dm[j] - fd).norm() / dm[j].norm().max(1e-300);
            assert!(
                err < 1e-5,
                "{model:?} {kind:?} dM/du{j}: {} vs {fd} ({err:.1e})",
                dm[j]
            );
            let fd_det = (a.det - b.det) / (2.0 * h);
            assert!(
                (ddet[j] - fd_det).abs() < 1e-5 * (ddet[j].abs() + fl.det.abs()),
                "{model:?} {kind:?} d det/du{j}: {} vs {fd_det}",
                ddet[j]
            );
        }
    }
}

/// The least period is checked: the Fig 6A orbit asked for as period 4 is reported as period 2.
#[test]
fn a_period_2_orbit_is_not_reported_as_period_4() {
    let m = map(TorqueModel::Charges, CurrentKind::Sine, 3.2, 0.2);
    let s = NewtonSettings::default();
    let guess = [0.4838605627, -7.2672502087];
    match shoot(&m, guess, 4, &s) {
        Err(OrbitError::WrongPeriod {
            requested: 4,
            least: 2,
            ..
        }) => {}
        other => panic!("expected WrongPeriod 4 → 2, got {other:?}"),
    }
    let o = shoot_least(&m, guess, 4, &s).unwrap();
    assert_eq!(o.period, 2);
}

/// Bad input and failures give typed errors that say why.
#[test]
fn errors_say_why() {
    let p = Params::paper();
    let n = StepsPerPeriod::exact(400);
    let c = |kind| Current {
        kind,
        amplitude: 0.2,
        duty: 0.5,
    };
    let bad_f = Strobe::new(
        p.clone(),
        TorqueModel::Charges,
        c(CurrentKind::Sine),
        0.0,
        n,
    );
    assert!(
        matches!(bad_f, Err(OrbitError::Invalid(ref m)) if m.contains("f = 0")),
        "{bad_f:?}"
    );
    let dc = Strobe::new(p.clone(), TorqueModel::Charges, c(CurrentKind::Dc), 1.0, n);
    assert!(
        matches!(dc, Err(OrbitError::Invalid(ref m)) if m.contains("dc")),
        "{dc:?}"
    );
    let m = map(TorqueModel::Charges, CurrentKind::Sine, 3.2, 0.2);
    let s = NewtonSettings::default();
    assert!(matches!(
        shoot(&m, [0.1, 0.0], 0, &s),
        Err(OrbitError::Invalid(_))
    ));
    let far = shoot(&m, [60.0, 5000.0], 1, &s);
    assert!(
        matches!(
            far,
            Err(OrbitError::Diverged { .. } | OrbitError::NotConverged { .. })
        ),
        "{far:?}"
    );
    // Fig 7 (1.1 Hz, 0.55 A) with model fitted is chaotic (tests/engine.rs): no period up to 16
    // after the transient.
    let chaos = map(TorqueModel::Fitted, CurrentKind::Sine, 1.1, 0.55);
    let r = settle(&chaos, [0.1, 0.0], 100, None, 16);
    assert!(
        matches!(r, Err(OrbitError::NoPeriod { max: 16, .. })),
        "{r:?}"
    );
}

/// A folder that the `map` product owns (its marker, no files).
fn map_folder(dir: &std::path::Path) {
    magpend::io::outdir::claim(dir, "map", false)
        .unwrap()
        .finish()
        .unwrap();
}

/// An observer that asks every run to stop.
struct StopAtOnce;

impl magpend::observe::Observer for StopAtOnce {
    fn done(&self, _: u64, _: u64) {}

    fn stop_requested(&self) -> bool {
        true
    }
}

/// `orbit`'s library call keeps the folder rules and the cost limit without the CLI: another
/// product's folder and a foreign folder are refused before any work, a search over the step
/// limit or beyond the step counter is refused before the folder is even created.
#[test]
fn orbit_product_refuses_other_folders_and_costs_over_the_limit() {
    use magpend::products::driver::{Dest, ProductError};
    use magpend::products::orbit::{run, OrbitSpec};
    let tmp = tempfile::tempdir().unwrap();
    let quiet = Counter::default();
    let spec = OrbitSpec {
        transient: Some(300),
        ..OrbitSpec::default()
    };
    let owned = tmp.path().join("map");
    map_folder(&owned);
    let e = run(&spec, &Dest::new(&owned), &quiet).unwrap_err();
    assert!(
        matches!(e, ProductError::Folder(_)) && e.to_string().contains("holds a 'map' output"),
        "{e}"
    );
    let foreign = tmp.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let e = run(&spec, &Dest::new(&foreign), &quiet).unwrap_err();
    assert!(matches!(e, ProductError::Folder(_)), "{e}");
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);
    let out = tmp.path().join("o");
    let one = Dest {
        max_steps: 1,
        ..Dest::new(&out)
    };
    let e = run(&spec, &one, &quiet).unwrap_err();
    assert!(
        matches!(&e, ProductError::Invalid(m) if m.contains("above the limit of 1")),
        "{e}"
    );
    let huge_n = OrbitSpec {
        min_steps: u32::MAX,
        ..spec.clone()
    };
    let e = run(&huge_n, &Dest::new(&out), &quiet).unwrap_err();
    assert!(e.to_string().contains("N = 4294967294"), "{e}");
    let tiny_dt = OrbitSpec {
        dt_max: 1e-12,
        ..spec.clone()
    };
    let e = run(&tiny_dt, &Dest::new(&out), &quiet).unwrap_err();
    assert!(matches!(e, ProductError::Cost(_)), "{e}");
    assert!(!out.exists(), "nothing is written for a refused run");
    // A stop asked before the search leaves no folder behind.
    let e = run(&spec, &Dest::new(&out), &StopAtOnce).unwrap_err();
    assert!(matches!(e, ProductError::Interrupted { .. }), "{e}");
    assert!(!out.exists());
}

/// `continue`'s library call: another product's folder is refused, a branch over the step limit
/// and a largest step below the smallest are refused before any work, and a stop asked before the
/// first branch leaves nothing.
#[test]
fn continue_product_refuses_other_folders_costs_and_steps_that_cannot_step() {
    use magpend::products::continuation::{run, AxisRange, ContinueFrom, ContinueSpec};
    use magpend::products::driver::{Dest, ProductError};
    let tmp = tempfile::tempdir().unwrap();
    let quiet = Counter::default();
    let axis = AxisRange::new(Parameter::Im, 0.15, 0.25).unwrap();
    let spec = ContinueSpec {
        transient: Some(300),
        ..ContinueSpec::new(axis, ContinueFrom::Ic([0.1, 0.0]))
    };
    let owned = tmp.path().join("map");
    map_folder(&owned);
    let e = run(&spec, &Dest::new(&owned), &quiet).unwrap_err();
    assert!(matches!(e, ProductError::Folder(_)), "{e}");
    let out = tmp.path().join("c");
    let one = Dest {
        max_steps: 1,
        ..Dest::new(&out)
    };
    let e = run(&spec, &one, &quiet).unwrap_err();
    assert!(
        matches!(&e, ProductError::Invalid(m) if m.contains("above the limit of 1")),
        "{e}"
    );
    let many = ContinueSpec {
        settings: magpend::orbit::ContinuationSettings {
            max_points: u32::MAX as usize,
            ..spec.settings
        },
        ..spec.clone()
    };
    let e = run(&many, &Dest::new(&out), &quiet).unwrap_err();
    assert!(e.to_string().contains("4294967295 points"), "{e}");
    let stuck = ContinueSpec {
        settings: magpend::orbit::ContinuationSettings {
            ds_max: 1e-9,
            ..spec.settings
        },
        ..spec.clone()
    };
    let e = run(&stuck, &Dest::new(&out), &quiet).unwrap_err();
    assert!(
        matches!(&e, ProductError::Invalid(m) if m.contains("ds_max = 1e-9 is below the smallest step")),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written for a refused run");
    let e = run(&spec, &Dest::new(&out), &StopAtOnce).unwrap_err();
    assert!(matches!(e, ProductError::Interrupted { .. }), "{e}");
    assert!(!out.exists());
}
