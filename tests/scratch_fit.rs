#[path = "fit_support/synthetic.rs"]
mod synthetic;
use magpend::experiment::fit::sensitivity::trajectory;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use synthetic::{make, Recipe};

#[test]
fn scratch_compare() {
    let p = Params::paper();
    for (kind, f, amp) in [(CurrentKind::Dc, None, 0.0), (CurrentKind::Sine, Some(3.2), 0.5), (CurrentKind::Square, Some(1.3), 0.3)] {
        let current = Current { kind, amplitude: amp, duty: 0.5 };
        let r = Recipe { name: "x", current, f, x0: [0.9, 0.0], t_first: 0.0, rate: 500.0, seconds: 10.0, jitter: 0.0 };
        let (t, _, exact) = make(&p, TorqueModel::Charges, &r, 1e-9);
        let (th, _) = trajectory(&p, TorqueModel::Charges, &current, f, 2.5e-4, [0.9, 0.0], &t).unwrap();
        let mut worst = (0.0f64, 0);
        for i in 0..t.len() { let e = (th[i]-exact[i]).abs(); if e > worst.0 { worst = (e, i); } }
        println!("{kind:?}: worst {:.3e} at t={} ({} vs {}), first {:?} {:?}", worst.0, t[worst.1], th[worst.1], exact[worst.1], &th[..3], &exact[..3]);
    }
}

#[test]
fn scratch_shooting() {
    use magpend::experiment::fit::{shooting::Shooting, start, FitSettings, FitRecord};
    use magpend::model::Key;
    let p = Params::paper();
    let current = Current { kind: CurrentKind::Dc, amplitude: 0.0, duty: 0.5 };
    let r = Recipe { name: "x", current, f: None, x0: [0.9, 0.0], t_first: 0.0, rate: 500.0, seconds: 10.0, jitter: 0.0 };
    let (t, q, exact) = make(&p, TorqueModel::Charges, &r, 2.0*std::f64::consts::PI/1000.0);
    let rec = FitRecord { name: "d".into(), t: t.clone(), theta: q, current, f: None, initial: None, quantum: 2.0*std::f64::consts::PI/1000.0 };
    let recs = vec![rec];
    let keys = [Key::Beta, Key::Mc];
    let s = FitSettings::default();
    let sh = Shooting::new(&p, TorqueModel::Charges, &keys, &recs, &s);
    let st = start::states(&sh);
    for (i, seg) in sh.segments.iter().enumerate() { println!("seg {i}: start {} steps {} samples {:?} state {:?}", seg.start, seg.steps, seg.samples, st[i]); }
    let z = sh.start_point(&st);
    let pr = sh.predict(z.as_slice()).unwrap();
    let mut worst = (0.0f64, 0);
    for i in 0..t.len() { let e = (pr.theta[0][i]-exact[i]).abs(); if e > worst.0 { worst = (e, i); } }
    println!("worst {:?} defects {:?}", worst, pr.defects);
    let lin = sh.linearise(z.as_slice()).unwrap();
    println!("cost {}", lin.cost);
}

#[test]
fn scratch_lm_decay() {
    use magpend::experiment::fit::{fit, FitSettings, FitRecord};
    use magpend::model::Key;
    let p = Params::paper();
    let kind = match std::env::var("KIND").as_deref() { Ok("sine") => CurrentKind::Sine, Ok("square") => CurrentKind::Square, _ => CurrentKind::Dc };
    let amp: f64 = std::env::var("AMP").map_or(0.0, |s| s.parse().unwrap());
    let f: f64 = std::env::var("F").map_or(3.2, |s| s.parse().unwrap());
    let current = Current { kind, amplitude: amp, duty: 0.5 };
    let f = if kind == CurrentKind::Dc { None } else { Some(f) };
    let r = Recipe { name: "x", current, f, x0: [0.3, -0.5], t_first: 1.0007, rate: 500.0, seconds: 10.0, jitter: 0.0 };
    let q = 2.0*std::f64::consts::PI/1000.0;
    let (t, th, _) = make(&p, TorqueModel::Charges, &r, q);
    let rec = FitRecord { name: "d".into(), t, theta: th, current, f, initial: None, quantum: q };
    let keys = [Key::Beta, Key::Mc];
    let res = fit(&p, TorqueModel::Charges, &keys, &[rec], &FitSettings::default(), |i, c| { println!("it {i} cost {c}"); i < 30 });
    match res { Ok(r) => println!("{:?} {:?} sig {}", r.estimates, r.stop, r.sigma_ratio), Err(e) => println!("{e}") }
}

#[test]
fn scratch_look() {
    let p = Params::paper();
    for (kind, f, amp) in [(CurrentKind::Sine, Some(3.2), 0.5), (CurrentKind::Sine, Some(3.2), 0.23), (CurrentKind::Square, Some(1.3), 0.3), (CurrentKind::Sine, Some(1.1), 0.55)] {
        let current = Current { kind, amplitude: amp, duty: 0.5 };
        let r = Recipe { name: "x", current, f, x0: [0.3, -0.5], t_first: 1.0007, rate: 500.0, seconds: 20.0, jitter: 0.0 };
        let (t, _, ex) = make(&p, TorqueModel::Charges, &r, 1e-9);
        let w: Vec<f64> = ex.windows(2).zip(t.windows(2)).map(|(a, b)| (a[1]-a[0])/(b[1]-b[0])).collect();
        let mx = ex.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mw = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let last: Vec<String> = ex.iter().step_by(250).map(|v| format!("{v:.2}")).collect();
        println!("{kind:?} {f:?} {amp}: max θ {mx:.3} max ω {mw:.2}  θ every 0.5 s {}", last.join(" "));
    }
}

#[test]
fn scratch_states() {
    use magpend::experiment::fit::start::local_cubic;
    let p = Params::paper();
    let q = 2.0*std::f64::consts::PI/1000.0;
    let current = Current { kind: CurrentKind::Sine, amplitude: 0.5, duty: 0.5 };
    let r = Recipe { name: "x", current, f: Some(3.2), x0: [0.3, -0.5], t_first: 1.0007, rate: 500.0, seconds: 20.0, jitter: 0.0 };
    let (t, qq, ex) = make(&p, TorqueModel::Charges, &r, q);
    let (t2, _, ex2) = make(&p, TorqueModel::Charges, &Recipe { rate: 20000.0, ..r.clone() }, q);
    for k in 0..10 {
        let t0 = 1.0007 + 2.0 * k as f64 + 0.0003;
        let a = local_cubic(&t, &qq, t0);
        let b = local_cubic(&t, &ex, t0);
        let c = local_cubic(&t2, &ex2, t0);
        println!("t0 {t0:.4}: quantised {:.4} {:.4}  exact500 {:.4} {:.4}  exact20k {:.5} {:.5}", a[0], a[1], b[0], b[1], c[0], c[1]);
    }
}
