//! One product per output directory. A directory that a command writes into is *claimed*: it must be
//! new, empty, or already hold the same product and run (its marker `.magpend-dir.json` says which
//! product, command and settings wrote it, and which files); it is locked for the command's
//! lifetime ([`super::lock`]). Another product's directory, or the same product's with other
//! settings, is refused (naming the first difference) unless `force`, which first removes the old
//! product's files (those its marker lists, its run state `manifest.json` and `tiles/`, stray
//! temporary files); a non-empty directory without a marker is always refused, so nothing is ever
//! written into `/` or a home folder.
//!
//! The claims of this process are listed too, so that a process stopping at once (an interrupt)
//! records what it wrote, or removes a folder it created and wrote nothing into ([`settle_all`]).

use super::lock::{lock_dir, this_command, DirLock, LockError, LOCK_FILE};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};
use std::time::SystemTime;

/// The marker's name inside the directory.
pub const MARKER: &str = ".magpend-dir.json";

/// Run state of a tiled product, removed with the product's files by `force`.
const RUN_STATE: [&str; 2] = ["manifest.json", "tiles"];

/// What the marker of an output directory records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// The product (e.g. `map`, `basins`).
    pub product: String,
    /// The command line that last wrote it (cut to 200 characters).
    pub command: String,
    /// The magpend version.
    pub magpend_version: String,
    /// The files and folders the product wrote (names inside the directory).
    pub files: Vec<String>,
    /// The settings that decide the product (null: not recorded, e.g. a tiled map, whose
    /// `manifest.json` holds its identity).
    #[serde(default, skip_serializing_if = "Value::is_null")]
    pub settings: Value,
}

/// Why a directory cannot be claimed.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// The directory is not empty and is no magpend output directory.
    #[error("{dir} is not empty ({entries} entries) and is not a magpend output directory (no {MARKER})")]
    Foreign {
        /// The directory.
        dir: String,
        /// Entries in it.
        entries: usize,
    },
    /// The directory holds another product.
    #[error("{dir} holds a '{there}' output (written by `{command}`), not '{here}'")]
    OtherProduct {
        /// The directory.
        dir: String,
        /// The product there.
        there: String,
        /// The command that wrote it.
        command: String,
        /// The product to be written.
        here: String,
    },
    /// The directory holds the same product made with other settings.
    #[error("{dir} holds a different '{product}' run ({difference}, there vs here)")]
    OtherRun {
        /// The directory.
        dir: String,
        /// The product.
        product: String,
        /// The first differing setting, `path: there vs here`.
        difference: String,
    },
    /// Another process writes there.
    #[error(transparent)]
    Busy(#[from] LockError),
    /// The directory could not be created, read or cleaned.
    #[error("{what} {path}: {error}")]
    Io {
        /// What failed.
        what: &'static str,
        /// The path.
        path: String,
        /// The OS error.
        error: std::io::Error,
    },
}

/// A claimed output directory: locked until dropped; [`OutputDir::finish`] records the files.
/// Dropped unfinished, a directory that the claim created and that holds nothing but bookkeeping
/// (and perhaps an empty `tiles/`) is removed again (a refused or failed command leaves no empty
/// folder behind).
#[derive(Debug)]
pub struct OutputDir {
    claim: Claim,
    lock: Option<DirLock>,
}

/// What a claim knows: enough to record the files written since, or to undo it.
#[derive(Clone, Debug)]
struct Claim {
    dir: PathBuf,
    marker: Marker,
    started: SystemTime,
    created: bool,
}

/// The claims of this process that are neither finished nor dropped.
static CLAIMS: Mutex<Vec<Claim>> = Mutex::new(Vec::new());

