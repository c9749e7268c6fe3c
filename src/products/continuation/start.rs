//! From a [`ContinueSpec`] to a request: the flags that the start ignores refused, the start file
//! read (an orbit.json or a sweep folder, and the overlay sweep), its physics and fixed value
//! checked against the run's, N chosen, and the cost estimated.

use super::super::driver::ProductError;
use super::super::orbit::{
    check_duty, check_period, cost, search_periods, with_params, OrbitStart,
};
use super::super::sweep::{read_sweep, SweepDir};
use super::compute::{ContinueRequest, ContinueStart};
use super::outputs::ContinueSettings;
use super::{ContinueFrom, ContinueSpec};
use crate::model::{Current, CurrentKind, Params, TorqueModel};
use crate::orbit::branch::steps_for_range;
use crate::orbit::shooting::MAX_PERIOD;
use crate::orbit::{Direction, Orbit, Parameter, Strobe};
use serde_json::{json, Value};

/// Default fixed frequency of an I_m continuation, Hz.
pub const DEFAULT_F: f64 = 3.2;
/// Default fixed amplitude of an f continuation, A.
pub const DEFAULT_IM: f64 = 0.2;

/// A checked spec: the request, the overlay sweep, and what its cost and claim need.
pub(super) struct Resolved {
    /// The request.
    pub req: ContinueRequest,
    /// The sweep drawn over the figure.
    pub overlay: Option<SweepDir>,
    /// The largest period of a branch of the run (the start's, or the switching limit).
    period: usize,
    /// The start's period search, if the start is an initial condition.
    search: Option<(OrbitStart, Option<usize>)>,
    /// What the start decides beyond the recorded settings (start value, period, transient).
    start_settings: Value,
}

impl Resolved {
    /// Refuses a start's search or a branch above `max_steps` RK4 steps.
    pub fn check_cost(&self, max_steps: u64) -> Result<(), ProductError> {
        let n = self.req.map.n;
        if let Some((start, period)) = &self.search {
            let (periods, terms) = search_periods(start, *period, &self.req.settings.newton);
            cost::check("the start's orbit search", n, periods, &terms, max_steps)?;
        }
        let directions = match self.req.direction {
            Direction::Both => 2,
            _ if matches!(self.req.start, ContinueStart::Sweep(_)) => 2,
            _ => 1,
        };
        let (periods, terms) =
            cost::continuation_periods(directions, &self.req.settings, self.period);
        cost::check("a branch", n, periods, &terms, max_steps)?;
        Ok(())
    }

    /// What decides the run, for its folder's marker: the recorded settings, the parameter set and
    /// the start's own settings.
    pub fn claim_settings(&self, settings: &ContinueSettings) -> Value {
        let mut all = with_params(&json!(settings), &self.req.map.params);
        all["start"] = self.start_settings.clone();
        all
    }
}

/// The physics a start file holds.
struct Physics<'a> {
    params: &'a Params,
    model: TorqueModel,
    current: CurrentKind,
    duty: f64,
}

/// The first difference of two parameter sets, `key: a vs b`.
fn params_difference(a: &Params, b: &Params) -> String {
    crate::io::checkpoint::first_difference(&json!(a), &json!(b), "")
        .unwrap_or_else(|| "they differ".into())
}

/// Refuses a start file (`what`, e.g. `orbit.json` or `--from DIR`) whose model, current or
/// duty differs from the run's, or whose parameter set differs from `params` (the run's, when
/// given), naming the difference.
fn same_physics(
    what: &str,
    held: &str,
    file: &Physics<'_>,
    spec: &ContinueSpec,
    params: Option<&Params>,
) -> Result<(), ProductError> {
    if let Some(p) = params.filter(|p| *p != file.params) {
        return Err(ProductError::invalid(format!(
            "--params differs from the parameter set in {what} ({}, the file's vs --params): leave it out to use the {held}'s",
            params_difference(file.params, p)
        )));
    }
    if file.model != spec.model || file.current != spec.current || file.duty != spec.duty {
        return Err(ProductError::invalid(format!(
            "{what} holds a {} {held} with a {} current (duty {}): pass --model {} --current {} --duty {}",
            file.model.name(),
            file.current.name(),
            file.duty,
            file.model.name(),
            file.current.name(),
            file.duty
        )));
    }
    Ok(())
}

