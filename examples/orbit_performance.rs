//! Newton–shooting and continuation performance: Newton iterations to 1e-11 from transients and
//! from map cells, the wall time of a 500-point continuation (one serial run, and two at once on
//! two cores), and the cost of `map --floquet` relative to the map itself.
//!
//!     cargo run --release --example orbit_performance [MAP_CELLS_PER_SIDE]   # default 48

use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::{run_job, Counter};
use magpend::integrate::StepsPerPeriod;
use magpend::job::Plan;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::orbit::cells::{floquet_arrays, refine_cells, CellFloquet};
use magpend::orbit::shooting::settle;
use magpend::orbit::{
    continue_orbit, shoot, ContinuationSettings, Direction, NewtonSettings, Parameter, Strobe,
};
use magpend::products::map::MapSpec;
use std::collections::BTreeMap;
use std::time::Instant;

fn map(f: f64, im: f64) -> Strobe {
    let current = Current {
        kind: CurrentKind::Sine,
        amplitude: im,
        duty: 0.5,
    };
    let n = StepsPerPeriod::for_frequency(f, 2.5e-4, 400);
    Strobe::new(Params::paper(), TorqueModel::Charges, current, f, n).unwrap()
}

fn main() {
    let side: usize = std::env::args().nth(1).map_or(48, |s| s.parse().unwrap());
    let s = NewtonSettings::default();

    // 1. Newton from the state after a 100 s transient, 3.2 Hz, I_m = 0.1..2 A.
    let mut hist: BTreeMap<usize, usize> = BTreeMap::new();
    println!("Newton to 1e-11 from the state after 100 s (charges, sine, 3.2 Hz, IC (0.1, 0)):");
    for k in 1..=20 {
        let im = 0.1 * k as f64;
        let m = map(3.2, im);
        match settle(&m, [0.1, 0.0], 320, None, 16).and_then(|(x, p)| shoot(&m, x, p, &s)) {
            Ok(o) => {
                *hist.entry(o.iterations()).or_default() += 1;
                let h: Vec<String> = o.history.iter().map(|r| format!("{r:.1e}")).collect();
                println!(
                    "  I_m {im:.1} A: period {}, {} iterations: {}",
                    o.period,
                    o.iterations(),
                    h.join(" → ")
                );
            }
            Err(e) => println!("  I_m {im:.1} A: {e}"),
        }
    }
    println!("  iterations: count = {hist:?}");

    // 2. A 500-point continuation (the one-sided period-1 orbit at 3.2 Hz, from 0.8 A down through
    // its period doublings and fold, then along its unstable part).
    let o = shoot(&map(3.2, 0.8), [0.49103322611, -6.1563175196], 1, &s).unwrap();
    let settings = ContinuationSettings {
        max_points: 500,
        ..ContinuationSettings::default()
    };
    let t = Instant::now();
    let b = continue_orbit(&o, Parameter::Im, (0.0, 2.0), Direction::Down, &settings).unwrap();
    let one = t.elapsed().as_secs_f64();
    let iters: usize = b.points.iter().map(|p| p.newton).sum();
    println!(
        "500-point continuation: {} points, {} bifurcations, {:.2} s ({:.1} ms per point, {:.2} corrector iterations per point)",
        b.points.len(),
        b.bifurcations.len(),
        one,
        1e3 * one / b.points.len() as f64,
        iters as f64 / b.points.len() as f64
    );
    let t = Instant::now();
    let (x, y) = rayon::join(
        || continue_orbit(&o, Parameter::Im, (0.0, 2.0), Direction::Down, &settings).unwrap(),
        || continue_orbit(&o, Parameter::Im, (0.0, 2.0), Direction::Down, &settings).unwrap(),
    );
    println!(
        "two 500-point continuations at once: {:.2} s ({} + {} points)",
        t.elapsed().as_secs_f64(),
        x.points.len(),
        y.points.len()
    );

    // 3. map --floquet: refine every periodic cell of a map from its final state.
    let job = MapSpec::builder()
        .f(2.0, 4.0, side)
        .im(0.0, 2.0, side)
        .build()
        .unwrap()
        .job();
    let plan = Plan::default();
    let engine = CpuEngine::new(Precision::F64, None).unwrap();
    let t = Instant::now();
    let records = run_job(&engine, &job, &plan, &Counter::default()).unwrap();
    let map_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let cells = refine_cells(&job, &plan, &records, &s);
    let refine_s = t.elapsed().as_secs_f64();
    let a = floquet_arrays(&cells);
    let mut its: BTreeMap<usize, usize> = BTreeMap::new();
    for c in &cells {
        if let CellFloquet::Refined { newton, .. } = c {
            *its.entry(*newton).or_default() += 1;
        }
    }
    println!(
        "{side}x{side} map (charges, sine, f 2-4 Hz, I_m 0-2 A): map {map_s:.1} s, Floquet refinement {refine_s:.2} s (+{:.1}%); {} refined, {} not periodic, failed {:?}; Newton iterations: count = {its:?}",
        100.0 * refine_s / map_s,
        a.refined,
        a.not_periodic,
        a.failed
    );
}
