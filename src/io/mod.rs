//! Everything that touches the file system: atomic writes, `.npy`, CSV, the JSON sidecar.

pub mod atomic;
pub mod csv;
pub mod npy;
pub mod sidecar;
