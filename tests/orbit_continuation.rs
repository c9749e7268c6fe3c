//! Continuation of periodic orbits: the 3.2 Hz I_m branches behind every jump of the paper's sweep
//! (section 3.2, Figs 6b and 23), the square current's onset of one-sided motion (section 4,
//! Fig 19b), continuation in f with N fixed, Floquet multipliers of map cells and the exact
//! amplitude curve beside harmonic balance.

use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::{run_job, Counter};
use magpend::integrate::StepsPerPeriod;
use magpend::job::Plan;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::orbit::branch::steps_for_range;
use magpend::orbit::cells::{floquet_arrays, refine_cells, CellFloquet};
use magpend::orbit::exact::exact_curves;
use magpend::orbit::jumps::{contains, explain_all, sweep_branches, JumpKind, SweepTrace};
use magpend::orbit::shooting::{settle, shoot_least};
use magpend::orbit::{
    continue_orbit, shoot, BifurcationKind, BranchSettings, Direction, NewtonSettings, Parameter,
    Strobe,
};
use magpend::products::map::MapSpec;
use magpend::products::sweep::{compute, Direction as SweepDirection, SweepAxis, SweepSpec};

fn map(kind: CurrentKind, f: f64, im: f64) -> Strobe {
    let current = Current {
        kind,
        amplitude: im,
        duty: 0.5,
    };
    let n = StepsPerPeriod::for_frequency(f, 2.5e-4, 400);
    Strobe::new(Params::paper(), TorqueModel::Charges, current, f, n).unwrap()
}

fn sweep(
    kind: CurrentKind,
    direction: SweepDirection,
    values: Vec<f64>,
    ic: [f64; 2],
) -> SweepTrace {
    let base = magpend::job::Job {
        params: Params::paper(),
        model: TorqueModel::Charges,
        current: kind,
        duty: 0.5,
        instances: vec![],
    };
    let spec = SweepSpec {
        axis: SweepAxis::Im,
        values,
        fixed: vec![3.2],
        ic,
        direction,
    };
    let engine = CpuEngine::new(Precision::F64, None).unwrap();
    let res = compute(&engine, &base, &Plan::default(), &spec, &Counter::default()).unwrap();
    SweepTrace::from_sweep(&res, 0)
}

fn steps(from: f64, to: f64) -> Vec<f64> {
    let n = ((to - from) / 0.01).round() as usize;
    (0..=n).map(|k| from + 0.01 * k as f64).collect()
}

