//! What a fit refuses before anything is integrated.

use super::grid::Grid;
use super::{sensitivity, start_set, FitError, FitRecord, FitSettings, MIN_SAMPLES};
use crate::integrate::clock::StepsPerPeriod;
use crate::model::{CurrentKind, Key, Params, TorqueModel};

/// The most segments of all records together (each adds two unknowns to a dense normal matrix:
/// 2500 segments make a 40 MB matrix).
pub const MAX_SEGMENTS: u64 = 2500;
/// The most RK4 steps per forcing period (the step clock tabulates the current per step).
pub const MAX_STEPS_PER_PERIOD: u32 = 1_000_000;
/// The largest continuity weight (its square weighs the defects; beyond this the normal matrix
/// loses the samples to round-off).
pub const MAX_WEIGHT: f64 = 1e6;

/// Refuses what cannot be fitted: no key, a repeated key, a key the set or the model does not
/// use, a start value of zero, no record, a record too short or without the frequency its current
/// needs, bad settings.
pub fn check(
    start: &Params,
    model: TorqueModel,
    keys: &[Key],
    records: &[FitRecord],
    settings: &FitSettings,
) -> Result<(), FitError> {
    let bad = |m: String| Err(FitError::Invalid(m));
    if keys.is_empty() {
        return bad("no parameter to fit: expected --fit with one or more keys".into());
    }
    for (i, k) in keys.iter().enumerate() {
        if keys[..i].contains(k) {
            return bad(format!(
                "parameter {} is asked twice: expected each once",
                k.name()
            ));
        }
    }
    let physical: Vec<&str> = keys
        .iter()
        .filter(|k| k.is_physical_charge())
        .map(|k| k.name())
        .collect();
    let direct: Vec<&str> = keys
        .iter()
        .filter(|k| k.is_direct_charge())
        .map(|k| k.name())
        .collect();
    if !physical.is_empty() && !direct.is_empty() {
        return bad(format!(
            "parameters {} and {} are the charges constants given two ways: expected either k, Q, r, l or sigma, epsilon",
            physical.join(", "),
            direct.join(", ")
        ));
    }
    let set = start_set(start, keys);
    for &k in keys {
        if set.get(k).is_none() {
            return bad(format!(
                "parameter {} is not in the start set (it gives sigma and epsilon directly): expected sigma or epsilon",
                k.name()
            ));
        }
        if !sensitivity::used_by(&set, model, k) {
            return bad(format!(
                "parameter {} does not enter model {}: expected a key the model uses",
                k.name(),
                model.name()
            ));
        }
        if set.get(k) == Some(0.0) {
            return bad(format!(
                "parameter {} starts at 0: expected a non-zero start value (the fit changes it relative to the start)",
                k.name()
            ));
        }
    }
    if records.is_empty() {
        return bad("no record to fit: expected at least one [[record]]".into());
    }
    for r in records {
        if r.t.len() < MIN_SAMPLES || r.t.len() != r.theta.len() {
            return bad(format!(
                "record {} has {} samples: expected at least {MIN_SAMPLES} (t and theta alike)",
                r.name,
                r.t.len().min(r.theta.len())
            ));
        }
        if matches!(r.current.kind, CurrentKind::Sine | CurrentKind::Square)
            && !r.f.is_some_and(|f| f.is_finite() && f > 0.0)
        {
            return bad(format!(
                "record {} has current {} without a frequency: expected f > 0 Hz",
                r.name,
                r.current.kind.name()
            ));
        }
        if let Some(q) = r.quantum.filter(|q| !(q.is_finite() && *q > 0.0)) {
            return bad(format!(
                "record {} has an encoder step of {q} rad: expected a finite value > 0",
                r.name
            ));
        }
        if !(r.noise.is_finite() && r.noise > 0.0) {
            return bad(format!(
                "record {} has a noise level of {} rad: expected a finite value > 0",
                r.name, r.noise
            ));
        }
    }
    let s = settings;
    if !(s.segment_seconds.is_finite() && s.segment_seconds > 0.0) {
        return bad(format!(
            "segment length {} s is invalid: expected a finite value > 0",
            s.segment_seconds
        ));
    }
    if !(s.continuity_weight.is_finite()
        && s.continuity_weight > 0.0
        && s.continuity_weight <= MAX_WEIGHT)
    {
        return bad(format!(
            "continuity weight {} is invalid: expected a value > 0 and at most {MAX_WEIGHT:e}",
            s.continuity_weight
        ));
    }
    if !(s.rest_seconds.is_finite() && s.rest_seconds > 0.0) {
        return bad(format!(
            "rest length {} s is invalid: expected a finite value > 0",
            s.rest_seconds
        ));
    }
    if !(s.dt_max.is_finite() && s.dt_max > 0.0) {
        return bad(format!(
            "dt_max {} s is invalid: expected a finite value > 0",
            s.dt_max
        ));
    }
    let mut segments = 0u64;
    for r in records {
        if let (CurrentKind::Sine | CurrentKind::Square, Some(f)) = (r.current.kind, r.f) {
            let n = StepsPerPeriod::for_frequency(f, s.dt_max, s.min_steps).get();
            if n > MAX_STEPS_PER_PERIOD {
                return bad(format!(
                    "record {} needs {n} RK4 steps per period at dt_max {} s and min_steps {}: expected at most {MAX_STEPS_PER_PERIOD}",
                    r.name, s.dt_max, s.min_steps
                ));
            }
        }
        let g = Grid::new(&r.current, r.f, s.dt_max, s.min_steps);
        let length = (s.segment_seconds / g.h()).round().max(1.0);
        let steps = g.position(r.t[r.t.len() - 1]) - g.position(r.t[0]);
        segments = segments.saturating_add((steps / length).ceil().max(1.0) as u64);
    }
    if segments > MAX_SEGMENTS {
        return bad(format!(
            "segments of {} s cut the records into {segments} segments: expected at most {MAX_SEGMENTS} (a longer segment, or fewer or shorter records)",
            s.segment_seconds
        ));
    }
    Ok(())
}
