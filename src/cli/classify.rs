//! `magpend classify`: the period of a measured record, its strobe points and dominant
//! frequencies.

use super::parse;
use crate::observe::Counter;
use crate::products::classify::{self, ClassifySpec};
use crate::products::driver::Dest;
use crate::record::label_name;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend classify`.
#[derive(Args, Debug)]
pub struct ClassifyCmd {
    /// The record: CSV with `#` comment lines, a header `t,theta` (s, rad) or `t,counts`, an
    /// optional `i` column (A); t on the drive's clock, increasing, any sample rate.
    #[arg(value_name = "RECORD.csv")]
    record: PathBuf,
    /// The drive's frequency f, Hz: strobe points at t = n/f.
    #[arg(long = "f", value_name = "HZ", value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Encoder counts per revolution of a `t,counts` record (1000 for the paper's 0.36°).
    #[arg(long, value_name = "COUNTS", value_parser = parse::positive, allow_negative_numbers = true)]
    counts_per_rev: Option<f64>,
    /// The encoder's step of a `t,theta` record, rad (default: read off the lattice of the
    /// record's values, if they lie on one).
    #[arg(long, value_name = "RAD", value_parser = parse::positive, allow_negative_numbers = true)]
    resolution: Option<f64>,
    /// Seconds at the start of the record left out (a transient).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0, value_parser = parse::finite, allow_negative_numbers = true)]
    skip: f64,
    /// Half-width of the differentiator's window, s (default: max(3 sample intervals, 20 ms)).
    #[arg(long, value_name = "SECONDS", value_parser = parse::positive, allow_negative_numbers = true)]
    half_width: Option<f64>,
    /// Output directory: classify.json, strobe.csv, phase.png.
    #[arg(long, value_name = "DIR", default_value = "out-classify")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it.
    #[arg(long)]
    force: bool,
}

impl ClassifyCmd {
    /// Classifies the record and prints its period.
    pub fn run(&self) -> Result<()> {
        let spec = ClassifySpec {
            record: self.record.clone(),
            f: self.f,
            counts_per_rev: self.counts_per_rev,
            resolution: self.resolution,
            skip: self.skip,
            half_width: self.half_width,
        };
        let dest = Dest {
            force: self.force,
            ..Dest::new(&self.out)
        };
        let rep = classify::run(&spec, &dest, &Counter::default())?;
        let c = &rep.classification;
        if rep.synthetic {
            println!("record: SYNTHETIC (its comment lines say it was made, not measured)");
        }
        println!("period: {}", c.label);
        println!("label: {}", label_name(c.label));
        println!(
            "tolerance: theta {:.3e} rad, omega {:.3e} rad/s (5 sd of a strobe difference from noise {:.3e} rad; encoder step {})",
            c.tol.theta,
            c.tol.omega,
            c.noise,
            c.resolution.map_or("unknown".into(), |q| format!("{q:.4e} rad ({:?})", c.resolution_from).to_lowercase())
        );
        println!(
            "strobe points: {} (differentiator: local cubic over ±{} s)",
            c.strobe.len(),
            crate::io::text::num(c.fit.half_width)
        );
        let peaks: Vec<String> = rep
            .peaks
            .iter()
            .map(|p| format!("{:.4} Hz ({:.4} rad)", p.freq, p.amplitude))
            .collect();
        println!("dominant frequencies: {}", peaks.join(", "));
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
