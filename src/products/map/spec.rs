//! What a map computes ([`MapSpec`], made by [`MapSpec::builder`]) and how it is cut into tiles.

use super::ensemble::Ensemble;
use crate::job::tiles::Tiling;
use crate::job::{AxisSpec, Instance, Job};
use crate::model::{CurrentKind, Params, TorqueModel};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Tallest map tile, rows of I_m (each tile then holds many instances per frequency).
pub const MAX_BLOCK_ROWS: usize = 256;

/// What a map computes: physics, axes and initial condition (the job, without its instances, so
/// that run manifests stay small). Build one with [`MapSpec::builder`], which checks it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// The parameter set.
    pub params: Params,
    /// Torque model.
    pub model: TorqueModel,
    /// Current shape.
    pub current: CurrentKind,
    /// Duty of the square current.
    pub duty: f64,
    /// The f axis, Hz (columns).
    pub f: AxisSpec,
    /// The I_m axis, A (rows, row 0 lowest).
    pub im: AxisSpec,
    /// The initial condition of every cell, (rad, rad/s).
    pub ic: [f64; 2],
    /// Instances per cell around `ic` (none: one per cell, an ordinary map). Left out of the
    /// serialised spec when empty, so an ordinary map's manifest is unchanged.
    #[serde(default, skip_serializing_if = "Ensemble::is_ordinary")]
    pub ensemble: Ensemble,
}

/// Why a map specification is not a map.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The frequency axis reaches 0 Hz or below.
    #[error("the f axis starts at {min} Hz: expected frequencies > 0 Hz")]
    FrequencyNotPositive {
        /// Its lower edge, Hz.
        min: f64,
    },
    /// A constant current has no forcing period, so no stroboscopic map.
    #[error("current dc has no forcing period to map: expected sine or square")]
    NoForcingPeriod,
    /// An axis without cells, or whose edges are reversed or not finite.
    #[error("the {axis} axis {min}:{max}:{n} is invalid: expected finite MIN < MAX and N >= 1")]
    BadAxis {
        /// `f` or `im`.
        axis: &'static str,
        /// Lower edge.
        min: f64,
        /// Upper edge.
        max: f64,
        /// Cells.
        n: usize,
    },
    /// The duty of the square current is not in (0, 1).
    #[error("duty {duty} is out of range: expected a fraction in (0, 1)")]
    Duty {
        /// The duty given.
        duty: f64,
    },
    /// An ensemble offset is not finite.
    #[error("an ensemble offset is not finite: expected finite perturbations (rad, rad/s)")]
    Ensemble,
    /// The initial condition is not finite.
    #[error("initial condition ({}, {}) is not finite", .ic[0], .ic[1])]
    InitialCondition {
        /// The initial condition given.
        ic: [f64; 2],
    },
}

/// Builds a [`MapSpec`]; every setting has the default of `magpend map` (the paper plane of
/// Figs 16/17: Table 1, model charges, sine current, f 0.2–10 Hz × I_m 0–5 A in 48 × 48 cells,
/// initial condition (0.1, 0)). The axes are set by name, so they cannot be swapped.
#[derive(Clone, Debug)]
pub struct MapSpecBuilder {
    spec: MapSpec,
}

impl MapSpec {
    /// A builder with the defaults of `magpend map`.
    pub fn builder() -> MapSpecBuilder {
        MapSpecBuilder {
            spec: MapSpec {
                params: Params::paper(),
                model: TorqueModel::Charges,
                current: CurrentKind::Sine,
                duty: 0.5,
                f: AxisSpec {
                    min: 0.2,
                    max: 10.0,
                    n: 48,
                },
                im: AxisSpec {
                    min: 0.0,
                    max: 5.0,
                    n: 48,
                },
                ic: [0.1, 0.0],
                ensemble: Ensemble::default(),
            },
        }
    }

    /// Cells in all (n_Im · n_f).
    pub fn cells(&self) -> usize {
        self.f.n * self.im.n
    }

    /// Instances per cell (K of the ensemble, 1 for an ordinary map).
    pub fn members(&self) -> usize {
        self.ensemble.members()
    }

    /// The whole job: cell `row * n_f + col` is at (f\[col\], I_m\[row\]), row 0 the lowest I_m;
    /// instance `cell * K + m` is member m of the cell (K = [`MapSpec::members`]).
    pub fn job(&self) -> Job {
        self.tile_job(&(0..self.cells()).collect::<Vec<_>>())
    }

    /// The job of cells `indices` (row-major cell numbers) only: a tile of the map, K instances
    /// per cell (member 0, the map's initial condition, first).
    pub fn tile_job(&self, indices: &[usize]) -> Job {
        let n_f = self.f.n;
        let k = self.members();
        Job {
            params: self.params.clone(),
            model: self.model,
            current: self.current,
            duty: self.duty,
            instances: indices
                .iter()
                .flat_map(|&i| {
                    (0..k).map(move |m| Instance {
                        f: self.f.centre(i % n_f),
                        amplitude: self.im.centre(i / n_f),
                        ic: self.ensemble.member_ic(self.ic, m),
                    })
                })
                .collect(),
        }
    }

