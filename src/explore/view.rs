//! Views: what the page shows of the plane. A view is a map (physics, axes, plan) and where its
//! records come from: computed tile by tile into a run directory of the cache (named by a hash of
//! the run's identity, so the same box at the same resolution reopens instantly), or read from the
//! map directory the server was opened on.

use super::command::{self, EngineFlags};
use super::compute::{self, Layers};
use crate::engine::Engine;
use crate::job::tiles::Tiling;
use crate::job::Plan;
use crate::products::map::MapSpec;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Where a view's records come from.
#[derive(Clone, Debug)]
pub enum Source {
    /// Computed into the run directory `dir` of the cache, cut into `tiling`.
    Compute {
        /// The run directory.
        dir: PathBuf,
        /// How the map is cut.
        tiling: Tiling,
    },
    /// Read from the map directory `dir` (read-only), held in memory.
    Load {
        /// The map directory.
        dir: PathBuf,
        /// Its layers.
        layers: std::sync::Arc<Layers>,
    },
}

/// One view of the plane.
#[derive(Clone, Debug)]
pub struct View {
    /// `base` for an opened map directory, else `view-` and 16 hex digits.
    pub id: String,
    /// Physics, axes, initial condition.
    pub spec: MapSpec,
    /// The plan.
    pub plan: Plan,
    /// Where the records come from.
    pub source: Source,
    /// The `magpend map` command that reproduces it.
    pub command: String,
}

/// FNV-1a, 64 bits (view and parameter-file names).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Whether `id` has the shape of a computed view's id.
pub fn is_view_id(id: &str) -> bool {
    id.strip_prefix("view-")
        .is_some_and(|h| h.len() == 16 && h.bytes().all(|b| b.is_ascii_hexdigit()))
}

/// What every view of one server shares: the engine and where commands find the parameter file.
pub struct ViewContext<'a> {
    /// The engine zooms are computed on.
    pub engine: &'a dyn Engine,
    /// Its flags for commands.
    pub flags: EngineFlags,
    /// The cache directory (absolute).
    pub cache: PathBuf,
    /// The `--params` file of commands (`None` for Table 1).
    pub params_file: Option<PathBuf>,
}

impl ViewContext<'_> {
    /// The view computing `spec` under `plan` into the cache.
    pub fn computed(&self, spec: MapSpec, plan: Plan) -> View {
        let tiling = compute::tiling(&spec, self.engine);
        let identity = compute::run_identity(&spec, &plan, self.engine, tiling);
        let id = format!("view-{:016x}", fnv1a(identity.to_string().as_bytes()));
        let command = command::map(
            &spec,
            &plan,
            Some(tiling),
            &self.flags,
            self.params_file.as_deref(),
            &id,
        );
        View {
            source: Source::Compute {
                dir: self.cache.join(&id),
                tiling,
            },
            id,
            spec,
            plan,
            command,
        }
    }

    /// The view of a map read from `dir`.
    pub fn loaded(&self, dir: &Path, map: compute::LoadedMap) -> View {
        let flags = map
            .engine
            .as_ref()
            .map(|e| EngineFlags::from_identity(e, None))
            .unwrap_or_else(|| self.flags.clone());
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "map".into());
        let command = command::map(
            &map.spec,
            &map.plan,
            map.tiling,
            &flags,
            self.params_file.as_deref(),
            &format!("{name}-again"),
        );
        View {
            id: "base".into(),
            spec: map.spec,
            plan: map.plan,
            source: Source::Load {
                dir: dir.to_path_buf(),
                layers: std::sync::Arc::new(map.layers),
            },
            command,
        }
    }
}

impl View {
    /// The directory holding the view's files.
    pub fn dir(&self) -> &Path {
        match &self.source {
            Source::Compute { dir, .. } | Source::Load { dir, .. } => dir,
        }
    }

    /// Tiles the view streams in.
    pub fn tiles(&self) -> usize {
        match &self.source {
            Source::Compute { tiling, .. } => tiling.count(),
            Source::Load { .. } => 1,
        }
    }

    /// Cells in all.
    pub fn cells(&self) -> usize {
        self.spec.f.n * self.spec.im.n
    }

    /// The layers its records have.
    pub fn layers(&self) -> Vec<&'static str> {
        let mut l = vec!["label"];
        if self.plan.lyapunov {
            l.push("lyapunov");
        }
        l.extend(["periods", "mean_theta", "amplitude"]);
        l
    }

    /// The description the page gets.
    pub fn describe(&self) -> Value {
        let s = &self.spec;
        let files: Vec<String> = [
            "figure.png",
            "map.png",
            "meta.json",
            "label.npy",
            "summary.csv",
        ]
        .iter()
        .filter(|n| self.dir().join(n).is_file())
        .map(|n| n.to_string())
        .collect();
        json!({
            "id": self.id,
            "f": s.f,
            "im": s.im,
            "ic": s.ic,
            "model": s.model,
            "current": s.current,
            "duty": s.duty,
            "params": s.params.name,
            "plan": self.plan,
            "lyapunov": self.plan.lyapunov,
            "layers": self.layers(),
            "tiles_total": self.tiles(),
            "cells_total": self.cells(),
            "source": match self.source { Source::Compute { .. } => "cache", Source::Load { .. } => "map directory" },
            "title": format!(
                "model {}, {} current{}, IC ({}, {})",
                s.model.name(),
                s.current.name(),
                if s.current == crate::model::CurrentKind::Square { format!(" (duty {})", s.duty) } else { String::new() },
                s.ic[0],
                s.ic[1]
            ),
            "files": files,
            "command": self.command,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_ids_are_recognised() {
        assert!(is_view_id("view-0123456789abcdef"));
        assert!(!is_view_id("view-0123456789abcde"));
        assert!(!is_view_id("view-../../etc/pass"));
        assert!(!is_view_id("base"));
    }
}