/// Section 3.2 (Figs 6b, 23): `sweep --axis im:0:2:201 --f 3.2 --direction both` jumps four times
/// (the README lists them). Each jump is re-run here from the full sweep's state one step before
/// (its `sweep.csv`, 10 digits), so these steps are the full sweep's up to the jump (after it, the
/// transient from the escaped state is chaotic and depends on those digits), and explained by continuing the orbit it
/// left: the up sweep leaves the rest state one step after the rest's period doubling (it sat on
/// the unstable rest, its state 1e-20 from it); the down sweep leaves the one-sided period-4 orbit
/// at its fold, the one-sided period-1 orbit 0.0007 A before its subcritical period doubling (still
/// stable, its basin vanishing), and the small symmetric period-2 orbit at its fold. Every periodic
/// sweep step lies on a stable part of a continued branch, with θm within 1e-4 rad.
#[test]
fn sec3_2_every_jump_of_the_3_2_hz_sweep_is_a_bifurcation_of_the_continued_branch() {
    let base = map(CurrentKind::Sine, 3.2, 0.0);
    let s = BranchSettings::default();
    let cases = [
        (
            SweepDirection::Up,
            steps(0.0, 0.02),
            [0.1, 0.0],
            (0.01, 0.02),
            JumpKind::PeriodDoubling,
        ),
        (
            SweepDirection::Down,
            steps(1.27, 1.30),
            [0.6544055529, -9.8894010172],
            (1.28, 1.27),
            JumpKind::Fold,
        ),
        (
            SweepDirection::Down,
            steps(0.33, 0.36),
            [0.3035259089, -4.2694029229],
            (0.34, 0.33),
            JumpKind::PeriodDoubling,
        ),
        (
            SweepDirection::Down,
            steps(0.0, 0.03),
            [0.1290737336, 1.1502456596],
            (0.01, 0.0),
            JumpKind::Fold,
        ),
    ];
    let mut found = Vec::new();
    for (dir, values, ic, (from, to), kind) in cases {
        let range = (values[0], values[values.len() - 1]);
        let trace = sweep(CurrentKind::Sine, dir, values, ic);
        let jumps = explain_all(&base, Parameter::Im, &trace, (0.0, 2.0), &s).unwrap();
        assert_eq!(jumps.len(), 1, "{jumps:#?}");
        let j = &jumps[0];
        assert!(
            (j.from - from).abs() < 1e-9 && (j.to - to).abs() < 1e-9,
            "{j:#?}"
        );
        assert_eq!(j.kind, kind, "{j:#?}");
        assert!(j.steps_away.unwrap() <= 1.0, "{j:#?}");
        eprintln!(
            "{} {} → {}: {:?} at {:?} ({})",
            j.sweep, j.from, j.to, j.kind, j.bifurcation, j.note
        );
        found.push(j.clone());
        // The stable parts of the continued branches pass through the sweep's points.
        let branches: Vec<_> = sweep_branches(
            &base,
            Parameter::Im,
            std::slice::from_ref(&trace),
            range,
            &s,
        )
        .into_iter()
        .map(Result::unwrap)
        .collect();
        for k in 0..trace.values.len() {
            let lam = trace.values[k];
            if trace.period[k] < 1 {
                continue;
            }
            let Ok(o) = shoot_least(
                &base.with(Parameter::Im, lam),
                trace.final_state[k],
                trace.period[k] as usize,
                &s.newton,
            ) else {
                panic!("Newton from the sweep's step at {lam} failed");
            };
            if !o.floquet.stable {
                assert!(
                    o.theta_m < 1e-9 && j.kind == JumpKind::PeriodDoubling,
                    "only the rest state is unstable under a sweep: {lam}"
                );
                continue;
            }
            assert!(
                branches.iter().any(|b| contains(b, &o, &s.newton)),
                "the step at {lam} lies on no branch"
            );
            assert!(
                (o.theta_m - trace.theta_m[k]).abs() < 1e-4,
                "θm at {lam}: orbit {} vs sweep {}",
                o.theta_m,
                trace.theta_m[k]
            );
        }
    }
    // The rest state's period doubling, located on its own branch, is the up jump's.
    let rest = shoot(&base.with(Parameter::Im, 0.005), [1e-3, 0.0], 1, &s.newton).unwrap();
    let b = continue_orbit(&rest, Parameter::Im, (0.0, 0.02), Direction::Up, &s).unwrap();
    let pd = &b.bifurcations[0];
    assert_eq!(pd.kind, BifurcationKind::PeriodDoubling);
    assert!(
        pd.bracket <= 1e-8 && pd.stable_before && !pd.stable_after,
        "{pd:#?}"
    );
    assert!((found[0].bifurcation.unwrap() - pd.parameter).abs() < 1e-8);
    // The one-sided period-1 orbit is still stable at 0.33 A, just above its period doubling.
    assert!(
        found[2].stable_at_to && found[2].bifurcation.unwrap() < 0.33,
        "{:#?}",
        found[2]
    );
}