/// Refuses a sweep (`what`) along another axis or at another fixed value than the run's.
fn same_axis(what: &str, sw: &SweepDir, axis: Parameter, fixed: f64) -> Result<(), ProductError> {
    if sw.axis != axis || sw.fixed.first() != Some(&fixed) {
        return Err(ProductError::invalid(format!(
            "{what}: the sweep runs along {} at {} = {:?} {}, not along {} at {fixed} as this run",
            sw.axis.name(),
            sw.axis.other().name(),
            sw.fixed,
            sw.axis.other().unit(),
            axis.name()
        )));
    }
    Ok(())
}

/// Refuses a flag that only an initial-condition start uses.
fn ic_only(spec: &ContinueSpec) -> Result<(), ProductError> {
    if matches!(spec.from, ContinueFrom::Ic(_)) {
        return Ok(());
    }
    let given = [
        ("--start", spec.start.map(|v| v.to_string())),
        ("--period", spec.period.map(|v| v.to_string())),
        ("--transient", spec.transient.map(|v| v.to_string())),
    ];
    match given.into_iter().find_map(|(k, v)| v.map(|v| (k, v))) {
        Some((flag, v)) => Err(ProductError::invalid(format!(
            "{flag} {v} applies to a THETA0,OMEGA0 start only, not to --from {}: expected no {flag} with it",
            spec.from.text()
        ))),
        None => Ok(()),
    }
}

