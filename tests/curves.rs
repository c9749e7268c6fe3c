//! Bifurcation curves in the (f, I_m) plane (issue 13; the 3.2 Hz doublings and folds of section
//! 3.2, Fig 23): the same curve reached from a point found along I_m and from one found along f,
//! the mirror symmetry of one-sided orbits, independence of the step, codimension-two test
//! functions.

use magpend::integrate::StepsPerPeriod;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::observe::Counter;
use magpend::orbit::curve::command::{run_curves, CurvesRequest, CurvesStart};
use magpend::orbit::curve::inputs::{BifurcationEntry, BifurcationsFile};
use magpend::orbit::curve::{crossings, trace, Curve, CurveSettings, ParamBox, Seed};
use magpend::orbit::{
    continue_orbit, flow, shoot, Bifurcation, BifurcationKind, BranchSettings, Direction,
    Parameter, Strobe,
};

/// The one-sided period-1 orbit of charges/sine at 3.2 Hz, 0.8 A (tests/orbit.rs).
const ONE_SIDED: [f64; 2] = [0.49103322611, -6.1563175196];

fn map(f: f64, im: f64, n: StepsPerPeriod) -> Strobe {
    let current = Current {
        kind: CurrentKind::Sine,
        amplitude: im,
        duty: 0.5,
    };
    Strobe::new(Params::paper(), TorqueModel::Charges, current, f, n).unwrap()
}

/// N of the box f ≥ 3 Hz at dt_max (as `magpend curves` chooses it).
fn steps(dt_max: f64) -> StepsPerPeriod {
    StepsPerPeriod::for_frequency(3.0, dt_max, 200)
}

const BOX: ParamBox = ParamBox {
    f: (3.0, 3.4),
    im: (0.2, 0.5),
};

fn settings() -> CurveSettings {
    CurveSettings {
        max_points: 40,
        ..CurveSettings::default()
    }
}

/// The bifurcations of the one-sided period-1 branch (from `guess` at 3.2 Hz, 0.8 A) continued
/// along `axis` over `range` at the other parameter `fixed`.
fn bifurcations(
    guess: [f64; 2],
    axis: Parameter,
    fixed: f64,
    range: (f64, f64),
    n: StepsPerPeriod,
) -> Vec<Bifurcation> {
    let s = BranchSettings::default();
    let at = shoot(&map(3.2, 0.8, n), guess, 1, &s.newton).unwrap();
    // Walk the orbit down to 0.3 A at 3.2 Hz (between its two doublings), the start of both runs.
    let down = continue_orbit(&at, Parameter::Im, (0.3, 0.8), Direction::Down, &s).unwrap();
    let p = down.points.last().unwrap();
    assert!(
        (p.parameter - 0.3).abs() < 1e-12,
        "reached I_m = {}",
        p.parameter
    );
    let o = shoot(&map(3.2, 0.3, n), p.points[0], 1, &s.newton).unwrap();
    assert_eq!(
        o.map.get(axis.other()),
        fixed,
        "the runs start at f = 3.2 Hz, I_m = 0.3 A"
    );
    continue_orbit(&o, axis, range, Direction::Both, &s)
        .unwrap()
        .bifurcations
}

fn seed(b: &Bifurcation, axis: Parameter, fixed: f64, n: StepsPerPeriod) -> Seed {
    let (f, im) = match axis {
        Parameter::Im => (fixed, b.parameter),
        Parameter::F => (b.parameter, fixed),
    };
    Seed {
        kind: b.kind,
        period: b.period,
        map: map(f, im, n),
        state: b.points[0],
        fixed: axis.other(),
        origin: format!("{} {} = {}", b.kind.short(), axis.name(), b.parameter),
    }
}

/// I_m where `curve` crosses f = `f`, each crossing corrected onto the curve there.
fn im_at(curve: &Curve, f: f64) -> Vec<(f64, [f64; 2])> {
    crossings(curve, Parameter::F, f, &settings())
        .into_iter()
        .map(|r| {
            let p = r.unwrap();
            (p.im, [p.theta, p.omega])
        })
        .collect()
}

fn of_kind(list: &[Bifurcation], kind: BifurcationKind) -> Vec<&Bifurcation> {
    list.iter().filter(|b| b.kind == kind).collect()
}

