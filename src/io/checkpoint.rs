//! The run directory of a tiled job: `manifest.json` (what is computed: product spec, plan, engine,
//! tiling, shard) and `tiles/tile-NNNNNN.rec`, one checksummed file of records per finished tile,
//! each written atomically. [`RunDir`] is the on-disk [`TileStore`]: a run finds the tiles already
//! there and skips them; a file that fails its checksum, or that was computed for another job
//! (every tile carries the hash of the manifest's identity: spec, plan, engine, tiling, and its
//! tile index), is reported as [`Stored::Damaged`] (the driver tells the observer and recomputes
//! it), never used. Tiles without a manifest are never adopted: such a directory is refused.

use super::atomic::write_atomic;
use crate::job::tiles::{Shard, Tiling};
use crate::job::{Record, Stored, TileStore};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What a run directory holds; two runs are the same job when their `identity` is equal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The magpend version that wrote it.
    pub magpend_version: String,
    /// Everything that decides the records: `kind` (e.g. "map"), `spec`, `plan`, `engine`, `tiling`.
    pub identity: Value,
    /// The tiling (also inside `identity`), typed.
    pub tiling: Tiling,
    /// The shard this directory computes.
    pub shard: Shard,
}

impl Manifest {
    /// A manifest for a product of `kind` with its `spec`, `plan` and `engine` identity.
    pub fn new(
        kind: &str,
        spec: Value,
        plan: Value,
        engine: Value,
        tiling: Tiling,
        shard: Shard,
    ) -> Self {
        Manifest {
            magpend_version: env!("CARGO_PKG_VERSION").to_string(),
            identity: serde_json::json!({"kind": kind, "spec": spec, "plan": plan, "engine": engine, "tiling": tiling}),
            tiling,
            shard,
        }
    }

    /// The product kind.
    pub fn kind(&self) -> &str {
        self.identity["kind"].as_str().unwrap_or("")
    }

    /// The hash of the identity that every tile of this run carries.
    pub fn identity_hash(&self) -> u64 {
        checksum(&serde_json::to_vec(&self.identity).expect("a JSON value serialises"))
    }
}

/// The first setting in which `a` and `b` differ, as `path: a vs b`.
pub fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                first_difference(
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                    &p,
                )
            })
        }
        _ if a == b => None,
        _ => Some(format!("{path}: {a} vs {b}")),
    }
}

const MAGIC: &[u8; 8] = b"MPTILE02";
const RECORD_BYTES: usize = 1 + 4 + 7 * 8;
/// Magic, tile index, record count, payload checksum, identity hash.
const HEADER_BYTES: usize = 8 + 4 * 8;

/// Bytes of the tile file of `records` records.
pub fn tile_file_bytes(records: usize) -> u64 {
    (HEADER_BYTES + records * RECORD_BYTES) as u64
}

/// FNV-1a, 64 bits.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

