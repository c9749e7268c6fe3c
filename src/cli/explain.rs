//! What to do about a library error, in CLI terms: the library's typed errors name values, and
//! here the flags and commands that fix them are added.

use crate::io::checkpoint::RunDirError;
use crate::io::outdir::OutDirError;
use crate::job::cost::CostError;
use crate::products::driver::ProductError;
use crate::products::map::MapError;
use crate::products::trajectory::TrajectoryError;
use anyhow::anyhow;

/// `e` with the CLI's advice where the library's error calls for it (only when the typed error is
/// the outermost one, so context added on the way keeps its place). A product's refusal
/// ([`ProductError`]) is already in the CLI's words; a folder or a cost gets what to type.
pub fn explain(e: anyhow::Error) -> anyhow::Error {
    let e = match e.downcast::<ProductError>() {
        Ok(ProductError::Invalid(text)) => return anyhow!(text),
        Ok(ProductError::Folder(o)) => return anyhow!(out_dir_advice(&o)),
        Ok(ProductError::Cost(c)) => return anyhow!(cost_advice(&c)),
        Ok(ProductError::Failed(inner)) => return explain(inner),
        Ok(interrupted @ ProductError::Interrupted { .. }) => return anyhow!(interrupted),
        Err(e) => e,
    };
    let Some(top) = e.chain().next() else {
        return e;
    };
    if let Some(m) = top.downcast_ref::<MapError>() {
        if let Some(text) = map_advice(m) {
            return anyhow!(text);
        }
    } else if let Some(r) = top.downcast_ref::<RunDirError>() {
        return anyhow!(run_dir_advice(r));
    } else if let Some(c) = top.downcast_ref::<CostError>() {
        return anyhow!(cost_advice(c));
    } else if let Some(o) = top.downcast_ref::<OutDirError>() {
        return anyhow!(out_dir_advice(o));
    } else if let Some(g) = top.downcast_ref::<crate::engine::gpu::GpuError>() {
        return anyhow!(gpu_advice(g));
    } else if let Some(t) = top.downcast_ref::<TrajectoryError>() {
        return anyhow!(trajectory_advice(t));
    }
    e
}

fn cost_advice(e: &CostError) -> String {
    match e {
        CostError::StepsPerPeriod { .. } => format!("{e}: raise --dt-max or the frequency"),
        CostError::Periods { .. } => format!("{e}: reduce --transient or --samples"),
        CostError::TooManySteps { .. } => format!(
            "{e}: reduce the grid, --transient/--max-periods/--max-time or --samples, shard the map, or raise --max-steps"
        ),
        CostError::TooMuchMemory { .. } => {
            format!("{e}: reduce --samples, --min-steps or the grid")
        }
    }
}

fn out_dir_advice(e: &OutDirError) -> String {
    match e {
        OutDirError::Foreign { .. } => format!("{e}: expected a new or empty --out"),
        OutDirError::OtherProduct { .. } => {
            format!("{e}: use another --out, or --force to replace it")
        }
        OutDirError::OtherRun { .. } => {
            format!("{e}: use another --out, or --force to replace it")
        }
        OutDirError::Busy(_) => format!("{e}: wait for it to finish or use another --out"),
        OutDirError::Io { .. } => e.to_string(),
    }
}

fn run_dir_advice(e: &RunDirError) -> String {
    match e {
        RunDirError::Mismatch { .. } => {
            format!("{e}: use another --out, or --force to start afresh")
        }
        RunDirError::Orphans { .. } => {
            format!("{e}: use another --out, or --force to remove them")
        }
        RunDirError::OtherShard { .. } => format!("{e}: use another --out"),
        RunDirError::NothingToResume { .. } => format!("--resume: {e}"),
        RunDirError::Io(_) => e.to_string(),
    }
}

fn map_advice(e: &MapError) -> Option<String> {
    // The map's other errors are refusals already in the CLI's words (`ProductError::Invalid`).
    Some(match e {
        MapError::RunDir(r) => run_dir_advice(r),
        MapError::Interrupted { .. } => format!("{e}: run the same command again to resume"),
        _ => return None,
    })
}

fn gpu_advice(e: &crate::engine::gpu::GpuError) -> String {
    use crate::engine::gpu::GpuError;
    match e {
        GpuError::NoHardware | GpuError::NoSuchIndex { .. } | GpuError::NoSuchName { .. } => {
            format!("{e} (see `magpend devices`)")
        }
        _ => e.to_string(),
    }
}

fn trajectory_advice(e: &TrajectoryError) -> String {
    match e {
        TrajectoryError::Diverged => format!("{e}: check the parameter set and --dt-max"),
        // Refused before the run, in the CLI's words (see `products::trajectory`).
        _ => e.to_string(),
    }
}
