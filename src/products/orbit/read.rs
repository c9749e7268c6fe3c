//! Reading an `orbit.json` back (a start of `continue`), with every value checked: a malformed
//! or edited file is one error line naming the value, never a panic further on.

use crate::orbit::shooting::MAX_PERIOD;
use crate::orbit::Orbit;
use anyhow::{bail, Context, Result};
use serde_json::Value;
use std::path::Path;

/// Checks what a continuation takes from an orbit: its period (1..=[`MAX_PERIOD`]) with as many
/// finite Poincaré points, its map (f, current, duty, N even and >= 2) and parameter set.
pub fn validate_orbit(o: &Orbit) -> Result<(), String> {
    if o.period == 0 || o.period > MAX_PERIOD {
        return Err(format!(
            "period {} is invalid: expected a whole number of forcing periods in 1..={MAX_PERIOD}",
            o.period
        ));
    }
    if o.points.len() != o.period {
        return Err(format!(
            "{} Poincaré points for period {}: expected one per period",
            o.points.len(),
            o.period
        ));
    }
    if let Some(p) = o
        .points
        .iter()
        .find(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(format!("Poincaré point ({}, {}) is not finite", p[0], p[1]));
    }
    let n = o.map.n.get();
    if n < 2 || !n.is_multiple_of(2) {
        return Err(format!(
            "steps per period n = {n} is invalid: expected an even count >= 2"
        ));
    }
    o.map.validate().map_err(|e| e.to_string())?;
    o.map.params.validate().map_err(|e| e.to_string())
}

/// Reads the orbit of an `orbit.json` and checks it ([`validate_orbit`]).
pub fn read_orbit(path: &Path) -> Result<Orbit> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let v: Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    let Some(o) = v.get("orbit") else {
        bail!(
            "{} holds no \"orbit\": expected the orbit.json of `magpend orbit`",
            path.display()
        );
    };
    let orbit: Orbit = serde_json::from_value(o.clone())
        .with_context(|| format!("{} has a malformed \"orbit\"", path.display()))?;
    if let Err(e) = validate_orbit(&orbit) {
        bail!("{} has an invalid \"orbit\": {e}", path.display());
    }
    Ok(orbit)
}
