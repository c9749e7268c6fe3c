//! The physics: parameter sets, torques, friction, currents, the vector field, a driven stepper.

pub mod current;
pub mod field;
pub mod friction;
pub mod params;
pub mod system;
pub mod torque;

pub use current::{Current, CurrentKind};
pub use field::{Charges, Coeffs, Fitted, TorqueLaw};
pub use params::{ParamError, Params};
pub use system::Driven;
pub use torque::TorqueModel;