fn claims() -> std::sync::MutexGuard<'static, Vec<Claim>> {
    CLAIMS.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Claim {
    /// Records in the marker every entry written since the claim.
    fn record(&mut self) -> Result<(), OutDirError> {
        let rd = std::fs::read_dir(&self.dir).map_err(io_err("cannot read", &self.dir))?;
        for e in rd.filter_map(|e| e.ok()) {
            let name = e.file_name().to_string_lossy().into_owned();
            let fresh = e
                .metadata()
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= self.started);
            if fresh && !is_bookkeeping(&name) && !self.marker.files.contains(&name) {
                self.marker.files.push(name);
            }
        }
        self.marker.files.sort();
        write_marker(&self.dir, &self.marker)
    }

    /// Removes the directory if the claim created it and nothing but bookkeeping (and an empty
    /// `tiles/`) is in it; whether it did.
    fn undo(&self) -> bool {
        if !self.created {
            return false;
        }
        let no_tiles = entries(&self.dir.join("tiles")).is_ok_and(|n| n.is_empty());
        let only_bookkeeping = entries(&self.dir).is_ok_and(|names| {
            names
                .iter()
                .all(|n| is_bookkeeping(n) || (n == "tiles" && no_tiles))
        });
        if only_bookkeeping {
            let _ = std::fs::remove_dir(self.dir.join("tiles"));
            for name in [MARKER, LOCK_FILE] {
                let _ = std::fs::remove_file(self.dir.join(name));
            }
            let _ = std::fs::remove_dir(&self.dir);
        }
        only_bookkeeping
    }
}

/// For a process about to exit at once: every open claim records the files written since it was
/// made (so that `force` can remove them later), or, if it created its directory and wrote nothing
/// there, removes it. Temporary files should be gone first ([`super::atomic::abandon_all`]).
pub fn settle_all() {
    for claim in claims().iter_mut() {
        if !claim.undo() {
            let _ = claim.record();
        }
    }
}

fn io_err<'a>(
    what: &'static str,
    path: &'a Path,
) -> impl FnOnce(std::io::Error) -> OutDirError + 'a {
    move |error| OutDirError::Io {
        what,
        path: path.display().to_string(),
        error,
    }
}

/// Whether `name` is bookkeeping rather than content (the lock, the marker, temporary files).
fn is_bookkeeping(name: &str) -> bool {
    name == LOCK_FILE
        || name == MARKER
        || name.starts_with(".magpend-write-test-")
        || (name.starts_with('.') && name.contains(".tmp-"))
}

/// The names in `dir` (none if it is not a directory: creating it then says why).
fn entries(dir: &Path) -> Result<Vec<String>, OutDirError> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    match std::fs::read_dir(dir) {
        Ok(rd) => Ok(rd
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(io_err("cannot read", dir)(e)),
    }
}

/// The marker of `dir`, if it has a readable one.
pub fn read_marker(dir: &Path) -> Option<Marker> {
    let text = std::fs::read_to_string(dir.join(MARKER)).ok()?;
    serde_json::from_str(&text).ok()
}

fn write_marker(dir: &Path, marker: &Marker) -> Result<(), OutDirError> {
    let text = serde_json::to_string_pretty(marker).expect("a marker serialises");
    super::atomic::write_atomic(&dir.join(MARKER), text.as_bytes()).map_err(|e| OutDirError::Io {
        what: "cannot write the marker in",
        path: dir.display().to_string(),
        error: std::io::Error::other(format!("{e:#}")),
    })
}

/// Removes `name` in `dir` (a file or a folder), if it is there.
fn remove(dir: &Path, name: &str) -> Result<(), OutDirError> {
    let path = dir.join(name);
    let result = match std::fs::symlink_metadata(&path) {
        Err(_) => return Ok(()),
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(&path),
        Ok(_) => std::fs::remove_file(&path),
    };
    result.map_err(io_err("cannot remove", &path))
}

/// Claims `dir` for `product` whatever its settings (see the module docs): for products whose
/// run identity is kept elsewhere (a tiled map's manifest) or that have none.
pub fn claim(dir: &Path, product: &str, force: bool) -> Result<OutputDir, OutDirError> {
    claim_run(dir, product, &Value::Null, force)
}

