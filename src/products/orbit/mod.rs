//! The `orbit` product: one periodic orbit by Newton–shooting, with its Floquet multipliers,
//! written as `orbit.json` and `phase.png` ([`run`]); `orbit.json` is read back by
//! [`read_orbit`] (a start of `continue`).
//!
//! The Newton products (`orbit`, `continue`, `curves`) integrate on the CPU f64 reference path
//! with Newton and continuation settings held in their specs, not through an engine and a
//! `Plan`; their cost is checked per unit of work ([`cost`]).

pub mod cost;
mod outputs;
mod read;

pub use outputs::{period_color, write_orbit};
pub use read::{read_orbit, validate_orbit};

use super::driver::{self, Dest, ProductError};
use crate::integrate::clock::{DEFAULT_DT_MAX, DEFAULT_MIN_STEPS};
use crate::model::{Current, CurrentKind, Params, TorqueModel};
use crate::observe::Observer;
use crate::orbit::shooting::{settle, shoot, MAX_PERIOD};
use crate::orbit::{NewtonSettings, Orbit, OrbitError, Strobe};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

impl From<OrbitError> for ProductError {
    /// An invalid input is the caller's ([`ProductError::Invalid`]); anything else (Newton did
    /// not converge, the orbit diverged, ...) is a failure that keeps its [`OrbitError`].
    fn from(e: OrbitError) -> Self {
        match e {
            OrbitError::Invalid(m) => ProductError::Invalid(m),
            e => ProductError::Failed(e.into()),
        }
    }
}

/// Where an orbit search starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrbitStart {
    /// An initial condition run for `transient` periods, then the period seen (or the given one).
    Ic {
        /// (θ0, ω0), rad and rad/s.
        ic: [f64; 2],
        /// Transient periods.
        transient: u64,
    },
    /// A point taken as a Poincaré point of the orbit (the period must be given).
    Guess([f64; 2]),
}

/// The largest period detected after a transient when none is given.
pub const DETECT_MAX_PERIOD: usize = 16;

/// The orbit of `map` from `start` with period `period` (detected after the transient when
/// `None`), by Newton–shooting with the least-period check.
pub fn find_orbit(
    map: &Strobe,
    start: &OrbitStart,
    period: Option<usize>,
    s: &NewtonSettings,
) -> Result<Orbit, OrbitError> {
    let (x, p) = match start {
        OrbitStart::Ic { ic, transient } => {
            settle(map, *ic, *transient, period, DETECT_MAX_PERIOD)?
        }
        OrbitStart::Guess(x) => {
            let p = period.ok_or_else(|| {
                OrbitError::Invalid(
                    "a guessed point needs its period: no transient runs to detect it".into(),
                )
            })?;
            (*x, p)
        }
    };
    shoot(map, x, p, s)
}

/// Periods of the orbit search from `start` with period `period` (or one detected up to
/// [`DETECT_MAX_PERIOD`]): the transient, the detection window, and Newton's flows (each
/// iteration's and its line search's) with the orbit's own integrations; with their terms.
pub fn search_periods(
    start: &OrbitStart,
    period: Option<usize>,
    s: &NewtonSettings,
) -> (u128, String) {
    let (transient, detect) = match start {
        OrbitStart::Ic { transient, .. } => (*transient as u128, period.is_none()),
        OrbitStart::Guess(_) => (0, false),
    };
    let detect = if detect {
        2 * DETECT_MAX_PERIOD as u128 + 1
    } else {
        0
    };
    let p = period.unwrap_or(DETECT_MAX_PERIOD) as u128;
    let newton = (2 * (s.max_iter as u128 + 1) + 4) * p;
    (
        transient + detect + newton,
        format!("a transient of {transient} periods, Newton over up to {newton} periods"),
    )
}

/// Refuses a duty with a current that has none (the duty is the square current's).
pub fn check_duty(current: CurrentKind, duty: f64) -> Result<(), ProductError> {
    if duty != 0.5 && current != CurrentKind::Square {
        return Err(ProductError::invalid(format!(
            "--duty {} applies to --current square only, not {}: expected no --duty with it",
            crate::io::text::num(duty),
            current.name()
        )));
    }
    Ok(())
}

/// Refuses a period outside 1..=[`MAX_PERIOD`].
pub fn check_period(name: &str, period: Option<usize>) -> Result<(), ProductError> {
    match period {
        Some(p) if p == 0 || p > MAX_PERIOD => Err(ProductError::invalid(format!(
            "{name} {p} is invalid: expected a whole number of forcing periods in 1..={MAX_PERIOD}"
        ))),
        _ => Ok(()),
    }
}

/// What `magpend orbit` computes: the physics, the point (f, I_m) and where Newton starts.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitSpec {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current (0.5 with the other currents).
    pub duty: f64,
    /// Largest RK4 step, s: N = max(`min_steps`, ⌈T/dt_max⌉), rounded up to even.
    pub dt_max: f64,
    /// Least steps per period.
    pub min_steps: u32,
    /// Forcing frequency, Hz.
    pub f: f64,
    /// Current amplitude, A.
    pub im: f64,
    /// Initial condition run for the transient (default (0.1, 0)); not with `guess`.
    pub ic: Option<[f64; 2]>,
    /// A point taken as Newton's guess directly (needs `period`; no transient).
    pub guess: Option<[f64; 2]>,
    /// The orbit's period in forcing periods (detected up to [`DETECT_MAX_PERIOD`] when absent).
    pub period: Option<usize>,
    /// Transient periods from `ic` (default: 100 s of simulated time, at least 100 periods).
    pub transient: Option<u64>,
    /// Newton's settings.
    pub newton: NewtonSettings,
    /// Most RK4 steps the search may take (estimated before it runs; see [`cost`]); the caller's
    /// `Dest::max_steps` holds too.
    pub max_steps: u64,
}

