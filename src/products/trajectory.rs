//! One trajectory as `magpend simulate` delivers it: the recorded window ([`crate::trajectory`]),
//! its spectrum and dominant peaks ([`compute`]), and its outputs ([`write_outputs`]):
//! `trajectory.csv`, `poincare.csv`, `phase.png`, `spectrum.png`, `meta.json`. [`run`] is the
//! whole product: checks, cost, folder claim, computation and outputs.

use super::driver::{self, Dest, ProductError};
use crate::analysis::spectrum::{amplitude_spectrum, dominant_peaks, Peak, Spectrum};
use crate::io;
use crate::model::{Current, CurrentKind, Params, TorqueModel};
use crate::observe::Observer;
use crate::render::plot::{write_png, Mark, XyFigure};
use crate::trajectory::{simulate, Trajectory, TrajectorySpec};
use plotters::style::RGBColor;
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// Simulated time the default transient covers, seconds: periodic orbits here contract at
/// 0.15–0.25 1/s, so about 100 s settle them to 1e-4 rad whatever f is.
pub const DEFAULT_TRANSIENT_SECONDS: f64 = 100.0;

/// Most RK4 steps one simulation may take (transient and window).
pub const MAX_STEPS: u64 = 4_000_000_000;

/// The default transient at forcing frequency `f`: enough periods for
/// [`DEFAULT_TRANSIENT_SECONDS`], at least 100.
pub fn default_transient(f: f64) -> u64 {
    ((DEFAULT_TRANSIENT_SECONDS * f).ceil() as u64).max(100)
}

/// What `magpend simulate` computes and records (the settings of its folder, too).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SimulateSpec {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current (0.5 for the others).
    pub duty: f64,
    /// Forcing frequency, Hz (for `dc`, the stroboscopic sampling frequency).
    pub f: f64,
    /// Current amplitude, A (for `dc`, the constant current).
    pub im: f64,
    /// Initial (θ, ω), rad and rad/s.
    pub ic: [f64; 2],
    /// Periods integrated before recording (`None`: [`default_transient`] at `f`).
    pub transient_periods: Option<u64>,
    /// Periods recorded.
    pub periods: u64,
    /// Largest RK4 step, s.
    pub dt_max: f64,
    /// Least steps per period.
    pub min_steps: u32,
    /// Rows per period written to `trajectory.csv` (every step when N is smaller).
    pub csv_rows_per_period: u32,
}

impl SimulateSpec {
    /// The defaults of `magpend simulate` at (`f`, `im`): Table 1, model charges, sine current,
    /// from (0.1, 0), the default transient, 100 periods recorded, the default step rule.
    pub fn new(f: f64, im: f64) -> Self {
        SimulateSpec {
            params: Params::paper(),
            model: TorqueModel::Charges,
            current: CurrentKind::Sine,
            duty: 0.5,
            f,
            im,
            ic: crate::job::DEFAULT_IC,
            transient_periods: None,
            periods: 100,
            dt_max: crate::integrate::clock::DEFAULT_DT_MAX,
            min_steps: crate::integrate::clock::DEFAULT_MIN_STEPS,
            csv_rows_per_period: 200,
        }
    }

    /// The trajectory to integrate, after the checks of [`run`] (duty, steps per period, periods
    /// recorded, [`MAX_STEPS`]).
    pub fn trajectory(&self) -> Result<TrajectorySpec, ProductError> {
        driver::check_duty(self.current, self.duty)?;
        let spec = TrajectorySpec {
            model: self.model,
            current: Current {
                kind: self.current,
                amplitude: self.im,
                duty: self.duty,
            },
            f: self.f,
            ic: self.ic,
            transient_periods: self
                .transient_periods
                .unwrap_or_else(|| default_transient(self.f)),
            periods: self.periods,
            n: driver::steps_per_period(self.f, self.dt_max, self.min_steps)?,
        };
        check(&spec)?;
        Ok(spec)
    }
}

/// Why a trajectory was not delivered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// Nothing would be recorded.
    #[error("{periods} periods record nothing: expected a whole number of periods >= 1")]
    NoPeriods {
        /// Periods asked for.
        periods: u64,
    },
    /// More steps than [`MAX_STEPS`].
    #[error("{steps} steps requested (N = {n} per period)")]
    TooLong {
        /// Steps in all.
        steps: u64,
        /// Steps per period.
        n: u32,
    },
    /// The state became non-finite.
    #[error("the trajectory diverged (non-finite state)")]
    Diverged,
}

impl From<TrajectoryError> for ProductError {
    fn from(e: TrajectoryError) -> Self {
        match e {
            TrajectoryError::NoPeriods { periods } => ProductError::invalid(format!(
                "--periods {periods} records nothing: expected a whole number of periods >= 1"
            )),
            TrajectoryError::TooLong { .. } => ProductError::invalid(format!(
                "{e}: reduce --transient/--periods or raise --dt-max"
            )),
            TrajectoryError::Diverged => ProductError::Failed(e.into()),
        }
    }
}

/// A computed trajectory with its spectrum.
#[derive(Clone, Debug)]
pub struct TrajectoryResult {
    /// The recorded window.
    pub trajectory: Trajectory,
    /// Amplitude spectrum of θ over the window.
    pub spectrum: Spectrum,
    /// Its dominant peaks (at least 5% of the largest, at most 6), strongest first.
    pub peaks: Vec<Peak>,
    /// Wall time of the integration, s.
    pub wall_s: f64,
}

impl TrajectoryResult {
    /// Instance-steps integrated (transient and window).
    pub fn steps(spec: &TrajectorySpec) -> u64 {
        // Saturating: a huge transient (e.g. at f = 1e308 Hz) must not wrap to a small count.
        (spec.n.get() as u64).saturating_mul(spec.transient_periods.saturating_add(spec.periods))
    }
}

