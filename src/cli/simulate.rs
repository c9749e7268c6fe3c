//! `magpend simulate`: one trajectory with its phase portrait, spectrum and stroboscopic points.

use super::common::{DynamicsArgs, ParamArgs};
use super::parse;
use crate::analysis::spectrum::{amplitude_spectrum, dominant_peaks};
use crate::io;
use crate::render::plot::{write_png, Mark, XyFigure};
use crate::trajectory::{simulate, TrajectorySpec};
use anyhow::{bail, Result};
use clap::Args;
use plotters::style::RGBColor;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Simulated time the default transient covers, seconds: periodic orbits here contract at
/// 0.15–0.25 1/s, so about 100 s settle them to 1e-4 rad whatever f is.
pub const DEFAULT_TRANSIENT_SECONDS: f64 = 100.0;

/// Arguments of `magpend simulate`.
#[derive(Args, Debug)]
pub struct SimulateCmd {
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Forcing frequency f, Hz (> 0).
    #[arg(long = "f", value_name = "HZ", default_value_t = 3.2, value_parser = parse::positive, allow_negative_numbers = true)]
    f: f64,
    /// Current amplitude I_m, amperes (for `--current dc`, the constant current).
    #[arg(long = "im", value_name = "AMPS", default_value_t = 0.2, value_parser = parse::finite, allow_negative_numbers = true)]
    im: f64,
    /// Initial condition THETA0,OMEGA0 in rad and rad/s (e.g. `--ic -0.3,0.5`).
    #[arg(long, value_name = "THETA0,OMEGA0", default_value = "0.1,0", value_parser = parse::ic, allow_hyphen_values = true)]
    ic: [f64; 2],
    /// Periods integrated before recording; default: enough periods for 100 s (at least 100).
    #[arg(long, value_name = "PERIODS", value_parser = parse::periods, allow_negative_numbers = true)]
    transient: Option<u64>,
    /// Periods recorded (the window of the CSV files, the figures and the spectrum).
    #[arg(long, value_name = "PERIODS", default_value_t = 100, value_parser = parse::periods, allow_negative_numbers = true)]
    periods: u64,
    /// Rows per period written to trajectory.csv (every step when N is smaller).
    #[arg(long, value_name = "ROWS", default_value_t = 200, value_parser = parse::count, allow_negative_numbers = true)]
    csv_rows_per_period: u32,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

impl SimulateCmd {
    /// Runs the simulation and writes the outputs.
    pub fn run(&self) -> Result<()> {
        let params = self.params.load()?;
        if self.periods == 0 {
            bail!("--periods 0 records nothing: expected a whole number of periods >= 1");
        }
        let transient = self
            .transient
            .unwrap_or_else(|| ((DEFAULT_TRANSIENT_SECONDS * self.f).ceil() as u64).max(100));
        let n = self.dynamics.steps(self.f);
        let spec = TrajectorySpec {
            model: self.dynamics.model,
            current: self.dynamics.current(self.im),
            f: self.f,
            ic: self.ic,
            transient,
            periods: self.periods,
            n,
        };
        let cells = n.get() as u64 * (transient + self.periods);
        if cells > 4_000_000_000 {
            bail!("{cells} steps requested (N = {} per period): reduce --transient/--periods or raise --dt-max", n.get());
        }
        io::atomic::prepare_dir(&self.out)?;
        let started = Instant::now();
        let tr = simulate(&params, &spec);
        if tr.diverged {
            bail!(
                "the trajectory diverged (non-finite state): check the parameter set and --dt-max"
            );
        }
        let wall = started.elapsed().as_secs_f64();

        let stride = (n.get() / self.csv_rows_per_period).max(1) as usize;
        io::csv::write_table(
            &self.out.join("trajectory.csv"),
            &["t_s", "theta_rad", "omega_rad_per_s", "current_A"],
            (0..tr.t.len())
                .step_by(stride)
                .map(|i| vec![tr.t[i], tr.theta[i], tr.omega[i], tr.current[i]]),
        )?;
        io::csv::write_table(
            &self.out.join("poincare.csv"),
            &["t_s", "theta_rad", "omega_rad_per_s"],
            tr.poincare.iter().map(|p| p.to_vec()),
        )?;

        let spectrum = amplitude_spectrum(&tr.theta[..tr.theta.len() - 1], tr.dt);
        let peaks = dominant_peaks(&spectrum, 0.05, 6);
        let f_max = (6.0 * self.f).max(10.0).min(0.5 / tr.dt);
        let title = format!(
            "model {}, {} current, f = {} Hz, I_m = {} A",
            spec.model.name(),
            spec.current.kind.name(),
            self.f,
            self.im
        );
        let phase: Vec<(f64, f64)> = tr
            .theta
            .iter()
            .zip(&tr.omega)
            .map(|(&a, &b)| (a, b))
            .collect();
        let strobe: Vec<(f64, f64)> = tr.poincare.iter().map(|p| (p[1], p[2])).collect();
        write_png(
            &self.out.join("phase.png"),
            &XyFigure::new(
                format!("Phase portrait: {title}"),
                "θ (rad)",
                "dθ/dt (rad/s)",
            )
            .with(
                phase,
                Mark::Line(1),
                RGBColor(20, 60, 160),
                Some("trajectory"),
            )
            .with(
                strobe,
                Mark::Dots(4),
                RGBColor(220, 30, 30),
                Some("stroboscopic points t = nT"),
            ),
        )?;
        let spec_pts: Vec<(f64, f64)> = spectrum
            .freq
            .iter()
            .zip(&spectrum.amplitude)
            .filter(|(f, _)| **f <= f_max)
            .map(|(&f, &a)| (f, a))
            .collect();
        let mut fig = XyFigure::new(
            format!("Spectrum of θ: {title}"),
            "frequency (Hz)",
            "amplitude of θ (rad)",
        )
        .with(spec_pts, Mark::Line(2), RGBColor(20, 60, 160), None);
        fig.x_range = Some((0.0, f_max));
        let peak_pts: Vec<(f64, f64)> = peaks.iter().map(|p| (p.freq, p.amplitude)).collect();
        fig = fig.with(
            peak_pts,
            Mark::Dots(5),
            RGBColor(220, 30, 30),
            Some("dominant peaks"),
        );
        write_png(&self.out.join("spectrum.png"), &fig)?;

        let last = tr.poincare.last().copied().unwrap_or([0.0; 3]);
        io::sidecar::write(
            &self.out.join("meta.json"),
            &params,
            json!({
                "command": "simulate",
                "settings": {
                    "model": spec.model,
                    "current": spec.current.kind,
                    "duty": spec.current.duty,
                    "effective_duty": spec.current.effective_duty(n.get()),
                    "f_Hz": self.f,
                    "im_A": self.im,
                    "ic": {"theta0_rad": self.ic[0], "omega0_rad_per_s": self.ic[1]},
                    "transient_periods": transient,
                    "recorded_periods": self.periods,
                    "steps_per_period": n.get(),
                    "dt_s": tr.dt,
                    "dt_max_s": self.dynamics.dt_max,
                    "min_steps": self.dynamics.min_steps,
                    "csv_stride_steps": stride,
                },
                "results": {
                    "dominant_peaks_Hz": peaks,
                    "final_state": {"theta_rad": last[1], "omega_rad_per_s": last[2]},
                    "spectral_resolution_Hz": spectrum.freq.get(1).copied().unwrap_or(0.0),
                    "wall_time_s": wall,
                    "instance_steps": cells,
                },
            }),
        )?;

        let list: Vec<String> = peaks
            .iter()
            .map(|p| format!("{:.4} Hz ({:.4} rad)", p.freq, p.amplitude))
            .collect();
        println!("dominant peaks: {}", list.join(", "));
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
