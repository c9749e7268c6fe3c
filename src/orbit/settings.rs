//! The settings of a continuation, the same for a branch in one parameter and a curve in two:
//! Newton's, the step control's and the event location's. The generic driver's own
//! [`super::continuation::Settings`] is made from them with the problem's scales and bounds.

use super::continuation::Settings;
use super::error::OrbitError;
use super::shooting::NewtonSettings;
use serde::{Deserialize, Serialize};

/// Settings of a continuation (a branch of periodic orbits, or a curve of codimension-one points).
/// [`Default`] gives a branch's, [`ContinuationSettings::curves`] a curve's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSettings {
    /// Newton's settings (tolerance also of the corrector; least-period check).
    pub newton: NewtonSettings,
    /// First step (scaled arclength: θ in rad, ω in units of 2πf rad/s at the start, f in Hz,
    /// I_m in A); a first step above `ds_max` is taken as `ds_max`.
    pub ds: f64,
    /// Smallest step: below it the branch or curve ends (the corrector fails down to it).
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Most points per direction.
    pub max_points: usize,
    /// Most corrector iterations.
    pub max_newton: usize,
    /// Corrector iterations the step control aims at.
    pub target_newton: usize,
    /// Largest turn of the tangent per step, rad.
    pub max_turn: f64,
    /// Bifurcation points (on a branch: in its parameter) or codimension-two points (on a curve:
    /// in f and I_m) are located to this, Hz or A.
    pub locate_tol: f64,
    /// Most corrector solves per located point.
    pub max_locate: usize,
}

impl Default for ContinuationSettings {
    /// A branch's settings (`magpend continue`'s defaults).
    fn default() -> Self {
        ContinuationSettings {
            newton: NewtonSettings::default(),
            ds: 0.005,
            ds_min: 1e-7,
            ds_max: 0.02,
            max_points: 2000,
            max_newton: 8,
            target_newton: 4,
            max_turn: 0.3,
            locate_tol: 1e-8,
            max_locate: 80,
        }
    }
}

impl ContinuationSettings {
    /// A curve's settings (`magpend curves`' defaults): a larger smallest step (below it the
    /// curve's orbit has stopped converging), fewer points and located solves.
    pub fn curves() -> Self {
        ContinuationSettings {
            ds_min: 1e-6,
            max_points: 1000,
            max_locate: 60,
            ..ContinuationSettings::default()
        }
    }

    /// Checks that the step control can step: every step and tolerance finite and positive,
    /// `ds_min <= ds_max` (a largest step below the smallest would repeat the start), and at
    /// least one point and one corrector iteration.
    pub fn validate(&self) -> Result<(), OrbitError> {
        let positive = [
            ("ds", self.ds),
            ("ds_min", self.ds_min),
            ("ds_max", self.ds_max),
            ("max_turn", self.max_turn),
            ("locate_tol", self.locate_tol),
            ("newton.tol", self.newton.tol),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(OrbitError::Invalid(format!(
                    "continuation setting {name} = {v} is invalid: expected a finite value > 0"
                )));
            }
        }
        if self.ds_max < self.ds_min {
            return Err(OrbitError::Invalid(format!(
                "largest continuation step ds_max = {} is below the smallest step ds_min = {}: expected ds_max >= {}",
                crate::io::text::num(self.ds_max),
                crate::io::text::num(self.ds_min),
                crate::io::text::num(self.ds_min)
            )));
        }
        if self.max_points == 0 || self.max_newton == 0 {
            return Err(OrbitError::Invalid(format!(
                "continuation settings max_points = {} and max_newton = {} are invalid: expected at least 1 each",
                self.max_points, self.max_newton
            )));
        }
        Ok(())
    }

    /// The driver's settings for a problem whose unknowns have the characteristic sizes `scale`,
    /// stay within `bounds`, and whose events are located to `locate_tol` in the unknowns where
    /// `located` is true (the others are free).
    pub fn driver(&self, scale: Vec<f64>, bounds: Vec<(f64, f64)>, located: &[bool]) -> Settings {
        Settings {
            ds: self.ds,
            ds_min: self.ds_min,
            ds_max: self.ds_max,
            max_points: self.max_points,
            tol: self.newton.tol,
            max_newton: self.max_newton,
            target_newton: self.target_newton,
            max_turn: self.max_turn,
            scale,
            bounds,
            locate_tol: located
                .iter()
                .map(|&l| if l { self.locate_tol } else { f64::INFINITY })
                .collect(),
            max_locate: self.max_locate,
        }
    }
}
