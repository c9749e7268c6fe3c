//! Physics-agnostic fixed-step integration: the scalar trait, RK4, and the step/period clock.

pub mod clock;
pub mod real;
pub mod rk4;

pub use clock::StepsPerPeriod;
pub use real::Real;
pub use rk4::{rk4_step, Stage};
