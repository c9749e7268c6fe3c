//! The files of `orbit`: `orbit.json` (the orbit, its multipliers, the Newton history and every
//! setting) and `phase.png` (its phase portrait with the Poincaré points).

use crate::io;
use crate::orbit::Orbit;
use crate::render::palette;
use crate::render::plot::{write_png, Mark, XyFigure};
use anyhow::Result;
use plotters::style::RGBColor;
use serde_json::{json, Value};
use std::path::Path;

/// Rows of a phase portrait drawn per period.
const PHASE_ROWS_PER_PERIOD: u32 = 400;

/// The colour of a period in the figures (the paper's palette).
pub fn period_color(p: usize) -> RGBColor {
    let [r, g, b] = palette::label_color(p.min(10) as i8);
    RGBColor(r, g, b)
}

/// Writes `orbit.json` (the orbit, its multipliers, the Newton history and `settings`) and
/// `phase.png` (the orbit over its period with the Poincaré points marked) into `dir`.
pub fn write_orbit(dir: &Path, orbit: &Orbit, settings: Value) -> Result<()> {
    let map = &orbit.map;
    io::sidecar::write(
        &dir.join("orbit.json"),
        &map.params,
        json!({
            "command": "orbit",
            "settings": settings,
            "orbit": orbit,
            "summary": {
                "period": orbit.period,
                "stable": orbit.floquet.stable,
                "abs_mu_max": orbit.floquet.max_abs,
                "dominant_multiplier": orbit.floquet.kind,
                "lyapunov_exponents_per_s": orbit.floquet.exponents,
                "newton_iterations": orbit.iterations(),
                "residual": orbit.residual,
                "steps_per_period": map.n.get(),
                "dt_s": map.step_s(),
            },
            "conventions": {
                "points": "Poincare points (theta rad, omega rad/s) at t = kT, k = 0..p-1: x_0 is the Newton solution, x_k = P^k(x_0)",
                "monodromy": "dP^p/dx at x_0, row-major, from the variational equations on the same RK4",
                "residual": "||P^p(x_0) - x_0||, Euclidean in (rad, rad/s)",
                "history": "||P^p(x) - x|| at the guess and after each Newton step",
                "theta_m": "(max theta - min theta)/2 over the orbit, at the start of every RK4 step (as the engines' records)",
            },
        }),
    )?;
    let stride = (map.n.get() / PHASE_ROWS_PER_PERIOD).max(1);
    let path: Vec<(f64, f64)> = map
        .trajectory(orbit.points[0], orbit.period, stride)
        .into_iter()
        .map(|x| (x[0], x[1]))
        .collect();
    let strobe: Vec<(f64, f64)> = orbit.points.iter().map(|p| (p[0], p[1])).collect();
    let title = format!(
        "Period-{} orbit: {} {}, f = {} Hz, I_m = {} A ({}, |μ|max {:.4})",
        orbit.period,
        map.model.name(),
        map.current.kind.name(),
        map.f,
        map.current.amplitude,
        if orbit.floquet.stable {
            "stable"
        } else {
            "unstable"
        },
        orbit.floquet.max_abs
    );
    write_png(
        &dir.join("phase.png"),
        &XyFigure::new(title, "θ (rad)", "dθ/dt (rad/s)")
            .with(path, Mark::Line(2), RGBColor(20, 60, 160), Some("orbit"))
            .with(
                strobe,
                Mark::Dots(6),
                RGBColor(220, 30, 30),
                Some("Poincaré points t = kT"),
            ),
    )
}
