//! Figures: annotated x–y plots (and, later, map images in the paper's palette).

pub mod plot;