/// Issue 13: the fold and the two period doublings of the one-sided period-1 orbit found along
/// I_m at 3.2 Hz (0.27088, 0.28354, 0.32932 A; README, Fig 23's branch) lie on the curves traced
/// from the points found along f at I_m = 0.3 A: the same curve reached from two directions
/// agrees to 1e-6 A (it does to ~1e-9).
#[test]
fn issue13_curves_from_f_seeds_pass_through_the_im_points_at_3_2_hz() {
    let n = steps(2.5e-4);
    let along_im = bifurcations(ONE_SIDED, Parameter::Im, 3.2, (0.25, 0.4), n);
    let along_f = bifurcations(ONE_SIDED, Parameter::F, 0.3, (3.0, 3.4), n);
    for kind in [BifurcationKind::Fold, BifurcationKind::PeriodDoubling] {
        let targets = of_kind(&along_im, kind);
        let starts = of_kind(&along_f, kind);
        assert!(
            !targets.is_empty() && !starts.is_empty(),
            "{kind:?}: {along_im:?}"
        );
        let mut matched = vec![false; targets.len()];
        for b in &starts {
            let c = trace(&seed(b, Parameter::F, 0.3, n), &BOX, &settings()).unwrap();
            assert_eq!(c.kind, kind);
            for (im, x) in im_at(&c, 3.2) {
                let Some(k) = targets.iter().position(|t| (t.parameter - im).abs() < 1e-3) else {
                    continue;
                };
                let t = targets[k];
                let d = (t.parameter - im).abs();
                eprintln!(
                    "{} from f = {:.8} Hz at 0.3 A reaches 3.2 Hz at I_m = {im:.10} A; along I_m: {:.10} A (|Δ| = {d:.2e})",
                    kind.short(),
                    b.parameter,
                    t.parameter
                );
                assert!(d < 1e-6, "{kind:?}: {im} vs {}", t.parameter);
                let y = t.points[0];
                assert!(
                    (x[0] - y[0]).abs() < 1e-5 && (x[1] - y[1]).abs() < 1e-4,
                    "{x:?} vs {y:?}"
                );
                matched[k] = true;
            }
        }
        assert!(
            matched.iter().all(|&m| m),
            "{kind:?}: every point along I_m is reached"
        );
    }
}

/// Mirror symmetry: g(θ) and the friction are odd, so (θ, ω) → (−θ, −ω) maps orbits to orbits
/// with the same multipliers (tests/orbit.rs). The period-doubling curves of the one-sided orbit
/// and of its mirror image, each seeded from its own continuation along I_m, coincide in
/// (f, I_m) with mirrored states.
#[test]
fn issue13_mirror_one_sided_orbits_have_the_same_curves() {
    let n = steps(2.5e-4);
    let mirror = [-ONE_SIDED[0], -ONE_SIDED[1]];
    let pd = |guess| {
        let list = bifurcations(guess, Parameter::Im, 3.2, (0.25, 0.4), n);
        let b = of_kind(&list, BifurcationKind::PeriodDoubling)[0].clone();
        trace(&seed(&b, Parameter::Im, 3.2, n), &BOX, &settings()).unwrap()
    };
    let (a, b) = (pd(ONE_SIDED), pd(mirror));
    assert!(a.points[0].theta * b.points[0].theta < 0.0, "two sides");
    for f in [3.05, 3.2, 3.35] {
        let (pa, pb) = (im_at(&a, f), im_at(&b, f));
        assert_eq!(pa.len(), pb.len());
        assert!(!pa.is_empty(), "the curve crosses f = {f}");
        for ((ia, xa), (ib, xb)) in pa.iter().zip(&pb) {
            assert!((ia - ib).abs() < 1e-9, "f = {f}: {ia} vs {ib}");
            assert!((xa[0] + xb[0]).abs() < 1e-8 && (xa[1] + xb[1]).abs() < 1e-7);
        }
    }
}

/// The curves do not depend on the step (1e-6 A when dt_max is halved, N doubled): they are
/// properties of the system, not of a map's grid or transients.
#[test]
fn issue13_curves_unchanged_when_dt_max_is_halved() {
    let (n1, n2) = (steps(2.5e-4), steps(1.25e-4));
    assert_eq!(2 * n1.get(), n2.get());
    let list = bifurcations(ONE_SIDED, Parameter::Im, 3.2, (0.25, 0.4), n1);
    for b in of_kind(&list, BifurcationKind::PeriodDoubling)
        .into_iter()
        .chain(of_kind(&list, BifurcationKind::Fold))
    {
        let c1 = trace(&seed(b, Parameter::Im, 3.2, n1), &BOX, &settings()).unwrap();
        let c2 = trace(&seed(b, Parameter::Im, 3.2, n2), &BOX, &settings()).unwrap();
        assert_eq!(c2.map.n, n2);
        for f in [3.05, 3.35] {
            let (p1, p2) = (im_at(&c1, f), im_at(&c2, f));
            assert_eq!(p1.len(), p2.len(), "f = {f}");
            for ((i1, _), (i2, _)) in p1.iter().zip(&p2) {
                eprintln!(
                    "{} at f = {f}: I_m {i1:.10} (N {}) vs {i2:.10} (N {}): {:.1e}",
                    b.kind.short(),
                    n1.get(),
                    n2.get(),
                    (i1 - i2).abs()
                );
                assert!(
                    (i1 - i2).abs() < 1e-6,
                    "{:?} at f = {f}: {i1} vs {i2}",
                    b.kind
                );
            }
        }
    }
}

