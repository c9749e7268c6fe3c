//! Measured records: reading them, and the experiment files that list them with their drives.
//!
//! A [`Record`] is θ(t) of one measured run (a CSV of `t,theta` or `t,counts`, optionally `i`);
//! an [`AmplitudeRecord`] is a measured up-sweep θm(I_m) at one frequency; an [`Experiment`]
//! (TOML) lists records with the [`Drive`] each was measured under, the model and the parameter
//! set to start from. Every refusal is an [`InputError`]: one line naming the file and the line.
//!
//! Layer 4: imports integrate, model, classify, job and io; nothing above.

pub mod classify;
pub mod error;
pub mod file;
pub mod portrait;
pub mod record;
pub mod smooth;
pub mod strobe;
pub mod synth;

pub use error::{InputError, Refusal};
pub use file::{Data, Drive, DriveKind, Entry, Experiment, RecordKind};
pub use record::{AmplitudeRecord, Record};