    /// The tiling of this map into blocks of about `cells` cells (up to [`MAX_BLOCK_ROWS`] rows
    /// tall, so that each frequency of a tile has many instances).
    pub fn tiling(&self, cells: usize) -> Tiling {
        Tiling::blocks(self.im.n, self.f.n, cells, MAX_BLOCK_ROWS)
    }

    /// The tiling a run on `engine` uses: blocks of `tile` cells, or of the engine's preferred
    /// size in instances (divided by the ensemble's members per cell).
    pub fn engine_tiling(&self, engine: &dyn crate::engine::Engine, tile: Option<usize>) -> Tiling {
        self.tiling(tile.unwrap_or_else(|| (engine.tile_size() / self.members()).max(1)))
    }

    /// The settings recorded in `meta.json` beside the engine's.
    pub fn settings(&self) -> Value {
        let mut settings = json!({
            "model": self.model,
            "current": self.current,
            "duty": self.duty,
            "f_Hz": self.f,
            "im_A": self.im,
            "ic": {"theta0_rad": self.ic[0], "omega0_rad_per_s": self.ic[1]},
        });
        if !self.ensemble.is_ordinary() {
            settings["ensemble"] = json!({
                "members": self.members(),
                "offsets_rad_rad_per_s": self.ensemble.offsets,
                "instance_order": "instance cell*K + m is member m of the cell; member 0 is the map's ic",
            });
        }
        settings
    }

    /// Checks that this is a map: forced current, frequencies > 0, axes with cells.
    pub fn check(&self) -> Result<(), SpecError> {
        for (axis, a) in [("f", self.f), ("im", self.im)] {
            let ok = a.n > 0 && a.min.is_finite() && a.max.is_finite() && a.min < a.max;
            if !ok {
                return Err(SpecError::BadAxis {
                    axis,
                    min: a.min,
                    max: a.max,
                    n: a.n,
                });
            }
        }
        if self.f.min <= 0.0 {
            return Err(SpecError::FrequencyNotPositive { min: self.f.min });
        }
        if self.current == CurrentKind::Dc {
            return Err(SpecError::NoForcingPeriod);
        }
        if !(self.duty > 0.0 && self.duty < 1.0) {
            return Err(SpecError::Duty { duty: self.duty });
        }
        if !self.ic.iter().all(|v| v.is_finite()) {
            return Err(SpecError::InitialCondition { ic: self.ic });
        }
        if !self
            .ensemble
            .offsets
            .iter()
            .flatten()
            .all(|v| v.is_finite())
        {
            return Err(SpecError::Ensemble);
        }
        Ok(())
    }
}

impl MapSpecBuilder {
    /// The parameter set (default: Table 1).
    pub fn params(mut self, params: Params) -> Self {
        self.spec.params = params;
        self
    }

    /// The torque model (default: charges).
    pub fn model(mut self, model: TorqueModel) -> Self {
        self.spec.model = model;
        self
    }

    /// The current shape (default: sine).
    pub fn current(mut self, current: CurrentKind) -> Self {
        self.spec.current = current;
        self
    }

    /// The duty of the square current, in (0, 1) (default: 0.5).
    pub fn duty(mut self, duty: f64) -> Self {
        self.spec.duty = duty;
        self
    }

    /// The frequency axis: `n` cells over [`min`, `max`] Hz, values at cell centres (columns).
    pub fn f(mut self, min: f64, max: f64, n: usize) -> Self {
        self.spec.f = AxisSpec { min, max, n };
        self
    }

    /// The current amplitude axis: `n` cells over [`min`, `max`] A, values at cell centres (rows,
    /// row 0 the lowest I_m).
    pub fn im(mut self, min: f64, max: f64, n: usize) -> Self {
        self.spec.im = AxisSpec { min, max, n };
        self
    }

    /// The frequency axis as an [`AxisSpec`].
    pub fn f_axis(mut self, axis: AxisSpec) -> Self {
        self.spec.f = axis;
        self
    }

    /// The current amplitude axis as an [`AxisSpec`].
    pub fn im_axis(mut self, axis: AxisSpec) -> Self {
        self.spec.im = axis;
        self
    }

    /// The initial condition (θ0 rad, ω0 rad/s) of every cell (default: (0.1, 0)).
    pub fn ic(mut self, ic: [f64; 2]) -> Self {
        self.spec.ic = ic;
        self
    }

    /// Per-cell ensemble around the initial condition (default: none, one instance per cell).
    pub fn ensemble(mut self, ensemble: Ensemble) -> Self {
        self.spec.ensemble = ensemble;
        self
    }

    /// The checked specification.
    pub fn build(self) -> Result<MapSpec, SpecError> {
        self.spec.check()?;
        Ok(self.spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builder_checks_the_map() {
        let spec = MapSpec::builder()
            .f(1.0, 2.0, 3)
            .im(0.0, 1.0, 2)
            .build()
            .unwrap();
        assert_eq!(spec.job().instances.len(), 6);
        assert_eq!(spec.job().instances[4].amplitude, 0.75);
        assert_eq!(
            MapSpec::builder().f(0.0, 2.0, 3).build(),
            Err(SpecError::FrequencyNotPositive { min: 0.0 })
        );
        assert_eq!(
            MapSpec::builder().current(CurrentKind::Dc).build(),
            Err(SpecError::NoForcingPeriod)
        );
        assert!(MapSpec::builder().im(1.0, 1.0, 3).build().is_err());
    }
}
