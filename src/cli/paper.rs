//! `magpend paper`: regenerates every figure of the paper that its model can produce, each through
//! the documented command that makes it, with the paper's caption, and an index page.

use super::Cli;
use crate::products::paper;
use anyhow::Result;
use clap::{Args, Parser};
use std::path::{Path, PathBuf};

/// Arguments of `magpend paper`.
#[derive(Args, Debug, serde::Serialize)]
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
    #[serde(skip)]
    out: PathBuf,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    #[serde(skip)]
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

impl PaperCmd {
    /// Makes every figure, its caption file and the index page.
    pub fn run(&self) -> Result<()> {
        use crate::choice::Choice;
        if crate::engine::select::Backend::from_name(&self.backend).is_none() {
            let names: Vec<&str> = crate::engine::select::Backend::ALL
                .iter()
                .map(|b| b.name())
                .collect();
            anyhow::bail!(
                "--backend '{}' is not a backend: expected one of {}",
                crate::io::text::truncate(&self.backend, 40),
                names.join(", ")
            );
        }
        let settings = serde_json::to_value(self)?;
        let out = crate::io::outdir::claim_run(&self.out, "paper", &settings, self.force)?;
        paper::run(
            &self.out,
            self.full,
            &self.backend,
            &run_command,
            &|id, n| eprintln!("{id}: {n} panel(s)"),
        )?;
        out.finish()?;
        println!(
            "wrote {} ({}): open {}",
            self.out.display(),
            if self.full { "full" } else { "quick" },
            self.out.join("index.html").display()
        );
        Ok(())
    }
}
