//! `magpend overlay`: bifurcation curves drawn over an existing map's figures.

use super::progress::Lines;
use crate::products::driver::Dest;
use crate::products::overlay::{self, OverlaySpec};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend overlay`.
#[derive(Args, Debug)]
pub struct OverlayCmd {
    /// The map directory (written by `magpend map` or `magpend merge`).
    #[arg(value_name = "MAPDIR")]
    map: PathBuf,
    /// The curves (curves.json written by `magpend curves`), in the map's (f in Hz, I_m in A)
    /// plane.
    #[arg(value_name = "CURVES")]
    curves: PathBuf,
    /// Output directory: figure.png and, where the map has them, lyapunov.png, floquet.png and
    /// confidence.png with the curves drawn on top (fold solid, period doubling dashed,
    /// Neimark-Sacker dotted), and overlay.json (settings, and the share of the map's P1|P2 and
    /// P2|P4 boundary cell pairs within 1.5 cells of a period-doubling curve).
    #[arg(long, value_name = "DIR", default_value = "out-overlay")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

impl OverlayCmd {
    /// Draws the curves over the map's figures into `--out` and prints the agreement.
    pub fn run(&self) -> Result<()> {
        let spec = OverlaySpec {
            map: self.map.clone(),
            curves: self.curves.clone(),
        };
        let dest = Dest {
            force: self.force,
            ..Dest::new(&self.out)
        };
        let report = overlay::run(&spec, &dest, &Lines)?;
        eprintln!(
            "{} curves over {}: {}",
            report.curves,
            report.figures.join(", "),
            report.agreement.line()
        );
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