/// Checks that `spec` records something within [`MAX_STEPS`].
pub fn check(spec: &TrajectorySpec) -> Result<(), TrajectoryError> {
    if spec.periods == 0 {
        return Err(TrajectoryError::NoPeriods {
            periods: spec.periods,
        });
    }
    let steps = TrajectoryResult::steps(spec);
    if steps > MAX_STEPS {
        return Err(TrajectoryError::TooLong {
            steps,
            n: spec.n.get(),
        });
    }
    Ok(())
}

/// Integrates `spec` (CPU f64) and takes the spectrum of θ over the recorded window.
pub fn compute(
    params: &Params,
    spec: &TrajectorySpec,
) -> Result<TrajectoryResult, TrajectoryError> {
    check(spec)?;
    let started = Instant::now();
    let trajectory = simulate(params, spec);
    if trajectory.diverged {
        return Err(TrajectoryError::Diverged);
    }
    let wall_s = started.elapsed().as_secs_f64();
    let spectrum = amplitude_spectrum(
        &trajectory.theta[..trajectory.theta.len() - 1],
        trajectory.dt,
    );
    let peaks = dominant_peaks(&spectrum, 0.05, 6);
    Ok(TrajectoryResult {
        trajectory,
        spectrum,
        peaks,
        wall_s,
    })
}

/// `magpend simulate`: checks `spec` ([`SimulateSpec::trajectory`]) and its cost against
/// `dest.max_steps`, claims `dest.dir` for `simulate`, integrates (CPU f64) and writes the outputs.
///
/// No plan and no engine: one trajectory is integrated step by step on the CPU f64 reference
/// path (its step rule is the spec's `dt_max` and `min_steps`), not classified by an engine.
pub fn run(
    spec: &SimulateSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<TrajectoryResult, ProductError> {
    let traj = spec.trajectory()?;
    let steps = TrajectoryResult::steps(&traj);
    driver::check_steps(steps, dest.max_steps)?;
    let out = driver::claim(dest, "simulate", &driver::settings_of(spec))?;
    let res = compute(&spec.params, &traj)?;
    observer.done(1, steps);
    write_outputs(dest.dir, spec, &traj, &res)?;
    out.finish()?;
    Ok(res)
}

/// Writes `trajectory.csv` (every `N / csv_rows_per_period`-th step), `poincare.csv`, `phase.png`,
/// `spectrum.png` and `meta.json` of a computed trajectory into `dir`.
pub fn write_outputs(
    dir: &Path,
    sim: &SimulateSpec,
    spec: &TrajectorySpec,
    res: &TrajectoryResult,
) -> anyhow::Result<()> {
    let params = &sim.params;
    let (tr, n) = (&res.trajectory, spec.n);
    let stride = (n.get() / sim.csv_rows_per_period).max(1) as usize;
    io::csv::write_table(
        &dir.join("trajectory.csv"),
        &["t_s", "theta_rad", "omega_rad_per_s", "current_A"],
        (0..tr.t.len())
            .step_by(stride)
            .map(|i| vec![tr.t[i], tr.theta[i], tr.omega[i], tr.current[i]]),
    )?;
    io::csv::write_table(
        &dir.join("poincare.csv"),
        &["t_s", "theta_rad", "omega_rad_per_s"],
        tr.poincare.iter().map(|p| p.to_vec()),
    )?;

    let f = spec.f;
    let im = spec.current.amplitude;
    let f_max = (6.0 * f).max(10.0).min(0.5 / tr.dt);
    let title = format!(
        "model {}, {} current, f = {} Hz, I_m = {} A",
        spec.model.name(),
        spec.current.kind.name(),
        f,
        im
    );
    let phase: Vec<(f64, f64)> = tr
        .theta
        .iter()
        .zip(&tr.omega)
        .map(|(&a, &b)| (a, b))
        .collect();
    let strobe: Vec<(f64, f64)> = tr.poincare.iter().map(|p| (p[1], p[2])).collect();
    write_png(
        &dir.join("phase.png"),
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
    let spectrum = &res.spectrum;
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
    let peak_pts: Vec<(f64, f64)> = res.peaks.iter().map(|p| (p.freq, p.amplitude)).collect();
    fig = fig.with(
        peak_pts,
        Mark::Dots(5),
        RGBColor(220, 30, 30),
        Some("dominant peaks"),
    );
    write_png(&dir.join("spectrum.png"), &fig)?;

    let last = tr.poincare.last().copied().unwrap_or([0.0; 3]);
    io::sidecar::write(
        &dir.join("meta.json"),
        params,
        json!({
            "command": "simulate",
            "settings": {
                "model": spec.model,
                "current": spec.current.kind,
                "duty": spec.current.duty,
                "effective_duty": spec.current.effective_duty(n.get()),
                "f_Hz": f,
                "im_A": im,
                "ic": {"theta0_rad": spec.ic[0], "omega0_rad_per_s": spec.ic[1]},
                "transient_periods": spec.transient_periods,
                "recorded_periods": spec.periods,
                "steps_per_period": n.get(),
                "dt_s": tr.dt,
                "dt_max_s": sim.dt_max,
                "min_steps": sim.min_steps,
                "csv_stride_steps": stride,
            },
            "results": {
                "dominant_peaks_Hz": res.peaks,
                "final_state": {"theta_rad": last[1], "omega_rad_per_s": last[2]},
                "spectral_resolution_Hz": spectrum.freq.get(1).copied().unwrap_or(0.0),
                "wall_time_s": res.wall_s,
                "instance_steps": TrajectoryResult::steps(spec),
            },
        }),
    )
}
