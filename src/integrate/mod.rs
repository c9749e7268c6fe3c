//! Physics-agnostic fixed-step integration: the scalar trait (its SIMD lane type and dual
//! numbers), RK4, and the step/period clock.

pub mod clock;
pub mod compensated;
pub mod dual;
pub mod lanes;
pub mod real;
pub mod rk4;
pub mod vmath;

pub use clock::StepsPerPeriod;
pub use compensated::compensated_add;
pub use dual::Dual;
pub use lanes::Lanes;
pub use real::{exp_decay, Real};
pub use rk4::{rk4_increment, rk4_step, Field, Stage};
