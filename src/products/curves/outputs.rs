//! The files of `magpend curves`: `curves.json` (every setting, the box, the codimension-two
//! points looked for, and each curve with its points, ends, codimension-two points and seeds),
//! `curves.csv` (one row per point), `curves.png` (the curves alone in the (f, I_m) plane) and
//! `meta.json` (the settings and results without the points).

use super::super::orbit::period_color;
use super::compute::{BoxSteps, CurvesRequest, CurvesResult};
use crate::io;
use crate::model::Params;
use crate::orbit::curve::codim2::{CHECKED, NOT_CHECKED};
use crate::orbit::curve::Curve;
use crate::orbit::{BifurcationKind, ContinuationSettings};
use crate::render::plot::{write_png, Mark, XyFigure};
use anyhow::Result;
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// How N is chosen along the curves (recorded in `curves.json`).
pub const STEPS_RULE: &str = "N fixed along every curve: the step rule at the box's lowest f (dt <= dt_max everywhere in the box)";

/// The box of a run as recorded under `settings`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxRecord {
    /// f range, Hz.
    #[serde(rename = "f_Hz")]
    pub f_hz: [f64; 2],
    /// I_m range, A.
    #[serde(rename = "im_A")]
    pub im_a: [f64; 2],
}

/// Every setting of a `curves` run, as `curves.json` and `meta.json` record it under `settings`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvesSettings {
    /// The `bifurcations.json` the seeds come from, if any.
    pub from: Option<PathBuf>,
    /// The map folder the seeds come from, if any.
    pub seed_from: Option<PathBuf>,
    /// The kinds of curve traced.
    pub kinds: Vec<BifurcationKind>,
    /// The box the curves stay in.
    #[serde(rename = "box")]
    pub bx: BoxRecord,
    /// Whether the box was given (else the default of the source).
    pub box_given: bool,
    /// Most curves traced.
    pub max_curves: usize,
    /// The continuation's settings.
    pub curve_settings: ContinuationSettings,
    /// N, fixed along every curve.
    pub steps_per_period: u32,
    /// Largest RK4 step, s.
    pub dt_max_s: f64,
    /// Least steps per period.
    pub min_steps: u32,
    /// How N was chosen ([`STEPS_RULE`]).
    pub steps_rule: String,
}

/// The settings of `req` as recorded, with its box, N and step rule (`steps`, from
/// [`super::steps_of`]); `from` and `seed_from` name the source.
pub fn settings_of(
    req: &CurvesRequest,
    steps: BoxSteps,
    from: Option<PathBuf>,
    seed_from: Option<PathBuf>,
) -> CurvesSettings {
    let BoxSteps {
        bx,
        n,
        dt_max,
        min_steps,
    } = steps;
    CurvesSettings {
        from,
        seed_from,
        kinds: req.kinds.clone(),
        bx: BoxRecord {
            f_hz: [bx.f.0, bx.f.1],
            im_a: [bx.im.0, bx.im.1],
        },
        box_given: req.bx.is_some(),
        max_curves: req.max_curves,
        curve_settings: req.settings,
        steps_per_period: n.get(),
        dt_max_s: dt_max,
        min_steps,
        steps_rule: STEPS_RULE.to_string(),
    }
}

/// The line style of a curve kind in `curves.png`.
pub fn kind_mark(kind: BifurcationKind) -> Mark {
    match kind {
        BifurcationKind::PeriodDoubling => Mark::Line(3),
        BifurcationKind::Fold => Mark::Dashed(3),
        _ => Mark::Dots(2),
    }
}

fn curve_json(c: &Curve) -> Value {
    json!({
        "id": c.id,
        "kind": c.kind,
        "period": c.period,
        "points": c.points,
        "closed": c.closed,
        "ends": c.ends,
        "codim2": c.codim2,
        "seeds": c.seeds,
        "cell_pairs": c.cell_pairs,
        "steps_per_period": c.map.n.get(),
        "rk4_steps": c.steps,
    })
}

/// The `results` block of a run.
fn results_block(res: &CurvesResult, wall_s: f64) -> Value {
    json!({
        "wall_time_s": wall_s,
        "curves": res.curves.len(),
        "points": res.curves.iter().map(|c| c.points.len()).sum::<usize>(),
        "rk4_steps": res.curves.iter().map(|c| c.steps).sum::<u64>(),
        "skipped_seeds": res.skipped,
        "map_pairs": res.pairs.as_ref().map(|p| json!({
            "boundary_pairs": p.total,
            "crossed_by_a_traced_curve": p.crossed,
            "merged_into_a_traced_curve": p.merged,
            "started_a_curve": p.traced,
            "no_seed": p.failed,
        })),
    })
}

