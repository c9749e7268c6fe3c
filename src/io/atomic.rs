//! Atomic file output: write to a temporary name in the same directory, then rename. The
//! temporary files being written are listed, so that a process stopping at once (an interrupt)
//! removes them first ([`abandon_all`]).

use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The temporary files being written by this process, and whether it is stopping.
struct InFlight {
    files: Vec<PathBuf>,
    abandoned: bool,
}

static IN_FLIGHT: Mutex<InFlight> = Mutex::new(InFlight {
    files: Vec::new(),
    abandoned: false,
});

fn in_flight() -> MutexGuard<'static, InFlight> {
    IN_FLIGHT.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Creates the temporary file `tmp` and lists it (refused once the process is stopping).
fn begin(tmp: &Path) -> std::io::Result<std::fs::File> {
    let mut list = in_flight();
    if list.abandoned {
        return Err(std::io::Error::other("interrupted"));
    }
    let file = std::fs::File::create(tmp)?;
    list.files.push(tmp.to_path_buf());
    Ok(file)
}

/// Renames `tmp` to `path` (`None`: removes it) and unlists it; a failed rename removes it too.
fn end(tmp: &Path, path: Option<&Path>) -> std::io::Result<()> {
    let mut list = in_flight();
    let result = match path {
        Some(_) if list.abandoned => Err(std::io::Error::other("interrupted")),
        Some(path) => std::fs::rename(tmp, path),
        None => Ok(()),
    };
    if result.is_err() || path.is_none() {
        let _ = std::fs::remove_file(tmp);
    }
    list.files.retain(|t| t != tmp);
    result
}

/// Removes every temporary file being written and refuses new ones: for a process about to exit
/// at once (no later write of this process completes). Returns how many were removed.
pub fn abandon_all() -> usize {
    let mut list = in_flight();
    list.abandoned = true;
    for tmp in &list.files {
        let _ = std::fs::remove_file(tmp);
    }
    let n = list.files.len();
    list.files.clear();
    n
}

/// Creates `dir` (and parents) and checks that a file can be written there.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let probe = dir.join(format!(".magpend-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes).map_err(Into::into))
}

/// Writes to `path` atomically through a writer callback; on error nothing is left behind.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    let tmp = temp_name(path);
    let file = begin(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
    let result = (|| -> Result<()> {
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        Ok(())
    })();
    let result = match result {
        Ok(()) => end(&tmp, Some(path)).map_err(Into::into),
        Err(e) => {
            let _ = end(&tmp, None);
            Err(e)
        }
    };
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// A file being written under a temporary name; [`AtomicFile::commit`] renames it into place, and
/// dropping it uncommitted removes it (several can be open at once, e.g. streamed arrays).
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let tmp = temp_name(path);
        let file = begin(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            writer: Some(std::io::BufWriter::new(file)),
        })
    }

    /// Appends bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let w = self.writer.as_mut().expect("open until committed");
        w.write_all(bytes)
            .with_context(|| format!("cannot write {}", self.path.display()))
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("open until committed");
        let result = (|| -> Result<()> {
            let file = w.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            Ok(())
        })();
        let result = match result {
            Ok(()) => end(&self.tmp, Some(&self.path)).map_err(Into::into),
            Err(e) => {
                let _ = end(&self.tmp, None);
                Err(e)
            }
        };
        result.with_context(|| format!("cannot write {}", self.path.display()))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = end(&self.tmp, None);
        }
    }
}
