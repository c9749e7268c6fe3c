//! Products assembled from records: maps (and, later, basins and sweeps), with their outputs.

pub mod map;
