//! Measured records: the least-squares identification of a rig's parameters ([`fit`]).

pub mod fit;
