//! The tiled driver: runs a job tile by tile, skipping tiles a run directory already holds, saving
//! each finished tile, stopping cleanly between tiles when asked, and retrying a failed tile once
//! (then handing the rest to a fallback engine when there is one).

use super::{Engine, Progress};
use crate::io::checkpoint::RunDir;
use crate::job::tiles::Tiling;
use crate::job::{Job, Plan, Record};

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
    /// The engine that takes over when `engine` fails twice on a tile (`--backend auto`).
    pub fallback: Option<&'a dyn Engine>,
    /// How the job is cut.
    pub tiling: Tiling,
    /// The tiles to compute (all, or one shard's).
    pub tiles: Vec<usize>,
    /// Where finished tiles are kept (`None`: in memory only).
    pub store: Option<&'a RunDir>,
    /// Set (e.g. by a signal handler) to stop before the next tile.
    pub stop: &'a AtomicBool,
}

/// The outcome of a tiled run.
pub struct TiledRecords {
    /// Without a store: one slot per instance of the job (`None` for other shards' tiles); with a
    /// store: empty (the records are in the tiles, read back band by band when assembling).
    pub records: Vec<Option<Record>>,
    /// Tiles found already done in the run directory.
    pub resumed: usize,
    /// Tiles computed by the fallback engine.
    pub fallback_tiles: usize,
}

impl TiledRun<'_> {
    /// Runs the tiles under `plan`; `tile_job(indices)` is the job of the instances of one tile
    /// (so a map never holds all its instances at once).
    pub fn run(
        &self,
        tile_job: &dyn Fn(&[usize]) -> Job,
        plan: &Plan,
        progress: &dyn Progress,
    ) -> Result<TiledRecords> {
        let slots = if self.store.is_some() {
            0
        } else {
            self.tiling.total()
        };
        let mut out = TiledRecords {
            records: vec![None; slots],
            resumed: 0,
            fallback_tiles: 0,
        };
        let mut engine = self.engine;
        let mut on_fallback = false;
        for (done, &t) in self.tiles.iter().enumerate() {
            let idx = self.tiling.instances(t);
            let saved = self.store.and_then(|s| s.load_tile(t, idx.len()));
            let records = match saved {
                Some(r) => {
                    progress.done(idx.len() as u64, 0);
                    out.resumed += 1;
                    r
                }
                None => {
                    if self.stop.load(Ordering::SeqCst) {
                        return Err(Interrupted {
                            done,
                            total: self.tiles.len(),
                            dir: self
                                .store
                                .map(|s| s.dir().display().to_string())
                                .unwrap_or_default(),
                        }
                        .into());
                    }
                    let sub = tile_job(&idx);
                    let n = sub.instances.len();
                    let r = match engine.run(&sub, plan, 0..n, progress) {
                        Ok(r) => r,
                        Err(first) => {
                            eprintln!(
                                "warning: tile {t} failed on {} ({first:#}): retrying once",
                                engine.describe()
                            );
                            match (engine.run(&sub, plan, 0..n, progress), self.fallback) {
                                (Ok(r), _) => r,
                                (Err(e), Some(fb)) if !on_fallback => {
                                    eprintln!("warning: tile {t} failed again ({e:#}): {} takes over the remaining tiles", fb.describe());
                                    engine = fb;
                                    on_fallback = true;
                                    engine.run(&sub, plan, 0..n, progress)?
                                }
                                (Err(e), _) => {
                                    return Err(e.context(format!("tile {t} failed twice")))
                                }
                            }
                        }
                    };
                    if on_fallback {
                        out.fallback_tiles += 1;
                    }
                    if let Some(s) = self.store {
                        s.save_tile(t, &r)?;
                    }
                    r
                }
            };
            if self.store.is_none() {
                for (&i, r) in idx.iter().zip(records) {
                    out.records[i] = Some(r);
                }
            }
        }
        Ok(out)
    }
}
