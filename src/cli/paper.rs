//! `magpend paper`: regenerates every figure of the paper that its model can produce, each through
//! the documented command that makes it, with the paper's caption, and an index page.

use super::Cli;
use crate::observe::{Event, Observer};
use crate::products::driver::Dest;
use crate::products::paper::{self, PaperSpec};
use anyhow::Result;
use clap::{Args, Parser};
use std::path::{Path, PathBuf};

/// Arguments of `magpend paper`.
#[derive(Args, Debug)]
pub struct PaperCmd {
    /// Reduced resolutions that finish in a few minutes on 2 cores (the default).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// High resolution (256×256 maps, 200-point amplitude curves): for a GPU or a long CPU run.
    #[arg(long)]
    full: bool,
    /// Backend of the maps (passed to `magpend map --backend`).
    #[arg(long, value_name = "BACKEND", default_value = "cpu")]
    backend: String,
    /// Output directory: figNN.png, figNN.txt (caption and command) and index.html.
    #[arg(long, value_name = "DIR", default_value = "paper")]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
}

/// Runs `magpend ARGS --out DIR` in this process.
fn run_command(args: &[String], dir: &Path) -> Result<()> {
    let argv = std::iter::once("magpend".to_string())
        .chain(args.iter().cloned())
        .chain(["--out".to_string(), dir.display().to_string()]);
    Cli::try_parse_from(argv)
        .map_err(|e| {
            anyhow::anyhow!(
                "{}",
                e.to_string().lines().next().unwrap_or("bad arguments")
            )
        })?
        .run()
}

/// Each figure's announcement on stderr.
struct Figures;

impl Observer for Figures {
    fn done(&self, _: u64, _: u64) {}

    fn event(&self, event: &Event<'_>) {
        if let Event::Note { text } = event {
            eprintln!("{text}");
        }
    }
}

impl PaperCmd {
    /// Makes every figure, its caption file and the index page.
    pub fn run(&self) -> Result<()> {
        let spec = PaperSpec {
            full: self.full,
            backend: self.backend.clone(),
        };
        let dest = Dest {
            force: self.force,
            ..Dest::new(&self.out)
        };
        paper::run(&spec, &dest, &Figures, &run_command)?;
        println!(
            "wrote {} ({}): open {}",
            self.out.display(),
            if self.full { "full" } else { "quick" },
            self.out.join("index.html").display()
        );
        Ok(())
    }
}
