//! Everything that touches the file system: atomic writes, `.npy`, CSV, the JSON sidecar, run directories
//! with checkpointed tiles.

pub mod atomic;
pub mod checkpoint;
pub mod csv;
pub mod npy;
pub mod sidecar;
