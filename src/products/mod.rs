//! Products assembled from records: maps, basins, sweeps and multistability, with their outputs.

pub mod basins;
pub mod map;
pub mod multistability;
pub mod sweep;
