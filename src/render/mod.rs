//! Figures: annotated x–y plots, map images in the paper's palette, continuous maps.

pub mod legend;
pub mod map_image;
pub mod overlay;
pub mod palette;
pub mod plot;
