//! Curves of codimension-one points in the (f, I_m) plane: folds, period doublings and
//! Neimark–Sacker points of period-p orbits, continued in two parameters by the generic driver
//! on an extended residual, with the codimension-two points met on the way.
//!
//! - [`residual`]: (P^p(x) − x, φ(M)) in u = (θ, ω, f, I_m), N fixed;
//! - [`codim2`]: the test functions of cusps, fold–flip points and strong resonances;
//! - [`trace`]: one curve from a seed, both ways, to the box, a closed loop or a failure;
//! - [`seeds`]: seeds from a `bifurcations.json` or a map's label boundaries, and merging;
//! - [`inputs`]: reading those files; [`command`]: the request/result call of `magpend curves`;
//!   [`outputs`]: curves.json, curves.csv, curves.png, meta.json.

pub mod codim2;
pub mod command;
pub mod inputs;
pub mod outputs;
pub mod residual;
pub mod seeds;
pub mod trace;

pub use codim2::Codim2Kind;
pub use command::{run_curves, CurvesRequest, CurvesResult, CurvesStart};
pub use trace::{crossings, trace, Curve, CurvePoint, CurveSettings, ParamBox, Seed};
