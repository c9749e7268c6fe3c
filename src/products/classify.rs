//! `magpend classify`: the period of a measured record (1–10, or 0 chaotic) as the engine would
//! decide it, with the tolerances the record's encoder and noise allow, its stroboscopic points
//! and dominant frequencies: `classify.json`, `strobe.csv`, `phase.png`.
//!
//! The method ([`crate::experiment::classify`]): θ̂ and ω̂ from a local least-squares cubic
//! (Savitzky–Golay generalised to uneven samples) over ±max(3 samples, 20 ms); strobe points at
//! t = n/f evaluated by the same fit; tolerances 5·√2 standard deviations of a strobe point from
//! the measured noise, at least one encoder step on θ. The spectrum: θ resampled evenly at the
//! median sample interval (linear interpolation), Hann-windowed FFT, peaks of at least 5% of
//! the largest.
//!
//! Integrates nothing: [`run`] takes no plan, no engine and has no cost to check.

use super::driver::{claim, Dest, ProductError};
use crate::analysis::spectrum::{amplitude_spectrum, dominant_peaks, Peak};
use crate::experiment::classify::{classify, Classification, NOISE_SIGMAS};
use crate::experiment::strobe::portrait;
use crate::experiment::Record;
use crate::io;
use crate::observe::Observer;
use crate::record::label_name;
use crate::render::plot::{write_png, Mark, XyFigure};
use plotters::style::RGBColor;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// The paper's colour of measured curves (brown).
pub const MEASURED: RGBColor = RGBColor(150, 75, 0);

/// What to classify.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ClassifySpec {
    /// The record (CSV).
    pub record: PathBuf,
    /// The drive's frequency f, Hz.
    pub f: f64,
    /// Encoder counts per revolution of a `t,counts` record.
    pub counts_per_rev: Option<f64>,
    /// The encoder's step of a `t,theta` record, rad (else read off the record's values).
    pub resolution: Option<f64>,
    /// Seconds at the record's start left out (a transient).
    pub skip: f64,
    /// The differentiator's half-width, s (default max(3 samples, 20 ms)).
    pub half_width: Option<f64>,
}

/// What `classify` found.
#[derive(Clone, Debug)]
pub struct ClassifyReport {
    /// The period, tolerances, strobe points and what decided them.
    pub classification: Classification,
    /// The dominant frequencies of θ, strongest first.
    pub peaks: Vec<Peak>,
    /// Whether the record declares itself synthetic.
    pub synthetic: bool,
    /// Wall time, s.
    pub wall_s: f64,
}

fn check(spec: &ClassifySpec) -> Result<(), ProductError> {
    let positive = |name: &str, v: f64, what: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ProductError::invalid(format!(
                "{name} {}: expected {what}",
                io::text::num(v)
            )))
        }
    };
    positive("--f", spec.f, "a frequency > 0 Hz")?;
    if !(spec.skip.is_finite() && spec.skip >= 0.0) {
        return Err(ProductError::invalid(format!(
            "--skip {}: expected a time >= 0 s",
            io::text::num(spec.skip)
        )));
    }
    if let Some(h) = spec.half_width {
        positive("--half-width", h, "a window half-width > 0 s")?;
    }
    if let Some(q) = spec.resolution {
        positive("--resolution", q, "the encoder's step, rad > 0")?;
        if spec.counts_per_rev.is_some() {
            return Err(ProductError::invalid(
                "--resolution with --counts-per-rev: expected one of them (counts per revolution give the step)",
            ));
        }
    }
    Ok(())
}

/// FNV-1a of `bytes`: a record's identity in the folder's settings (another record with the
/// same name is another run).
pub(crate) fn digest(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{h:016x}")
}

/// The dominant frequencies of θ from `from` on: resampled evenly at the median interval by
/// linear interpolation, Hann-windowed FFT, peaks ≥ 5% of the largest, at most 6.
pub fn dominant_frequencies(record: &Record, from: f64) -> Vec<Peak> {
    let dt = record.median_interval();
    let (t, th) = (&record.t, &record.theta);
    let end = t[t.len() - 1];
    let n = ((end - from) / dt).floor() as usize;
    let even: Vec<f64> = (0..n)
        .map(|k| {
            let s = from + k as f64 * dt;
            let j = t.partition_point(|&x| x <= s).clamp(1, t.len() - 1);
            let u = (s - t[j - 1]) / (t[j] - t[j - 1]);
            th[j - 1] + u * (th[j] - th[j - 1])
        })
        .collect();
    dominant_peaks(&amplitude_spectrum(&even, dt), 0.05, 6)
}

