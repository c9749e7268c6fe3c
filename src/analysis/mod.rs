//! Analysis beside the simulations: torque shapes, equilibria and stability, potentials, harmonic
//! balance, model conversion (section 2–4 of the paper) and spectra.

pub mod basin_metrics;
pub mod boundary_agreement;
pub mod conversion;
pub mod equilibria;
pub mod harmonic_balance;
mod numeric;
pub mod potential;
pub mod spectrum;
pub mod torque_shape;