fn encode(tile: usize, identity: u64, records: &[Record]) -> Vec<u8> {
    let mut payload = Vec::with_capacity(records.len() * RECORD_BYTES);
    for r in records {
        payload.push(r.label as u8);
        payload.extend_from_slice(&r.periods.to_le_bytes());
        for v in [
            r.mean_theta,
            r.amplitude,
            r.lyapunov,
            r.final_state[0],
            r.final_state[1],
            r.poincare[0],
            r.poincare[1],
        ] {
            payload.extend_from_slice(&v.to_le_bytes());
        }
    }
    let mut out = Vec::with_capacity(HEADER_BYTES + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(tile as u64).to_le_bytes());
    out.extend_from_slice(&(records.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&payload).to_le_bytes());
    out.extend_from_slice(&identity.to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Decodes a tile file of the job whose identity hash is `identity`; `Err` names what is wrong
/// with it.
fn decode(bytes: &[u8], tile: usize, count: usize, identity: u64) -> Result<Vec<Record>, String> {
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
    if bytes.len() < HEADER_BYTES || &bytes[..8] != MAGIC {
        return Err("not a magpend tile file".into());
    }
    if u64_at(8) != tile as u64 || u64_at(16) != count as u64 {
        return Err(format!(
            "holds tile {} with {} records, expected tile {tile} with {count}",
            u64_at(8),
            u64_at(16)
        ));
    }
    if u64_at(32) != identity {
        return Err(format!(
            "was computed for another job (identity {:016x}, this run's is {identity:016x})",
            u64_at(32)
        ));
    }
    let payload = &bytes[HEADER_BYTES..];
    if payload.len() != count * RECORD_BYTES {
        return Err(format!(
            "truncated: {} payload bytes, expected {}",
            payload.len(),
            count * RECORD_BYTES
        ));
    }
    if checksum(payload) != u64_at(24) {
        return Err("checksum mismatch".into());
    }
    Ok(payload
        .chunks_exact(RECORD_BYTES)
        .map(|c| {
            let f = |i: usize| {
                f64::from_le_bytes(c[5 + 8 * i..13 + 8 * i].try_into().expect("8 bytes"))
            };
            Record {
                label: c[0] as i8,
                periods: u32::from_le_bytes(c[1..5].try_into().expect("4 bytes")),
                mean_theta: f(0),
                amplitude: f(1),
                lyapunov: f(2),
                final_state: [f(3), f(4)],
                poincare: [f(5), f(6)],
            }
        })
        .collect())
}

/// Why a run directory cannot be opened for a run.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The directory holds another job's run.
    #[error("{dir} holds a different run ({difference}, there vs here)")]
    Mismatch {
        /// The directory.
        dir: String,
        /// The first differing setting, `path: there vs here`.
        difference: String,
    },
    /// The directory holds another shard of the same job.
    #[error("{dir} holds shard {}/{}, not {}/{}", .stored.index, .stored.count, .wanted.index, .wanted.count)]
    OtherShard {
        /// The directory.
        dir: String,
        /// The shard it holds.
        stored: Shard,
        /// The shard asked for.
        wanted: Shard,
    },
    /// The directory holds tiles but no manifest saying which job they belong to.
    #[error(
        "{dir} holds {tiles} tile file(s) but no {MANIFEST}: which job they belong to is unknown"
    )]
    Orphans {
        /// The directory.
        dir: String,
        /// Tile files found.
        tiles: usize,
    },
    /// A run was to be resumed but the directory holds none.
    #[error("{dir} holds no run to resume (no {MANIFEST})")]
    NothingToResume {
        /// The directory.
        dir: String,
    },
    /// The manifest could not be read or written, or the directory not created.
    #[error("{0:#}")]
    Io(anyhow::Error),
}

/// An open run directory.
#[derive(Debug)]
pub struct RunDir {
    dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// The manifest's identity hash, which its tiles carry.
    hash: u64,
}

const MANIFEST: &str = "manifest.json";

impl RunDir {
    /// Opens `dir` for `manifest`: a directory with no manifest starts a new run (unless `resume` is
    /// required); one with a manifest continues it if the job is the same, and is refused, naming the
    /// first differing setting, if not.
    pub fn open(dir: &Path, manifest: Manifest, resume: bool) -> Result<Self, RunDirError> {
        let path = dir.join(MANIFEST);
        let shown = || dir.display().to_string();
        if path.exists() {
            let old = Self::read_manifest(dir).map_err(RunDirError::Io)?;
            if let Some(difference) = first_difference(&old.identity, &manifest.identity, "") {
                return Err(RunDirError::Mismatch {
                    dir: shown(),
                    difference,
                });
            }
            if old.shard != manifest.shard {
                return Err(RunDirError::OtherShard {
                    dir: shown(),
                    stored: old.shard,
                    wanted: manifest.shard,
                });
            }
        } else {
            if resume {
                return Err(RunDirError::NothingToResume { dir: shown() });
            }
            let tiles = std::fs::read_dir(dir.join("tiles"))
                .map(|rd| rd.filter_map(|e| e.ok()).count())
                .unwrap_or(0);
            if tiles > 0 {
                return Err(RunDirError::Orphans {
                    dir: shown(),
                    tiles,
                });
            }
            create_tiles_dir(dir).map_err(RunDirError::Io)?;
            serde_json::to_string_pretty(&manifest)
                .map_err(anyhow::Error::from)
                .and_then(|text| write_atomic(&path, text.as_bytes()))
                .map_err(RunDirError::Io)?;
        }
        create_tiles_dir(dir).map_err(RunDirError::Io)?;
        Ok(RunDir {
            dir: dir.to_path_buf(),
            hash: manifest.identity_hash(),
            manifest,
        })
    }

