//! The map in view and its background job: `GET /api/info`, `POST /api/map`, `GET /api/job`,
//! `GET /api/tiles`, `POST /api/cancel`.

use super::{no_parameters, Answer, Refusal, BASINS_OMEGA, BASINS_THETA, TRAJECTORY_PERIODS};
use crate::explore::http::Reply;
use crate::explore::query::{self, Query};
use crate::explore::server::State;
use crate::job::Plan;
use crate::products::map::MapSpec;
use crate::render::palette::{label_color, label_legend, viridis, PENDING};
use serde_json::{json, Value};
use std::sync::Arc;

/// `GET /api/info`: version, engine, limits, palette, layers, the base view and defaults.
pub fn info(state: &State, query: &str) -> Answer {
    no_parameters(query)?;
    let labels: serde_json::Map<String, Value> = (-1..=10i8)
        .map(|l| (l.to_string(), json!(label_color(l))))
        .collect();
    let legend: Vec<Value> = label_legend()
        .into_iter()
        .map(|(rgb, name)| json!({"rgb": rgb, "name": name}))
        .collect();
    let l = &state.limits;
    Ok(Reply::json(&json!({
        "tool": "magpend explore",
        "version": env!("CARGO_PKG_VERSION"),
        "engine": state.ctx.engine.describe(),
        "limits": {
            "max_cells": l.max_cells,
            "max_steps": l.max_steps,
            "max_trajectory_steps": l.max_trajectory_steps,
            "max_trajectory_samples": l.max_trajectory_samples,
            "max_basin_cells": l.max_basin_cells,
        },
        "label_colors": labels,
        "pending_color": PENDING,
        "legend": legend,
        "viridis": (0..=8).map(|k| viridis(k as f64 / 8.0)).collect::<Vec<_>>(),
        "layers": [
            {"key": "label", "name": "Periodicity (label)", "unit": ""},
            {"key": "lyapunov", "name": "Largest Lyapunov exponent λ", "unit": "1/s"},
            {"key": "periods", "name": "Periods integrated (transient length)", "unit": "periods"},
            {"key": "mean_theta", "name": "Mean θ", "unit": "rad"},
            {"key": "amplitude", "name": "Amplitude θm", "unit": "rad"},
        ],
        "base": state.base.describe(),
        "trajectory_periods": TRAJECTORY_PERIODS,
        "basins": {"theta": BASINS_THETA, "omega": BASINS_OMEGA},
    })))
}

/// `POST /api/map?view=base` or `?f=MIN:MAX:N&im=MIN:MAX:N[&lyapunov=BOOL]`: starts the view's
/// job (cancelling the one running); answers the job number, the view and the job's status.
pub fn map(state: &State, query: &str) -> Answer {
    let q = Query::parse(query, &["view", "f", "im", "lyapunov"])?;
    let view = match q.get("view") {
        Some(v) => {
            if q.has("f") || q.has("im") || q.has("lyapunov") {
                return Err(
                    "view = base takes no other parameter: give either view=base or f and im"
                        .to_string()
                        .into(),
                );
            }
            if v != "base" {
                return Err(
                    format!("view = '{v}': expected base (or f and im for a new view)").into(),
                );
            }
            state.base.clone()
        }
        None => {
            let f = q.required("f", "MIN:MAX:N in Hz", query::axis)?;
            let im = q.required("im", "MIN:MAX:N in A", query::axis)?;
            let lyapunov = q
                .optional("lyapunov", "true or false", query::boolean)?
                .unwrap_or(state.base.plan.lyapunov);
            // A zoom inherits the base's physics and plan; it is checked before it is planned.
            let spec = MapSpec {
                f,
                im,
                ..state.base.spec.clone()
            };
            let plan = Plan {
                lyapunov,
                ..state.base.plan
            };
            state.limits.check_map(&spec, &plan)?;
            Arc::new(state.ctx.computed(spec, plan))
        }
    };
    let job = state.jobs.submit(view.clone());
    Ok(Reply::json(&json!({
        "job": job.id,
        "view": view.describe(),
        "status": job.status_json(),
    })))
}

/// `GET /api/job`: the latest job's status (`{"job": null}` before the first).
pub fn job(state: &State, query: &str) -> Answer {
    no_parameters(query)?;
    Ok(Reply::json(&state.jobs.latest().map_or(
        json!({"job": null}),
        |j| {
            let mut s = j.status_json();
            s["view_info"] = j.view.describe();
            s
        },
    )))
}

/// `GET /api/tiles?job=ID[&since=K]`: the job's status and its finished tiles from the K-th on;
/// 410 when a newer job replaced it, 404 for a number never given.
pub fn tiles(state: &State, query: &str) -> Answer {
    let q = Query::parse(query, &["job", "since"])?;
    let id = q.required("job", "a job number from POST /api/map", query::index)?;
    let since = q
        .optional(
            "since",
            "the number of tiles already received",
            query::index,
        )?
        .unwrap_or(0);
    let job = state.jobs.find(id).map_err(|r| match r.latest {
        Some(l) if id < l => Refusal(410, format!("job {id} is gone: job {l} replaced it")),
        Some(l) => Refusal(404, format!("job {id} is unknown: the latest job is {l}")),
        None => Refusal(404, format!("job {id} is unknown: no job has been started")),
    })?;
    let beyond = |n: usize| {
        Refusal(
            400,
            format!("since = {since} is beyond the {n} tiles finished so far"),
        )
    };
    let from = usize::try_from(since).map_err(|_| beyond(job.view.tiles()))?;
    let (status, tiles) = job.tiles_since(from).map_err(beyond)?;
    let next = from + tiles.len();
    let body = format!(
        "{{\"status\":{status},\"next\":{next},\"tiles\":[{}]}}",
        tiles.join(",")
    );
    Ok(Reply::bytes(200, "application/json", body))
}

/// `POST /api/cancel`: cancels the latest job; answers its status.
pub fn cancel(state: &State, query: &str) -> Answer {
    no_parameters(query)?;
    Ok(Reply::json(
        &state
            .jobs
            .cancel()
            .map_or(json!({"job": null}), |j| j.status_json()),
    ))
}