/// The multipliers of P^p at `x` on `map`, recomputed at that point independently of the tracer:
/// from the variational equations ([`flow`]: the monodromy M and det M as the product of the
/// steps' determinants, eigenvalues from trace and det), and from central differences of P^p
/// itself (steps 1e-6 rad in θ and 1e-5 rad/s in ω, as tests/orbit.rs checks the variational
/// monodromy, independent of the variational code but only to about 1e-4 here); with
/// |P^p(x) − x|.
fn recomputed_multipliers(map: &Strobe, x: [f64; 2], p: usize) -> Recomputed {
    let fl = flow(map, x, p).expect("the point does not diverge");
    let residual = (fl.x[0] - x[0]).hypot(fl.x[1] - x[1]);
    let variational = roots(fl.m[(0, 0)] + fl.m[(1, 1)], fl.det);
    let mut m = [[0.0; 2]; 2];
    for (j, h) in [(0, 1e-6), (1, 1e-5)] {
        let (mut a, mut b) = (x, x);
        a[j] += h;
        b[j] -= h;
        let (pa, pb) = (map.iterate(a, p).unwrap(), map.iterate(b, p).unwrap());
        for i in 0..2 {
            m[i][j] = (pa[i] - pb[i]) / (2.0 * h);
        }
    }
    let differences = roots(m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
    Recomputed {
        variational,
        differences,
        residual,
    }
}

/// The multipliers recomputed at a curve point, as (re, im).
#[derive(Debug)]
struct Recomputed {
    variational: [(f64, f64); 2],
    differences: [(f64, f64); 2],
    residual: f64,
}

/// The roots of μ² − tr μ + det.
fn roots(tr: f64, det: f64) -> [(f64, f64); 2] {
    let half_tr = 0.5 * tr;
    let disc = half_tr * half_tr - det;
    if disc >= 0.0 {
        [(half_tr + disc.sqrt(), 0.0), (half_tr - disc.sqrt(), 0.0)]
    } else {
        [(half_tr, (-disc).sqrt()), (half_tr, -(-disc).sqrt())]
    }
}

/// The distance of the nearest of `mu` to `target` (on the real axis).
fn nearest(mu: &[(f64, f64); 2], target: f64) -> f64 {
    mu.iter()
        .map(|&(re, im)| (re - target).hypot(im))
        .fold(f64::INFINITY, f64::min)
}

/// Every point of a traced curve solves its equations: the period-p orbit with the critical
/// multiplier (−1 on a period-doubling curve, +1 on a fold curve), and the curve stays in its box
/// and ends on its edges here. The tracer's own multipliers are within 1e-8 of it; recomputed
/// at each point ([`recomputed_multipliers`]): P^p(x) = x to 1e-9, a multiplier from the
/// variational equations within 1e-6 of the critical one (the other critical value far from
/// both) and one from differences of P^p within 1e-3. Measured (this machine, 2026-12-18), on
/// 86 points: |μ ∓ 1| ≤ 8.0e-11 from the variational equations and ≤ 1.1e-4 by differences,
/// |P^p(x) − x| ≤ 4.3e-12. The bars: 1e-6, the issue's, 10⁴ times the measured and 25 times below
/// the smallest move of the critical multiplier at a point 1e-4 Hz off its curve (2.6e-5, up to
/// 9.6e-2); 1e-3 by differences, 9 times the measured; 1e-9 for the residual, over 200 times
/// the measured.
#[test]
fn issue13_traced_points_have_the_critical_multiplier() {
    let n = steps(2.5e-4);
    let list = bifurcations(ONE_SIDED, Parameter::Im, 3.2, (0.25, 0.4), n);
    let (mut worst_mu, mut worst_fd, mut worst_residual, mut points) = (0.0f64, 0.0f64, 0.0f64, 0);
    for b in of_kind(&list, BifurcationKind::PeriodDoubling)
        .into_iter()
        .chain(of_kind(&list, BifurcationKind::Fold))
    {
        let c = trace(&seed(b, Parameter::Im, 3.2, n), &BOX, &settings()).unwrap();
        let mu = if b.kind == BifurcationKind::Fold {
            1.0
        } else {
            -1.0
        };
        for p in &c.points {
            assert!(BOX.contains(p.f, p.im));
            let m = p.multipliers;
            let d = m
                .iter()
                .map(|x| (x.re - mu).hypot(x.im))
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-8, "{:?} at ({}, {}): {m:?}", b.kind, p.f, p.im);
            let again = recomputed_multipliers(&map(p.f, p.im, n), [p.theta, p.omega], b.period);
            let d = nearest(&again.variational, mu);
            let fd = nearest(&again.differences, mu);
            assert!(
                again.residual < 1e-9
                    && d < 1e-6
                    && fd < 1e-3
                    && nearest(&again.variational, -mu) > 0.1,
                "{:?} at ({}, {}): recomputed {again:?} (|μ − {mu}| = {d:.1e}, by differences \
                 {fd:.1e}); the tracer's {m:?}",
                b.kind,
                p.f,
                p.im
            );
            worst_mu = worst_mu.max(d);
            worst_fd = worst_fd.max(fd);
            worst_residual = worst_residual.max(again.residual);
            points += 1;
        }
        for e in &c.ends {
            assert!(e.starts_with("box:"), "{e}");
        }
    }
    eprintln!(
        "{points} curve points: recomputed |μ ∓ 1| ≤ {worst_mu:.1e} (by differences \
         {worst_fd:.1e}), |P^p(x) − x| ≤ {worst_residual:.1e}"
    );
    assert!(points > 0);
}