/// Writes `curves.json`, `curves.csv`, `curves.png` and `meta.json` into `dir`.
pub fn write_curves(
    dir: &Path,
    params: &Params,
    res: &CurvesResult,
    title: &str,
    settings: &CurvesSettings,
    wall_s: f64,
) -> Result<()> {
    let all = json!(settings);
    let results = results_block(res, wall_s);
    let names =
        |l: &[(&'static str, &'static str)]| l.iter().map(|(n, _)| *n).collect::<Vec<&str>>();
    let notes: serde_json::Map<String, Value> = CHECKED
        .iter()
        .chain(&NOT_CHECKED)
        .map(|(n, d)| (n.to_string(), json!(d)))
        .collect();
    let other_checks = json!({
        "least_period": "every curve: the orbit's least period is checked at each point; where it drops below p the curve ends (beyond lies a different curve)",
        "closed_loop": "a curve that returns to its start (within 1e-5 in scaled unknowns) is closed",
    });
    io::sidecar::write(
        &dir.join("curves.json"),
        params,
        json!({
            "command": "curves",
            "box": {"f": [res.bx.f.0, res.bx.f.1], "im": [res.bx.im.0, res.bx.im.1]},
            "settings": all,
            "codim2_checked": names(&CHECKED),
            "codim2_not_checked": names(&NOT_CHECKED),
            "codim2_notes": notes,
            "other_checks": other_checks,
            "curves": res.curves.iter().map(curve_json).collect::<Vec<_>>(),
            "results": results,
            "units": {"f": "Hz", "im": "A", "theta": "rad", "omega": "rad/s", "s": "scaled arclength (rad, 2 pi f rad/s, Hz, A)"},
        }),
    )?;
    io::sidecar::write(
        &dir.join("meta.json"),
        params,
        json!({"command": "curves", "settings": all, "results": results}),
    )?;
    write_csv(&dir.join("curves.csv"), &res.curves)?;
    write_figure(&dir.join("curves.png"), title, res)
}

/// Writes `curves.csv`: one row per point of every curve.
pub fn write_csv(path: &Path, curves: &[Curve]) -> Result<()> {
    let header = [
        "curve",
        "kind",
        "period",
        "point",
        "f_hz",
        "im_a",
        "theta_rad",
        "omega_rad_per_s",
        "mu1_re",
        "mu1_im",
        "mu2_re",
        "mu2_im",
        "s",
        "codim2",
    ];
    let e = |v: f64| format!("{v:.12e}");
    let rows = curves.iter().flat_map(|c| {
        c.points.iter().enumerate().map(move |(i, p)| {
            let m = p.multipliers;
            let codim2 = c
                .codim2
                .iter()
                .find(|x| x.point == i)
                .map_or(String::new(), |x| x.kind.name().to_string());
            vec![
                c.id.to_string(),
                serde_json::to_value(c.kind)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default(),
                c.period.to_string(),
                i.to_string(),
                e(p.f),
                e(p.im),
                e(p.theta),
                e(p.omega),
                e(m[0].re),
                e(m[0].im),
                e(m[1].re),
                e(m[1].im),
                e(p.s),
                codim2,
            ]
        })
    });
    io::csv::write_rows(path, &header, rows)
}

/// Draws the curves in the box: colour by period (the paper's palette), line style by kind, the
/// codimension-two points as black dots; one legend entry per kind and period.
pub fn write_figure(path: &Path, title: &str, res: &CurvesResult) -> Result<()> {
    let mut fig = XyFigure::new(format!("Bifurcation curves: {title}"), "f (Hz)", "I_m (A)");
    fig.x_range = Some(res.bx.f);
    fig.y_range = Some(res.bx.im);
    fig.size = (1000, 800);
    let mut labelled: Vec<String> = Vec::new();
    for c in &res.curves {
        let key = format!("{} P{}", c.kind.name(), c.period);
        let label = (!labelled.contains(&key)).then(|| {
            labelled.push(key.clone());
            key
        });
        let pts = c.points.iter().map(|p| (p.f, p.im)).collect();
        fig = fig.with(
            pts,
            kind_mark(c.kind),
            period_color(c.period),
            label.as_deref(),
        );
    }
    for c in &res.curves {
        for x in &c.codim2 {
            let key = x.kind.name().to_string();
            let label = (!labelled.contains(&key)).then(|| {
                labelled.push(key.clone());
                key
            });
            fig = fig.with(
                vec![(x.f, x.im)],
                Mark::Dots(6),
                RGBColor(0, 0, 0),
                label.as_deref(),
            );
        }
    }
    write_png(path, &fig)
}
