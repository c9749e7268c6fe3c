//! The tiled driver: runs a job tile by tile, skipping tiles the run directory already holds, saving
//! each finished tile, stopping cleanly between tiles when asked, and retrying a failed tile once.
//! (Under `--backend auto` the engine itself hands the rest of the job to the CPU when the GPU
//! fails: see `engine::select`.)

use super::{Engine, Progress};
use crate::io::checkpoint::RunDir;
use crate::job::tiles::Tiling;
use crate::job::{Job, Plan};

use anyhow::Result;
use std::sync::atomic::{AtomicBool, Ordering};

/// A run stopped on request between tiles; the finished tiles are saved.
#[derive(Debug, thiserror::Error)]
#[error("interrupted with {done} of {total} tiles done (saved in {dir}): run the same command again to resume")]
pub struct Interrupted {
    /// Tiles finished (this run and earlier ones).
    pub done: usize,
    /// Tiles this run was to compute.
    pub total: usize,
    /// The run directory.
    pub dir: String,
}

/// What a tiled run needs besides the job and plan.
pub struct TiledRun<'a> {
    /// The engine.
    pub engine: &'a dyn Engine,
    /// How the job is cut.
    pub tiling: Tiling,
    /// The tiles to compute (all, or one shard's).
    pub tiles: Vec<usize>,
    /// Where finished tiles are kept.
    pub store: &'a RunDir,
    /// Set (e.g. by a signal handler) to stop before the next tile.
    pub stop: &'a AtomicBool,
}

impl TiledRun<'_> {
    /// Computes the tiles not yet in the store under `plan`; `tile_job(indices)` is the job of the
    /// instances of one tile (so a map never holds all its instances at once). Returns the number
    /// of tiles found already done.
    pub fn run(
        &self,
        tile_job: &dyn Fn(&[usize]) -> Job,
        plan: &Plan,
        progress: &dyn Progress,
    ) -> Result<usize> {
        let mut resumed = 0;
        for (done, &t) in self.tiles.iter().enumerate() {
            let idx = self.tiling.instances(t);
            if self.store.load_tile(t, idx.len()).is_some() {
                progress.done(idx.len() as u64, 0);
                resumed += 1;
                continue;
            }
            if self.stop.load(Ordering::SeqCst) {
                return Err(Interrupted {
                    done,
                    total: self.tiles.len(),
                    dir: self.store.dir().display().to_string(),
                }
                .into());
            }
            let sub = tile_job(&idx);
            let n = sub.instances.len();
            let records = match self.engine.run(&sub, plan, 0..n, progress) {
                Ok(r) => r,
                Err(first) => {
                    eprintln!(
                        "warning: tile {t} failed on {} ({first:#}): retrying once",
                        self.engine.describe()
                    );
                    self.engine
                        .run(&sub, plan, 0..n, progress)
                        .map_err(|e| e.context(format!("tile {t} failed twice")))?
                }
            };
            self.store.save_tile(t, &records)?;
        }
        Ok(resumed)
    }
}