/// Classifies the record of `spec` and writes `classify.json`, `strobe.csv` and `phase.png`
/// into `dest`.
pub fn run(
    spec: &ClassifySpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<ClassifyReport, ProductError> {
    check(spec)?;
    let started = Instant::now();
    let bytes = std::fs::read(&spec.record).map_err(|e| {
        ProductError::invalid(format!(
            "{}: cannot read the record: {e}",
            spec.record.display()
        ))
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let source = spec.record.display().to_string();
    let mut record = Record::parse(&text, &source, spec.counts_per_rev)
        .map_err(|e| ProductError::invalid(e.to_string()))?;
    if spec.resolution.is_some() {
        record.resolution = spec.resolution;
    }
    let c = classify(&record, spec.f, spec.skip, spec.half_width)
        .map_err(|e| ProductError::invalid(e.to_string()))?;
    let mut settings = serde_json::to_value(spec).map_err(anyhow::Error::from)?;
    settings["record_digest"] = json!(digest(&bytes));
    let out = claim(dest, "classify", &settings)?;
    let peaks = dominant_frequencies(&record, record.t[0] + spec.skip);
    let report = ClassifyReport {
        synthetic: record.is_synthetic(),
        peaks,
        classification: c,
        wall_s: started.elapsed().as_secs_f64(),
    };
    write_outputs(spec, &record, &report, dest, settings)?;
    out.finish()?;
    observer.done(1, 0);
    Ok(report)
}

fn write_outputs(
    spec: &ClassifySpec,
    record: &Record,
    rep: &ClassifyReport,
    dest: &Dest<'_>,
    settings: serde_json::Value,
) -> Result<(), ProductError> {
    let c = &rep.classification;
    let dir = dest.dir;
    io::csv::write_table(
        &dir.join("strobe.csv"),
        &["t_s", "theta_rad", "omega_rad_per_s"],
        c.strobe_t
            .iter()
            .zip(&c.strobe)
            .map(|(t, p)| vec![*t, p[0], p[1]]),
    )?;
    let kind = if rep.synthetic {
        "SYNTHETIC record (not measured)"
    } else {
        "measured record"
    };
    let name = spec
        .record
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let from = record.t[0] + spec.skip;
    let curve: Vec<(f64, f64)> = portrait(record, &c.fit)
        .into_iter()
        .filter(|p| p[0] >= from)
        .map(|p| (p[1], p[2]))
        .collect();
    let fig = XyFigure::new(
        format!(
            "{kind} {name}: f = {} Hz, {}",
            io::text::num(spec.f),
            label_name(c.label)
        ),
        "θ (rad)",
        "dθ/dt (rad/s)",
    )
    .with(curve, Mark::Line(1), MEASURED, Some(kind))
    .with(
        c.strobe.iter().map(|p| (p[0], p[1])).collect(),
        Mark::Dots(4),
        RGBColor(220, 30, 30),
        Some("strobe points t = n/f"),
    );
    write_png(&dir.join("phase.png"), &fig)?;
    let json = json!({
        "tool": "magpend",
        "version": env!("CARGO_PKG_VERSION"),
        "command": "classify",
        "synthetic": rep.synthetic,
        "settings": settings,
        "method": {
            "differentiator": format!("local least-squares cubic (Savitzky-Golay on uneven samples) over t ± {} s: max(3 median intervals, 20 ms)", io::text::num(c.fit.half_width)),
            "strobe": "theta and omega of the same local cubic evaluated at t = n/f (every n with a full window after --skip)",
            "noise": "sigma = RMS residual of each sample against the cubic centred on it, corrected for leverage",
            "tolerance": format!("{NOISE_SIGMAS}·sqrt(2)·sigma·gain per coordinate (gain: the estimator's noise gain at a strobe point), at least one encoder step on theta and the engine's 1e-4 rad, 1e-3 rad/s"),
            "period": "the smallest p <= 10 with every strobe pair (x_n, x_n+p) within tolerance, else 0 (chaotic): the engine's test",
            "spectrum": "theta resampled evenly at the median interval (linear interpolation), Hann window, FFT; peaks >= 5% of the largest",
        },
        "results": {
            "period": c.label,
            "label": label_name(c.label),
            "tolerance": {"theta_rad": c.tol.theta, "omega_rad_per_s": c.tol.omega},
            "noise_rad": c.noise,
            "resolution_rad": c.resolution,
            "resolution_from": c.resolution_from,
            "strobe_sd": {"theta_rad": c.strobe_sd[0], "omega_rad_per_s": c.strobe_sd[1]},
            "strobe_points": c.strobe.len(),
            "half_width_s": c.fit.half_width,
            "theta_m_rad": c.theta_m,
            "mean_theta_rad": c.mean_theta,
            "dominant_frequencies": rep.peaks,
            "record": {
                "samples": record.len(),
                "span_s": record.span(),
                "median_interval_s": c.sample_interval,
            },
            "wall_time_s": rep.wall_s,
        },
    });
    let text = serde_json::to_string_pretty(&json).map_err(anyhow::Error::from)? + "\n";
    io::atomic::write_atomic(&dir.join("classify.json"), text.as_bytes())?;
    Ok(())
}