/// Claims `dir` for `product` made with `settings` (see the module docs): a directory holding the
/// same product made with other settings is refused unless `force` (null settings, here or
/// there, are not compared).
pub fn claim_run(
    dir: &Path,
    product: &str,
    settings: &Value,
    force: bool,
) -> Result<OutputDir, OutDirError> {
    let shown = || dir.display().to_string();
    let content = |names: &[String]| names.iter().filter(|n| !is_bookkeeping(n)).count();
    // Refuse a foreign directory before writing anything into it (not even the lock).
    let names = entries(dir)?;
    if read_marker(dir).is_none() && content(&names) > 0 {
        return Err(OutDirError::Foreign {
            dir: shown(),
            entries: content(&names),
        });
    }
    let created = !dir.exists();
    std::fs::create_dir_all(dir).map_err(io_err("cannot create output directory", dir))?;
    let lock = lock_dir(dir)?;
    let old = read_marker(dir);
    let names = entries(dir)?;
    let mut files = Vec::new();
    let keep = match &old {
        None if content(&names) > 0 => {
            return Err(OutDirError::Foreign {
                dir: shown(),
                entries: content(&names),
            })
        }
        None => None,
        Some(m) if force => {
            for name in m.files.iter().map(String::as_str).chain(RUN_STATE) {
                if !name.contains('/') && name != LOCK_FILE && name != ".." && name != "." {
                    remove(dir, name)?;
                }
            }
            for name in names
                .iter()
                .filter(|n| n.starts_with('.') && n.contains(".tmp-"))
            {
                remove(dir, name)?;
            }
            None
        }
        Some(m) if m.product != product => {
            return Err(OutDirError::OtherProduct {
                dir: shown(),
                there: m.product.clone(),
                command: m.command.clone(),
                here: product.to_string(),
            })
        }
        Some(m) => {
            let compared = !(m.settings.is_null() || settings.is_null());
            let difference = compared
                .then(|| super::checkpoint::first_difference(&m.settings, settings, ""))
                .flatten();
            if let Some(difference) = difference {
                return Err(OutDirError::OtherRun {
                    dir: shown(),
                    product: product.to_string(),
                    difference: crate::io::text::shorten_words(&difference),
                });
            }
            files = m.files.clone();
            Some(m)
        }
    };
    let marker = Marker {
        product: product.to_string(),
        command: this_command(),
        magpend_version: env!("CARGO_PKG_VERSION").to_string(),
        files,
        settings: settings.clone(),
    };
    // The old marker (with the command that wrote what is there) stays until this one finishes.
    if keep.is_none() {
        write_marker(dir, &marker)?;
    }
    let claim = Claim {
        dir: dir.to_path_buf(),
        marker,
        // A second of slack for file systems with coarse timestamps.
        started: SystemTime::now() - std::time::Duration::from_secs(1),
        created,
    };
    claims().push(claim.clone());
    Ok(OutputDir {
        claim,
        lock: Some(lock),
    })
}

impl OutputDir {
    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.claim.dir
    }

    /// Records in the marker every entry written since the claim (so that `force` can remove
    /// them later), then releases the lock.
    pub fn finish(mut self) -> Result<(), OutDirError> {
        let result = self.claim.record();
        self.claim.created = false;
        result
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        let mut list = claims();
        if let Some(i) = list.iter().position(|c| c.dir == self.claim.dir) {
            list.remove(i);
        }
        drop(list);
        self.claim.undo();
        self.lock = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_do_not_mix_and_force_replaces() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let d = claim(&dir, "map", false).unwrap();
        std::fs::write(dir.join("label.npy"), b"x").unwrap();
        std::fs::create_dir(dir.join("tiles")).unwrap();
        d.finish().unwrap();
        assert_eq!(read_marker(&dir).unwrap().files, ["label.npy", "tiles"]);
        claim(&dir, "map", false).unwrap();
        let err = claim(&dir, "basins", false).unwrap_err();
        assert!(err.to_string().contains("holds a 'map' output"), "{err}");
        std::fs::write(dir.join("notes.txt"), b"mine").unwrap();
        claim(&dir, "basins", true).unwrap();
        assert!(!dir.join("label.npy").exists() && !dir.join("tiles").exists());
        assert!(
            dir.join("notes.txt").exists(),
            "files not written by magpend are kept"
        );
        assert_eq!(read_marker(&dir).unwrap().product, "basins");
    }

    #[test]
    fn a_foreign_non_empty_directory_is_refused_untouched() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("thesis.tex"), b"...").unwrap();
        for force in [false, true] {
            let err = claim(tmp.path(), "map", force).unwrap_err();
            assert!(
                matches!(err, OutDirError::Foreign { entries: 1, .. }),
                "{err}"
            );
        }
        assert_eq!(entries(tmp.path()).unwrap(), ["thesis.tex"]);
    }
}
