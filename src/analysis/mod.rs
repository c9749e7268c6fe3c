//! Analysis beside the simulations: spectra (and, later, statics and harmonic balance).

pub mod spectrum;
