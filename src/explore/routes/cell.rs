//! A clicked cell: `GET /api/trajectory` (the `simulate` path, thinned for display, with its
//! Poincaré points and spectrum) and `GET /api/basins` (its basins of attraction on the server's
//! engine), each with the command that reproduces it.

use super::{Answer, Refusal};
use crate::explore::command;
use crate::explore::compute::{self, BasinsRequest, TrajectoryRequest};
use crate::explore::http::Reply;
use crate::explore::jobs::f32s;
use crate::explore::query::{self, Query};
use crate::explore::server::State;
use crate::job::AxisSpec;
use serde_json::json;

/// Most samples of a trajectory sent to the page (the time series is thinned to this).
pub const TRAJECTORY_POINTS: usize = 6000;
/// Periods a clicked cell's trajectory records unless asked otherwise.
pub const TRAJECTORY_PERIODS: u64 = 100;
/// The basin grid of the basins button unless asked otherwise: θ0 (rad) and ω0 (rad/s).
pub const BASINS_THETA: AxisSpec = AxisSpec {
    min: -0.5,
    max: 0.5,
    n: 32,
};
/// See [`BASINS_THETA`].
pub const BASINS_OMEGA: AxisSpec = AxisSpec {
    min: -1.0,
    max: 1.0,
    n: 32,
};

/// `GET /api/trajectory?f=HZ&im=A[&ic=THETA0,OMEGA0][&transient=P][&periods=P]`: one trajectory
/// (the `simulate` path) thinned for display, its Poincaré points and spectrum.
pub fn trajectory(state: &State, query: &str) -> Answer {
    let q = Query::parse(query, &["f", "im", "ic", "transient", "periods"])?;
    let base = &state.base;
    let f = q.required("f", "a frequency in Hz", query::positive)?;
    let im = q.required("im", "a current amplitude in A", query::finite)?;
    let ic = q
        .optional("ic", "THETA0,OMEGA0 in rad and rad/s", query::ic)?
        .unwrap_or(base.spec.ic);
    let transient = q
        .optional(
            "transient",
            "whole periods before recording",
            query::periods,
        )?
        .unwrap_or_else(|| compute::default_transient(f));
    let periods = q
        .optional("periods", "whole periods recorded, >= 1", query::count)?
        .unwrap_or(TRAJECTORY_PERIODS);
    let n = compute::steps_per_period(&base.plan, f) as u64;
    state.limits.check_trajectory(n, transient, periods)?;
    let req = TrajectoryRequest {
        f,
        im,
        ic,
        transient,
        periods,
    };
    let started = std::time::Instant::now();
    let res = {
        let _one_at_a_time = state.compute.lock().unwrap_or_else(|p| p.into_inner());
        compute::trajectory(&base.spec, &base.plan, &req, TRAJECTORY_POINTS)
    };
    let body = TrajectoryJson {
        f,
        im,
        ic,
        transient,
        periods,
        steps_per_period: res.steps_per_period,
        dt: res.dt,
        stride: res.stride,
        diverged: res.diverged,
        t: f32s(&res.t),
        theta: f32s(&res.theta),
        omega: f32s(&res.omega),
        poincare: res.poincare,
        spectrum: SpectrumJson {
            freq: f32s(&res.spectrum.0),
            amplitude: f32s(&res.spectrum.1),
        },
        peaks: res.peaks,
        wall_s: started.elapsed().as_secs_f64(),
        command: command::simulate(
            &base.spec,
            &base.plan,
            &req,
            state.ctx.params_file.as_deref(),
            &out_name("trajectory", f, im),
        ),
    };
    Ok(Reply::bytes(
        200,
        "application/json",
        serde_json::to_string(&body).expect("a trajectory serializes"),
    ))
}

/// The trajectory the page gets (series as f32, half as long as f64).
#[derive(serde::Serialize)]
struct TrajectoryJson {
    f: f64,
    im: f64,
    ic: [f64; 2],
    transient: u64,
    periods: u64,
    steps_per_period: u32,
    dt: f64,
    stride: usize,
    diverged: bool,
    t: Vec<f32>,
    theta: Vec<f32>,
    omega: Vec<f32>,
    poincare: Vec<[f64; 3]>,
    spectrum: SpectrumJson,
    peaks: Vec<compute::Peak>,
    wall_s: f64,
    command: String,
}

#[derive(serde::Serialize)]
struct SpectrumJson {
    freq: Vec<f32>,
    amplitude: Vec<f32>,
}

/// An output directory name for a command at (f, I_m).
fn out_name(what: &str, f: f64, im: f64) -> String {
    format!("{what}-f{f}-im{im}")
}

/// `GET /api/basins?f=HZ&im=A[&theta=MIN:MAX:N][&omega=MIN:MAX:N]`: basins of attraction at one
/// point on the server's engine, with the view's plan.
pub fn basins(state: &State, query: &str) -> Answer {
    let q = Query::parse(query, &["f", "im", "theta", "omega"])?;
    let base = &state.base;
    let f = q.required("f", "a frequency in Hz", query::positive)?;
    let im = q.required("im", "a current amplitude in A", query::finite)?;
    let theta = q
        .optional("theta", "MIN:MAX:N in rad", query::axis)?
        .unwrap_or(BASINS_THETA);
    let omega = q
        .optional("omega", "MIN:MAX:N in rad/s", query::axis)?
        .unwrap_or(BASINS_OMEGA);
    let req = BasinsRequest {
        f,
        im,
        theta,
        omega,
    };
    state.limits.check_basins(&base.plan, &req)?;
    let res = {
        let _one_at_a_time = state.compute.lock().unwrap_or_else(|p| p.into_inner());
        compute::basins(state.ctx.engine, &base.spec, &base.plan, &req)
    }
    .map_err(|e| Refusal(500, format!("basins failed: {e:#}")))?;
    Ok(Reply::json(&json!({
        "f": f,
        "im": im,
        "theta": theta,
        "omega": omega,
        "attractor": res.attractor,
        "attractors": res.attractors,
        "engine": res.engine,
        "wall_s": res.wall_s,
        "command": command::basins(&base.spec, &base.plan, &req, &state.ctx.flags, state.ctx.params_file.as_deref(), &out_name("basins", f, im)),
    })))
}
