//! `magpend merge`: assembles the outputs of a sharded run (a map or a basin picture) from its
//! shards' run directories.

use super::progress::Lines;
use crate::observe::{Event, Observer};
use crate::products::basins::legend_text;
use crate::products::driver::Dest;
use crate::products::map::{self, MergeSpec};
use crate::products::merge::{self, Merged};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `magpend merge`.
#[derive(Args, Debug)]
pub struct MergeCmd {
    /// Run directories of the shards (each written by `magpend map ... --shard I/N --out DIR`, or
    /// `magpend basins ... --shard I/N --out DIR`: their probes and metrics are computed here, on
    /// the shards' backend with all cores).
    #[arg(value_name = "DIR", required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory of the assembled map or basin picture.
    #[arg(long, value_name = "DIR", default_value = "out-merged")]
    out: PathBuf,
    /// Ensemble maps: cells whose confidence (share of the runs with the most frequent label) is
    /// below this are hatched in figure.png.
    #[arg(long, value_name = "C", default_value_t = map::DEFAULT_MIN_CONFIDENCE)]
    min_confidence: f64,
    /// Replace what --out holds if another product (or another run) wrote it: its files are
    /// removed first. A non-empty folder that magpend did not write is refused even so.
    #[arg(long)]
    force: bool,
    /// Print nothing on stderr.
    #[arg(long)]
    quiet: bool,
}

/// Events on stderr unless quiet.
struct Quietly(bool);

impl Observer for Quietly {
    fn done(&self, _: u64, _: u64) {}

    fn event(&self, event: &Event<'_>) {
        if !self.0 {
            Lines.event(event);
        }
    }
}

impl MergeCmd {
    /// Checks that the shards belong to one job and cover it, then writes the outputs of the map
    /// or basin picture they are shards of.
    pub fn run(&self) -> Result<()> {
        let spec = MergeSpec {
            dirs: self.dirs.clone(),
            min_confidence: self.min_confidence,
        };
        let dest = Dest {
            force: self.force,
            ..Dest::new(&self.out)
        };
        let merged = merge::run(&spec, &dest, &Quietly(self.quiet))?;
        if !self.quiet {
            match &merged {
                Merged::Map(summary) => super::map::report(summary, 0),
                Merged::Basins(res) => {
                    eprintln!(
                        "{}x{} basins: {} attractor(s)",
                        res.grid.theta.n,
                        res.grid.omega.n,
                        res.clustering.attractors.len()
                    );
                    for (k, a) in res.clustering.attractors.iter().enumerate() {
                        eprintln!("  {k}: {}", legend_text(a, res.share(k)));
                    }
                }
            }
        }
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