/// Section 4 (Fig 19b): with the square current the pendulum rests up to 0.02 A and oscillates on
/// one side from 0.03 A (a sweep); the onset is the rest state's symmetry-breaking branch point
/// (a multiplier +1, no fold), where the continued one-sided branch ends; the period 2 seen at
/// 0.04 A lies between two period doublings of that branch.
#[test]
fn sec4_square_current_onset_is_a_branch_point_of_the_rest_state() {
    let s = BranchSettings::default();
    let base = map(CurrentKind::Square, 3.2, 0.005);
    let rest = shoot(&base, [1e-3, 0.0], 1, &s.newton).unwrap();
    assert!(rest.points[0][0].abs() < 1e-12);
    let b = continue_orbit(&rest, Parameter::Im, (0.005, 0.06), Direction::Up, &s).unwrap();
    let bp = &b.bifurcations[0];
    assert_eq!(bp.kind, BifurcationKind::BranchPoint, "{bp:#?}");
    assert!(
        bp.bracket <= 1e-8 && bp.stable_before && !bp.stable_after,
        "{bp:#?}"
    );
    let at = base.with(Parameter::Im, 0.1);
    let (x, p) = settle(&at, [0.1, 0.0], 320, None, 16).unwrap();
    let side = continue_orbit(
        &shoot(&at, x, p, &s.newton).unwrap(),
        Parameter::Im,
        (0.005, 0.1),
        Direction::Down,
        &s,
    )
    .unwrap();
    let end = side.bifurcations.last().unwrap();
    assert_eq!(
        end.kind,
        BifurcationKind::BranchPoint,
        "{:#?}",
        side.bifurcations
    );
    assert!(
        (end.parameter - bp.parameter).abs() < 1e-6,
        "{} vs {}",
        end.parameter,
        bp.parameter
    );
    let pds: Vec<f64> = side
        .bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::PeriodDoubling)
        .map(|b| b.parameter)
        .collect();
    assert!(
        pds.len() == 2 && pds.iter().all(|&l| l > 0.03 && l < 0.05),
        "{pds:?}"
    );
    let trace = sweep(
        CurrentKind::Square,
        SweepDirection::Independent,
        vec![0.02, 0.03, 0.04, 0.05, 0.06],
        [0.01, 0.0],
    );
    assert!(
        trace.theta_m[0] < 1e-6,
        "rest at 0.02 A: θm {}",
        trace.theta_m[0]
    );
    assert!(
        trace.theta_m[1..].iter().all(|&a| a > 1e-3),
        "{:?}",
        trace.theta_m
    );
    assert!(
        bp.parameter > 0.02 && bp.parameter < 0.03,
        "onset {}",
        bp.parameter
    );
    assert_eq!(
        trace.period[2], 2,
        "period 2 at 0.04 A between the doublings {pds:?}"
    );
    eprintln!("square onset: BP at {:.10} A, PDs {pds:?}", bp.parameter);
}

/// Continuation in f keeps N fixed (chosen at the range's lowest f, so dt ≤ dt_max throughout):
/// every point is an orbit of the map with that N, and N differs from the step rule's at 3.2 Hz
/// by an O(dt⁴) change of the Poincaré points only.
#[test]
fn continuation_in_f_keeps_n_fixed() {
    let s = BranchSettings::default();
    let n = steps_for_range(Parameter::F, (3.0, 3.4), 0.0, 2.5e-4, 400);
    assert_eq!(n.get(), 1334);
    assert!(n.step(3.0) <= 2.5e-4);
    let rule = map(CurrentKind::Sine, 3.2, 0.2);
    let guess = [0.4838605627, -7.2672502087];
    let o_rule = shoot(&rule, guess, 2, &s.newton).unwrap();
    let fixed = Strobe { n, ..rule.clone() };
    let o = shoot(&fixed, guess, 2, &s.newton).unwrap();
    let d = (o.points[0][0] - o_rule.points[0][0]).hypot(o.points[0][1] - o_rule.points[0][1]);
    assert!(d < 1e-8, "{:?} vs {:?}", o.points, o_rule.points);
    let b = continue_orbit(&o, Parameter::F, (3.0, 3.4), Direction::Both, &s).unwrap();
    assert_eq!(b.map.n, n);
    let [lo, hi] = [b.points[0].parameter, b.points.last().unwrap().parameter];
    assert!(
        lo.min(hi) <= 3.0 + 1e-12 && lo.max(hi) >= 3.4 - 1e-12,
        "{lo}..{hi}: {:?}",
        b.ends
    );
    for p in b.points.iter().step_by(5) {
        let again = shoot(
            &fixed.with(Parameter::F, p.parameter),
            p.points[0],
            2,
            &s.newton,
        )
        .unwrap();
        assert!(
            again.history[0] < 1e-9,
            "f = {}: {:?}",
            p.parameter,
            again.history
        );
    }
}