/// Checks `spec` and builds its request (see the module documentation).
pub(super) fn resolve(spec: &ContinueSpec) -> Result<Resolved, ProductError> {
    let ax = spec.axis;
    let range = (ax.min, ax.max);
    super::AxisRange::new(ax.axis, ax.min, ax.max).map_err(ProductError::Invalid)?;
    match (ax.axis, spec.f, spec.im) {
        (Parameter::Im, _, Some(im)) => return Err(ProductError::invalid(format!("--im {im} conflicts with --axis im:...: expected --f for the fixed frequency of an I_m continuation"))),
        (Parameter::F, Some(f), _) => return Err(ProductError::invalid(format!("--f {f} conflicts with --axis f:...: expected --im for the fixed amplitude of an f continuation"))),
        _ => {}
    }
    ic_only(spec)?;
    check_duty(spec.current, spec.duty)?;
    check_period("--period", spec.period)?;
    if spec.switch_pd > MAX_PERIOD {
        return Err(ProductError::invalid(format!(
            "--switch-pd {} is above the largest period {MAX_PERIOD}: expected at most {MAX_PERIOD}",
            spec.switch_pd
        )));
    }
    spec.settings.validate()?;
    if let Some(p) = &spec.params {
        p.validate()
            .map_err(|e| ProductError::invalid(e.to_string()))?;
    }
    let from_text = spec.from.text();
    let orbit: Option<Orbit> = match &spec.from {
        ContinueFrom::Orbit(path) => Some(
            super::super::orbit::read_orbit(path)
                .map_err(|e| ProductError::invalid(format!("{e:#}")))?,
        ),
        _ => None,
    };
    let read = |dir: &std::path::Path| {
        read_sweep(dir).map_err(|e| ProductError::invalid(format!("{e:#}")))
    };
    let sweep_dir = match &spec.from {
        ContinueFrom::Sweep(dir) => Some(read(dir)?),
        _ => None,
    };
    let overlay = spec.overlay_sweep.as_deref().map(read).transpose()?;
    // The fixed parameter: given, else the orbit's or the sweep's, else the default.
    let file_fixed = orbit
        .as_ref()
        .map(|o| o.map.get(ax.axis.other()))
        .or_else(|| sweep_dir.as_ref().and_then(|s| s.fixed.first().copied()));
    let given = match ax.axis {
        Parameter::Im => spec.f,
        Parameter::F => spec.im,
    };
    let fixed = match (given, file_fixed) {
        (Some(g), Some(v)) if g != v => {
            return Err(ProductError::invalid(format!(
                "--{} {g} differs from {from_text}'s {v}: expected the start's own value (or leave it out)",
                ax.axis.other().name(),
            )))
        }
        (Some(g), _) => g,
        (None, Some(v)) => v,
        (None, None) => match ax.axis {
            Parameter::Im => DEFAULT_F,
            Parameter::F => DEFAULT_IM,
        },
    };
    let given_params = spec.params.as_ref();
    let params = if let Some(o) = &orbit {
        let file = Physics {
            params: &o.map.params,
            model: o.map.model,
            current: o.map.current.kind,
            duty: o.map.current.duty,
        };
        same_physics(&from_text, "orbit", &file, spec, given_params)?;
        o.map.params.clone()
    } else if let Some(sw) = &sweep_dir {
        let file = Physics {
            params: &sw.params,
            model: sw.model,
            current: sw.current,
            duty: sw.duty,
        };
        same_physics(
            &format!("--from {from_text}"),
            "sweep",
            &file,
            spec,
            given_params,
        )?;
        sw.params.clone()
    } else {
        given_params.cloned().unwrap_or_else(Params::paper)
    };
    if let Some(sw) = &overlay {
        let file = Physics {
            params: &sw.params,
            model: sw.model,
            current: sw.current,
            duty: sw.duty,
        };
        let what = format!("--overlay-sweep {}", sw.dir.display());
        if sw.params != params {
            return Err(ProductError::invalid(format!(
                "{what} holds a sweep of another parameter set than this run's ({}, the sweep's vs the run's): expected a sweep of the same physics",
                params_difference(&sw.params, &params)
            )));
        }
        same_physics(&what, "sweep", &file, spec, None)?;
    }
    let (f, im) = match ax.axis {
        Parameter::Im => (fixed, range.0),
        Parameter::F => (range.0, fixed),
    };
    let n = steps_for_range(ax.axis, range, f, spec.dt_max, spec.min_steps)?;
    let current = Current {
        kind: spec.current,
        amplitude: im,
        duty: spec.duty,
    };
    let map = Strobe::new(params, spec.model, current, f, n)?;
    if let Some(sw) = &sweep_dir {
        same_axis(&format!("--from {from_text}"), sw, ax.axis, fixed)?;
    }
    if let Some(sw) = &overlay {
        same_axis(
            &format!("--overlay-sweep {}", sw.dir.display()),
            sw,
            ax.axis,
            fixed,
        )?;
    }
    let mut search = None;
    let mut start_settings = Value::Null;
    let (start, period) = match (orbit, &sweep_dir, &spec.from) {
        (Some(o), _, _) => {
            let p = o.period;
            (ContinueStart::Orbit(Box::new(o)), p)
        }
        (None, Some(sw), _) => {
            let p = sw
                .traces
                .iter()
                .flat_map(|t| t.period.iter())
                .fold(1, |a, &b| a.max(b.max(1) as usize));
            (ContinueStart::Sweep(sw.traces.clone()), p)
        }
        (None, None, ContinueFrom::Ic(ic)) => {
            let at = spec.start.unwrap_or(range.0);
            if !(range.0..=range.1).contains(&at) {
                return Err(ProductError::invalid(format!(
                    "--start {at} lies outside the range {}..{} of --axis {}: expected a value in it",
                    range.0,
                    range.1,
                    ax.axis.name()
                )));
            }
            let f_at = if ax.axis == Parameter::F { at } else { f };
            let start = OrbitStart::Ic {
                ic: *ic,
                transient: spec
                    .transient
                    .unwrap_or_else(|| super::super::trajectory::default_transient(f_at)),
            };
            start_settings = json!({"at": at, "start": start, "period": spec.period});
            search = Some((start.clone(), spec.period));
            let p = spec
                .period
                .unwrap_or(super::super::orbit::DETECT_MAX_PERIOD);
            (
                ContinueStart::Search {
                    at,
                    start,
                    period: spec.period,
                },
                p,
            )
        }
        (None, None, _) => unreachable!("an orbit or sweep start was read above"),
    };
    let settings = spec.settings;
    Ok(Resolved {
        req: ContinueRequest {
            map,
            axis: ax.axis,
            range,
            start,
            direction: spec.direction,
            switch_up_to: spec.switch_pd,
            jumps_of: overlay
                .as_ref()
                .map(|s| s.traces.clone())
                .unwrap_or_default(),
            settings,
        },
        overlay,
        period: period.max(spec.switch_pd),
        search,
        start_settings,
    })
}
