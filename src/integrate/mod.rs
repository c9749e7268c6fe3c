//! Physics-agnostic fixed-step integration: the scalar trait (and its SIMD lane type), RK4, and
//! the step/period clock.

pub mod clock;
pub mod lanes;
pub mod real;
pub mod rk4;
pub mod vmath;

pub use clock::StepsPerPeriod;
pub use lanes::Lanes;
pub use real::Real;
pub use rk4::{rk4_step, Field, Stage};
