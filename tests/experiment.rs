//! Measured records and experiment files: what is refused (and how it is said), classification
//! of records, and the comparison of records with the models.

mod experiment {
    pub mod classify;
    pub mod cli;
    pub mod compare;
    pub mod refusals;
    pub mod synth;
}