/// `map --floquet`: every periodic cell of a 3×3 map is refined by Newton from its final state (no
/// failures), and the engine's finite-window Lyapunov exponent of that cell is consistent with the
/// refined orbit's monodromy (between the log singular values of its power over the window).
#[test]
fn floquet_of_map_cells_matches_the_engines_lyapunov_exponents() {
    let job = MapSpec::builder()
        .f(3.0, 3.4, 3)
        .im(0.1, 0.4, 3)
        .build()
        .unwrap()
        .job();
    let plan = Plan {
        lyapunov: true,
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, None).unwrap();
    let records = run_job(&engine, &job, &plan, &Counter::default()).unwrap();
    let cells = refine_cells(&job, &plan, &records, &NewtonSettings::default());
    let arrays = floquet_arrays(&cells);
    assert_eq!(arrays.max_abs.len(), 9);
    assert_eq!(arrays.multipliers.len(), 36);
    assert_eq!(
        arrays.refined + arrays.not_periodic + arrays.failed.values().sum::<usize>(),
        9
    );
    let periodic = records
        .iter()
        .filter(|r| (1..=10).contains(&r.label))
        .count();
    assert!(
        arrays.failed.is_empty() && arrays.refined == periodic,
        "{cells:#?}"
    );
    assert!(arrays.refined >= 4, "{cells:#?}");
    let window = plan.samples as usize;
    for (i, c) in cells.iter().enumerate() {
        match c {
            CellFloquet::Refined {
                period, floquet, ..
            } => {
                assert!(floquet.stable, "cell {i}: {floquet:?}");
                assert!(window.is_multiple_of(*period), "cell {i}: period {period}");
                // The engine's λ is the tangent's mean log growth over the last `window` periods:
                // ln(|M^k v| / |v|) / (window T) with M the orbit's monodromy and k = window / p,
                // so it lies between the log singular values of M^k (a complex pair's finite-time
                // growth oscillates within that interval; ln|μ|max/(pT) lies in it too).
                let inst = &job.instances[i];
                let at = map(CurrentKind::Sine, inst.f, inst.amplitude);
                let o = shoot_least(
                    &at,
                    records[i].final_state,
                    *period,
                    &NewtonSettings::default(),
                )
                .unwrap();
                let m = nalgebra::Matrix2::from_fn(|r, c| o.monodromy[r][c]);
                let mk = m.pow((window / period) as u32);
                let sv = mk.singular_values();
                let time = window as f64 / inst.f;
                let (lo, hi) = (sv.min().ln() / time, sv.max().ln() / time);
                let exponent = floquet.max_abs.ln() * inst.f / *period as f64;
                let lam = records[i].lyapunov;
                assert!(
                    lam > lo - 1e-3
                        && lam < hi + 1e-3
                        && exponent >= lo - 1e-12
                        && exponent <= hi + 1e-12,
                    "cell {i}: λ {lam}, ln|μ|/(pT) {exponent}, singular-value bounds {lo}..{hi}"
                );
            }
            _ => assert!(arrays.max_abs[i].is_nan()),
        }
    }
}

/// `hb --exact` (Fig 6b): the exact amplitude curve from the Fig 6A initial condition, continued
/// in I_m at 3.2 Hz, passes through the Fig 6A orbit's θm.
#[test]
fn exact_amplitude_curve_passes_through_the_fig_6a_orbit() {
    let s = BranchSettings::default();
    let m = map(CurrentKind::Sine, 3.2, 0.2);
    // From (0.1, 0) the motion at 0.35 A is still chaotic after 300 periods: that seed fails, and
    // says so.
    let res = exact_curves(
        &m,
        &[(0.2, [0.1, 0.0]), (0.35, [0.1, 0.0])],
        (0.1, 0.4),
        300,
        &s,
    );
    assert_eq!(res.curves.len(), 1, "{:?}", res.failed);
    assert!(
        res.failed
            .iter()
            .all(|(im, e)| *im == 0.35 && e.kind() == "no-period"),
        "{:?}",
        res.failed
    );
    let c = &res.curves[0];
    assert_eq!(c.period, 2);
    let o = shoot(&m, [0.4838605627, -7.2672502087], 2, &s.newton).unwrap();
    let near = c
        .branch
        .points
        .iter()
        .min_by(|a, b| {
            (a.parameter - 0.2)
                .abs()
                .total_cmp(&(b.parameter - 0.2).abs())
        })
        .unwrap();
    let at = shoot(&m, near.points[0], 2, &s.newton).unwrap();
    assert!(
        (at.theta_m - o.theta_m).abs() < 1e-9,
        "{} vs {}",
        at.theta_m,
        o.theta_m
    );
    assert!(c
        .points
        .iter()
        .zip(&c.branch.points)
        .all(|(e, p)| e.stable == p.floquet.stable && e.im == p.parameter));
}

