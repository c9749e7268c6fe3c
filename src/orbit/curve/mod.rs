//! Curves of codimension-one points in the (f, I_m) plane: folds, period doublings and
//! Neimark–Sacker points of period-p orbits, continued in two parameters by the generic driver
//! on an extended residual, with the codimension-two points met on the way.
//!
//! - [`residual`]: (P^p(x) − x, φ(M)) in u = (θ, ω, f, I_m), N fixed;
//! - [`codim2`]: the test functions of cusps, fold–flip points and strong resonances;
//! - [`trace`](mod@trace): one curve from a seed, both ways, to the box, a closed loop or a failure;
//! - [`sources`]: what seeds come from (a one-parameter run's points, a map's cells), as data;
//! - [`seeds`]: seeds from those sources (a map's label boundaries located by continuation), and
//!   whether a seed lies on a curve already traced.

pub mod codim2;
pub mod residual;
pub mod seeds;
pub mod sources;
pub mod trace;

pub use codim2::Codim2Kind;
pub use sources::{BifurcationEntry, BifurcationsFile, MapCells};
pub use trace::{crossings, trace, Curve, CurvePoint, ParamBox, Seed};
