//! The physics: parameter sets, the torque laws (one type each, `laws`), friction, currents, the
//! vector field, a driven stepper.

pub mod current;
pub mod field;
pub mod friction;
pub mod keys;
pub mod laws;
pub mod params;
pub mod system;

pub use current::{Current, CurrentKind};
pub use field::Coeffs;
pub use keys::{Key, Values};
pub use laws::{Charges, Fitted, TorqueLaw, TorqueModel};
pub use params::{ParamError, Params};
pub use system::Driven;
