//! Products: what each command delivers, computed through an engine (or the analysis) and
//! written as outputs. Each product's driver lives here, so a library caller gets exactly what the
//! CLI writes: [`map`] (resumable, sharded, merged), [`basins`], [`sweep`], [`multistability`],
//! [`trajectory`], [`hb`], [`statics`], [`paper`], [`overlay`] (curves over a map), [`classify`] and
//! [`compare`] (measured records), and [`convert`] (between the torque models' constants).

pub mod basin_metrics;
pub mod basins;
pub mod classify;
pub mod compare;
pub mod convert;
pub mod driver;
pub mod hb;
pub mod map;
pub mod multistability;
pub mod overlay;
pub mod paper;
pub mod statics;
pub mod sweep;
pub mod trajectory;

/// A constant current was asked of a product that needs a forcing period.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("current dc has no forcing period {purpose}: expected sine or square")]
pub struct NoForcingPeriod {
    /// What the period is needed for ("to sweep", "for basins").
    pub purpose: &'static str,
}