    /// Reads the manifest of the run in `dir`.
    pub fn read_manifest(dir: &Path) -> Result<Manifest> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not a magpend manifest", path.display()))
    }

    /// Opens an existing run read-only (for `merge`).
    pub fn existing(dir: &Path) -> Result<Self> {
        let manifest = Self::read_manifest(dir)?;
        Ok(RunDir {
            dir: dir.to_path_buf(),
            hash: manifest.identity_hash(),
            manifest,
        })
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn tile_path(&self, tile: usize) -> PathBuf {
        self.dir.join("tiles").join(format!("tile-{tile:06}.rec"))
    }

    /// Whether a file for tile `tile` is there (its checksum is checked when it is read).
    pub fn has_tile(&self, tile: usize) -> bool {
        self.tile_path(tile).is_file()
    }
}

fn create_tiles_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir.join("tiles"))
        .with_context(|| format!("cannot create {}/tiles", dir.display()))
}

impl TileStore for RunDir {
    fn tiling(&self) -> Tiling {
        self.manifest.tiling
    }

    /// The records of finished tile `tile` (of `count` instances); a file that fails to decode
    /// is [`Stored::Damaged`].
    fn load(&self, tile: usize, count: usize) -> Stored {
        let path = self.tile_path(tile);
        let Ok(bytes) = std::fs::read(&path) else {
            return Stored::Missing;
        };
        match decode(&bytes, tile, count, self.hash) {
            Ok(records) => Stored::Found(records),
            Err(why) => Stored::Damaged {
                location: path.display().to_string(),
                why,
            },
        }
    }

    fn contains(&self, tile: usize) -> bool {
        self.has_tile(tile)
    }

    /// Writes the records of tile `tile` atomically.
    fn save(&self, tile: usize, records: &[Record]) -> Result<()> {
        write_atomic(&self.tile_path(tile), &encode(tile, self.hash, records))
    }

    fn location(&self) -> String {
        self.dir.display().to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(i: usize) -> Record {
        Record {
            label: (i % 12) as i8 - 1,
            mean_theta: i as f64 * 0.1,
            amplitude: -0.5,
            lyapunov: f64::NAN,
            periods: 300 + i as u32,
            final_state: [1.0, f64::INFINITY],
            poincare: [-2.0, 3.5],
        }
    }

    #[test]
    fn tiles_round_trip_and_damage_is_detected() {
        let recs: Vec<Record> = (0..13).map(record).collect();
        let bytes = encode(5, 77, &recs);
        let back = decode(&bytes, 5, 13, 77).unwrap();
        for (a, b) in recs.iter().zip(&back) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
        }
        assert!(decode(&bytes[..bytes.len() - 3], 5, 13, 77)
            .unwrap_err()
            .contains("truncated"));
        assert!(decode(&bytes, 6, 13, 77).is_err());
        assert!(decode(&bytes, 5, 13, 78)
            .unwrap_err()
            .contains("another job"));
        let mut flipped = bytes.clone();
        flipped[HEADER_BYTES + 20] ^= 1;
        assert_eq!(
            decode(&flipped, 5, 13, 77).unwrap_err(),
            "checksum mismatch"
        );
    }

    #[test]
    fn first_difference_names_the_setting() {
        let a = serde_json::json!({"plan": {"samples": 64, "tol": {"theta": 1e-4}}, "kind": "map"});
        let b = serde_json::json!({"plan": {"samples": 32, "tol": {"theta": 1e-4}}, "kind": "map"});
        assert_eq!(
            first_difference(&a, &b, "").unwrap(),
            "plan.samples: 64 vs 32"
        );
        assert_eq!(first_difference(&a, &a, ""), None);
    }
}
