//! The exact amplitude curves beside harmonic balance (for `hb --exact`): periodic orbits reached
//! from given initial conditions, continued in I_m at fixed f; their θm (and mean θ, the paper's
//! θ0 of one-sided orbits) along the branch with its stability.

use super::branch::{continue_orbit, Branch, Direction};
use super::error::OrbitError;
use super::jumps::contains;
use super::settings::ContinuationSettings;
use super::shooting::{settle, shoot_least, MAX_PERIOD};
use super::strobe::{Parameter, Strobe};
use serde::{Deserialize, Serialize};

/// One point of an exact amplitude curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExactPoint {
    /// I_m, A.
    pub im: f64,
    /// θm, rad.
    pub theta_m: f64,
    /// Mean θ, rad.
    pub mean_theta: f64,
    /// Whether the orbit is stable.
    pub stable: bool,
}

/// An exact amplitude curve: one branch, in order of arclength.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExactCurve {
    /// The orbits' period.
    pub period: usize,
    /// The points.
    pub points: Vec<ExactPoint>,
    /// The whole branch (multipliers, bifurcations).
    pub branch: Branch,
}

/// The exact curves of a set of seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactCurves {
    /// The distinct curves found.
    pub curves: Vec<ExactCurve>,
    /// The seeds (their I_m) that gave no curve, with why.
    pub failed: Vec<(f64, OrbitError)>,
}

/// The distinct branches reached from the seeds `(I_m, initial condition)` after `transient`
/// periods at `map`'s f, each continued in I_m over `range` both ways; a seed whose motion shows
/// no period up to 16, or whose orbit cannot be continued, is listed in `failed`.
pub fn exact_curves(
    map: &Strobe,
    seeds: &[(f64, [f64; 2])],
    range: (f64, f64),
    transient: u64,
    s: &ContinuationSettings,
) -> ExactCurves {
    let mut out: Vec<ExactCurve> = Vec::new();
    let mut failed = Vec::new();
    for &(im, ic) in seeds {
        let at = map.with(Parameter::Im, im);
        let found = settle(&at, ic, transient, None, MAX_PERIOD.min(16))
            .and_then(|(x, p)| shoot_least(&at, x, p, &s.newton));
        let orbit = match found {
            Ok(o) => o,
            Err(e) => {
                failed.push((im, e));
                continue;
            }
        };
        if out.iter().any(|c| contains(&c.branch, &orbit, &s.newton)) {
            continue;
        }
        let branch = match continue_orbit(&orbit, Parameter::Im, range, Direction::Both, s) {
            Ok(b) => b,
            Err(e) => {
                failed.push((im, e));
                continue;
            }
        };
        out.push(ExactCurve {
            period: branch.period,
            points: branch
                .points
                .iter()
                .map(|p| ExactPoint {
                    im: p.parameter,
                    theta_m: p.theta_m,
                    mean_theta: p.mean_theta,
                    stable: p.floquet.stable,
                })
                .collect(),
            branch,
        });
    }
    ExactCurves {
        curves: out,
        failed,
    }
}