impl Default for OrbitSpec {
    /// `magpend orbit`'s defaults: Table 1, charges, sine, the period-2 orbit of Fig 6A's point
    /// (3.2 Hz, 0.2 A) from (0.1, 0).
    fn default() -> Self {
        OrbitSpec {
            params: Params::paper(),
            model: TorqueModel::Charges,
            current: CurrentKind::Sine,
            duty: 0.5,
            dt_max: DEFAULT_DT_MAX,
            min_steps: DEFAULT_MIN_STEPS,
            f: 3.2,
            im: 0.2,
            ic: None,
            guess: None,
            period: None,
            transient: None,
            newton: NewtonSettings::default(),
            max_steps: cost::DEFAULT_MAX_STEPS,
        }
    }
}

/// What `orbit` delivers.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitReport {
    /// The orbit.
    pub orbit: Orbit,
    /// Its search's start (with the transient used).
    pub start: OrbitStart,
    /// RK4 steps the search was estimated at (the cost checked).
    pub estimated_steps: u64,
}

/// The start of `spec`, checked: one of `ic` and `guess`, a guess with its period and without a
/// transient.
fn start_of(spec: &OrbitSpec) -> Result<OrbitStart, ProductError> {
    match (spec.ic, spec.guess) {
        (Some(_), Some(_)) => Err(ProductError::invalid(
            "--ic and --guess are two starts: expected one of them",
        )),
        (None, Some(x)) => {
            if spec.period.is_none() {
                return Err(ProductError::invalid("--guess needs --period P (the orbit's period in forcing periods): no transient runs to detect it"));
            }
            if let Some(t) = spec.transient {
                return Err(ProductError::invalid(format!(
                    "--transient {t} applies to a start from --ic, not to --guess (Newton starts at the guess): expected no --transient with --guess"
                )));
            }
            Ok(OrbitStart::Guess(x))
        }
        (ic, None) => Ok(OrbitStart::Ic {
            ic: ic.unwrap_or([0.1, 0.0]),
            transient: spec
                .transient
                .unwrap_or_else(|| super::trajectory::default_transient(spec.f)),
        }),
    }
}

/// Finds the orbit of `spec` and writes `orbit.json` and `phase.png` into `dest.dir`.
///
/// The shape of every product (see [`super::driver`]) without a `Plan` or an engine: Newton's
/// settings are in the spec and the integration is the CPU f64 reference path. In order: the
/// spec is checked (one start, a guess with its period and no transient, the duty, the physics);
/// the search's cost (its transient and Newton's flows, at N steps per period) is checked against
/// `spec.max_steps` and `dest.max_steps` (see [`cost`]); the folder is claimed as `orbit`; the orbit is found and
/// written.
pub fn run(
    spec: &OrbitSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
) -> Result<OrbitReport, ProductError> {
    let start = start_of(spec)?;
    check_period("--period", spec.period)?;
    check_duty(spec.current, spec.duty)?;
    spec.params
        .validate()
        .map_err(|e| ProductError::invalid(e.to_string()))?;
    let n = cost::steps_per_period(spec.f, spec.dt_max, spec.min_steps)?;
    let current = Current {
        kind: spec.current,
        amplitude: spec.im,
        duty: spec.duty,
    };
    let map = Strobe::new(spec.params.clone(), spec.model, current, spec.f, n)?;
    let (periods, terms) = search_periods(&start, spec.period, &spec.newton);
    let limit = spec.max_steps.min(dest.max_steps);
    let estimated_steps = cost::check("the orbit search", n, periods, &terms, limit)?;
    let settings = json!({
        "model": map.model,
        "current": map.current.kind,
        "duty": map.current.duty,
        "effective_duty": map.current.effective_duty(n.get()),
        "f_Hz": spec.f,
        "im_A": spec.im,
        "start": start,
        "period_given": spec.period,
        "steps_per_period": n.get(),
        "dt_max_s": spec.dt_max,
        "min_steps": spec.min_steps,
        "newton": spec.newton,
    });
    let out = driver::claim(dest, "orbit", &with_params(&settings, &spec.params))?;
    if observer.stop_requested() {
        return Err(ProductError::Interrupted {
            done: 0,
            total: 1,
            unit: "orbits",
        });
    }
    let orbit = find_orbit(&map, &start, spec.period, &spec.newton)?;
    observer.done(1, 0);
    write_orbit(dest.dir, &orbit, settings)?;
    out.finish()?;
    Ok(OrbitReport {
        orbit,
        start,
        estimated_steps,
    })
}

/// `settings` (an object) with the parameter set's values under `params` (what decides a run,
/// for its folder's marker).
pub fn with_params(settings: &Value, params: &Params) -> Value {
    let mut all = settings.clone();
    all["params"] = json!(params);
    all
}
