//! The fit benchmark: three synthetic records (a free decay from 0.9 rad, a sine-driven and a
//! square-driven record) of `SECONDS` s at 500 Hz, made by an adaptive Dormand–Prince integrator
//! (not the engine's RK4) from Table 1 with damping ×1.25, Coulomb friction ×0.8, σ ×1.08,
//! ε ×0.93, quantised to 0.36°; `fit --fit beta,Mc,sigma,epsilon` from Table 1 (25% off at most),
//! timed.
//!
//! ```text
//! cargo run --release --example fit_benchmark -- [SECONDS] [SEGMENT_S] [charges|fitted]
//! ```
//! (defaults 30 s, the default segment length, charges; model `fitted` fits beta, Mc, a, b with
//! a ×1.10, b ×0.95).

#[path = "../tests/fit_support/records.rs"]
mod records;

use magpend::experiment::fit::{fit, FitSettings};
use magpend::experiment::synth::demo_truth;
use magpend::model::{Key, Params, TorqueModel};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args.get(1).map_or(30.0, |s| s.parse().unwrap());
    let mut settings = FitSettings::default();
    if let Some(s) = args.get(2) {
        settings.segment_seconds = s.parse().unwrap();
    }
    let model = match args.get(3).map(String::as_str) {
        Some("fitted") => TorqueModel::Fitted,
        _ => TorqueModel::Charges,
    };
    let start = Params::paper();
    // Table 1 with β ×1.25, Mc ×0.8, σ ×1.08, ε ×0.93, a ×1.10, b ×0.95.
    let truth = demo_truth();
    let keys = match model {
        TorqueModel::Charges => [Key::Beta, Key::Mc, Key::Sigma, Key::Epsilon],
        TorqueModel::Fitted => [Key::Beta, Key::Mc, Key::A, Key::B],
    };
    let t0 = Instant::now();
    let records = records::records(&truth, model, seconds);
    let made = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let result = fit(&start, model, &keys, &records, &settings, |i, c| {
        eprintln!("  iteration {i}: cost {c:.6e}");
        true
    });
    let took = t1.elapsed().as_secs_f64();
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            println!("fit refused: {e}");
            return;
        }
    };
    println!(
        "{} records of {seconds} s at 500 Hz, model {}, segments of {} s: fit in {took:.2} s \
         ({} iterations, {} evaluations, {:.3e} RK4 steps, stop {}); records made in {made:.2} s",
        records.len(),
        model.name(),
        settings.segment_seconds,
        result.iterations,
        result.evaluations,
        result.steps as f64,
        result.stop.name()
    );
    println!("  σ̂/noise {:.4}", result.sigma_ratio);
    for e in &result.estimates {
        let t = truth.get(e.key).unwrap();
        let se = e.standard_error.unwrap_or(f64::NAN);
        let white = e.independent_error.unwrap_or(f64::NAN);
        println!(
            "  {:<8} start {:.5e} fit {:.5e} truth {:.5e}  error {:+.3}%  se {:.3}% (independent {:.3}%)  z {:+.2} ({:+.2})",
            e.key.name(),
            e.start,
            e.value,
            t,
            100.0 * (e.value / t - 1.0),
            100.0 * se / t,
            100.0 * white / t,
            (e.value - t) / se,
            (e.value - t) / white
        );
    }
    for r in &result.records {
        println!(
            "  {:<8} rms {:.3e} rad = {:.3} noise, max defect {:.1e} rad {:.1e} rad/s",
            r.name,
            r.rms,
            r.rms / r.noise,
            r.max_defect[0],
            r.max_defect[1]
        );
    }
    println!("  correlation {:.3}", result.correlation);
}
