//! Everything that touches the file system: atomic writes, `.npy`, CSV, the JSON sidecar, run directories
//! with checkpointed tiles, output directories (one product each, locked while written).

pub mod atomic;
pub mod checkpoint;
pub mod csv;
pub mod lock;
pub mod npy;
pub mod outdir;
pub mod sidecar;
/// Short text for messages (in the bottom layer, [`crate::text`], so that every layer can word its
/// refusals; this path stays for the callers that name it here).
pub use crate::text;