/// Seeds on one curve are merged: `curves --from` with the period doubling found along I_m at
/// 3.2 Hz, the one found along f at 0.3 A on the same curve, and the mirror image of the first
/// traces one curve with three seeds (the second merged, the third merged as the mirror).
#[test]
fn issue13_seeds_on_one_curve_are_merged() {
    let n = steps(2.5e-4);
    let along_im = bifurcations(ONE_SIDED, Parameter::Im, 3.2, (0.25, 0.4), n);
    let along_f = bifurcations(ONE_SIDED, Parameter::F, 0.3, (3.0, 3.4), n);
    let a = of_kind(&along_im, BifurcationKind::PeriodDoubling)[0];
    // The doubling along f on the same curve: the lower one (0.2835 A at 3.2 Hz, 3.13 Hz at 0.3 A).
    let b = of_kind(&along_f, BifurcationKind::PeriodDoubling)
        .into_iter()
        .min_by(|x, y| x.parameter.total_cmp(&y.parameter))
        .unwrap();
    assert!((a.parameter - 0.28354).abs() < 1e-4 && (b.parameter - 3.1308).abs() < 1e-3);
    let entry = |index, bif: &Bifurcation, axis: Parameter, state: [f64; 2]| {
        let (f, im) = match axis {
            Parameter::Im => (3.2, bif.parameter),
            Parameter::F => (bif.parameter, 0.3),
        };
        BifurcationEntry {
            index,
            kind: bif.kind,
            period: bif.period,
            f,
            im,
            axis,
            state,
            note: None,
        }
    };
    let x = a.points[0];
    let file = BifurcationsFile {
        path: "test".into(),
        params: Params::paper(),
        model: TorqueModel::Charges,
        current: CurrentKind::Sine,
        duty: 0.5,
        dt_max: Some(2.5e-4),
        min_steps: Some(200),
        entries: vec![
            entry(0, a, Parameter::Im, x),
            entry(1, b, Parameter::F, b.points[0]),
            entry(2, a, Parameter::Im, [-x[0], -x[1]]),
        ],
    };
    let req = CurvesRequest {
        start: CurvesStart::Bifurcations(Box::new(file)),
        kinds: vec![BifurcationKind::PeriodDoubling],
        bx: Some(BOX),
        dt_max: None,
        min_steps: None,
        settings: settings(),
        max_curves: 8,
    };
    let res = run_curves(&req, &Counter::default()).unwrap();
    assert_eq!(res.n, n);
    assert_eq!(res.curves.len(), 1, "{:?}", res.skipped);
    let seeds = &res.curves[0].seeds;
    assert_eq!(seeds.len(), 3);
    assert_eq!(
        seeds
            .iter()
            .map(|s| (s.traced, s.mirror))
            .collect::<Vec<_>>(),
        [(true, false), (false, false), (false, true)]
    );
}