/// Feigenbaum's δ.
const FEIGENBAUM_DELTA: f64 = 4.669_201_609;

/// Whether each ratio of successive doubling intervals is closer to δ than the one before, and
/// the last within 1.5 of it (measured: 5.66, 0.99 away; the ratios of a cascade converge to δ
/// geometrically, so the next ones would be closer still).
fn approaches_feigenbaum(ratios: &[f64]) -> Result<(), String> {
    let gap: Vec<f64> = ratios
        .iter()
        .map(|r| (r - FEIGENBAUM_DELTA).abs())
        .collect();
    if !gap.windows(2).all(|w| w[1] < w[0]) {
        return Err(format!(
            "ratios {ratios:?} are not each closer to δ = {FEIGENBAUM_DELTA} than the last"
        ));
    }
    match gap.last() {
        Some(&g) if g < 1.5 => Ok(()),
        _ => Err(format!("the last of {ratios:?} is not within 1.5 of δ")),
    }
}

/// Branch switching along a period-doubling cascade (charges, sine, 5.5 Hz, where the map shows
/// period 4 next to period 8 and chaos at I_m ≈ 0.19 A): from the period-4 orbit at 0.15 A the
/// doublings P4→P8→P16→P32→P64→P128 are located on the branches switched to at each doubling.
/// The ratios of successive doubling intervals approach Feigenbaum's δ ≈ 4.669, each closer than
/// the one before (measured: 7.57, 7.21, 5.66; README; [`approaches_feigenbaum`]). A brute-force
/// sweep at 1e-4 A steps sees P4 up to 0.1860 A, P8 from 0.1861 A and no period ≤ 10 from 0.1899 A.
#[test]
fn period_doubling_cascade_at_5_5_hz_approaches_feigenbaum() {
    let s = BranchSettings::default();
    let m = map(CurrentKind::Sine, 5.5, 0.15);
    let (x, p) = settle(&m, [0.1, 0.0], 300, Some(4), 16).unwrap();
    let o = shoot(&m, x, p, &s.newton).unwrap();
    let c =
        magpend::orbit::switching::cascade(&o, Parameter::Im, (0.14, 0.1906), 1.0, 64, &s).unwrap();
    let d: Vec<(usize, f64)> = c
        .doublings
        .iter()
        .map(|d| (d.period, d.parameter))
        .collect();
    eprintln!(
        "cascade at 5.5 Hz: {d:?}, ratios {:?} ({})",
        c.ratios, c.end
    );
    assert_eq!(
        d.iter().map(|x| x.0).collect::<Vec<_>>(),
        vec![4, 8, 16, 32, 64],
        "{}",
        c.end
    );
    assert!(d.windows(2).all(|w| w[1].1 > w[0].1));
    assert!(
        d[0].1 > 0.1860 && d[0].1 < 0.1861 && d[1].1 > 0.1898 && d[1].1 < 0.1899,
        "{d:?}"
    );
    assert_eq!(c.ratios.len(), 3);
    approaches_feigenbaum(&c.ratios).unwrap();
    // Sequences that fall and end in (3.5, 6) but overshoot δ, or stall, must fail.
    for wrong in [[7.57, 4.7, 3.6], [7.57, 5.0, 4.0], [7.57, 7.21, 7.0]] {
        assert!(approaches_feigenbaum(&wrong).is_err(), "{wrong:?}");
    }
    assert!(
        c.branches
            .iter()
            .skip(1)
            .all(|b| b.points[0].floquet.stable),
        "each doubled branch is born stable"
    );
}
