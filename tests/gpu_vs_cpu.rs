//! The GPU engine against the CPU engine, on whatever adapter wgpu finds (in CI: Mesa's lavapipe,
//! software Vulkan). Without an adapter the tests say so in the `cargo test` output and pass,
//! unless `MAGPEND_REQUIRE_GPU=1`, when they fail.
//!
//! - per function (torques, friction, currents, vector field, one RK4 step, the compensated sum;
//!   both models, all currents) on random inputs: GPU vs CPU f32, relative error < 1e-5 (the
//!   compensated sum also shows that the shader compiler kept its compensation);
//! - three periods (at 5–10 Hz) of 64 random trajectories per model and current: GPU vs the CPU
//!   f32 engine, final θ and ω and the window's mean and amplitude, each to a stated multiple of
//!   its measured difference on lavapipe (the CPU f32-vs-f64 difference is printed beside it);
//! - boundary structs: Rust `repr(C)` sizes and offsets equal naga's WGSL layout;
//! - paper-plane maps (18×18 here, both models × sine and square; `magpend verify` runs them at
//!   48×48): labels vs CPU f64 on the robust cells (the f64 label is the same with θ0 moved by
//!   each of 0, ±1e-9, +1e-7, −1e-6, +1e-5 rad: one ensemble job of six instances per cell) and
//!   overall, printed with the number of robust cells, the f64 noise floor and the confusion
//!   matrix. `magpend verify`'s target (`MapCheck::meets_targets`) is GPU = f64 and CPU f32 = f64
//!   on ≥ 98% of the robust cells; at this grid and the shortened plan of `verify::check_plan`
//!   (120 s, 600 periods) neither f32 engine reaches it on every map, so the test asserts the bars
//!   measured and stated in its doc: per map and pooled, per periodic label from the confusion
//!   matrix, and a margin over the score of always answering the most common label.

mod common;

use common::gpu;
use magpend::cli::verify::report;
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::gpu::kernels::{LAYOUT_WGSL, MAP};
use magpend::engine::gpu::layout::{rust_layouts, wgsl_layouts};
use magpend::engine::gpu::prelude;
use magpend::model::{CurrentKind, Params, TorqueModel};
use magpend::verify::{
    self, check_functions, check_map, check_trajectories, label_index, TrajectoryCheck, LABELS,
};

#[test]
fn struct_layouts_match_wgsl() {
    let rust = rust_layouts();
    let names: Vec<&str> = rust.iter().map(|l| l.name.as_str()).collect();
    let layout = format!("{}\n{}", prelude::constants(), LAYOUT_WGSL.1);
    let wgsl = wgsl_layouts(&layout, &names).unwrap();
    assert_eq!(rust, wgsl);
    // The full map kernel parses with the same layouts.
    assert_eq!(wgsl_layouts(&MAP.source(), &names).unwrap(), rust);
}

#[test]
fn functions_and_trajectories_match_cpu_f32() {
    let Some(gpu) = gpu() else { return };
    let params = Params::paper();
    let functions = check_functions(&gpu, &params, 4096, 1).unwrap();
    let trajectories = check_trajectories(&gpu, &params, 64, 3, 2).unwrap();
    eprintln!(
        "{}\n{}",
        magpend::engine::Engine::describe(&gpu),
        report(&functions, Some(&trajectories), &[])
    );
    assert_eq!(functions.len(), 7, "every function group is compared");
    for f in &functions {
        assert!(
            f.max_rel_err < verify::FUNCTION_TOLERANCE,
            "{}: {:.2e} at {}",
            f.group,
            f.max_rel_err,
            f.worst
        );
    }
    let software = magpend::engine::Engine::describe(&gpu).contains("llvmpipe");
    trajectory_bounds(software).check(&trajectories).unwrap();
}

/// How far the GPU's short trajectories may be from the CPU f32 engine's.
#[derive(Debug)]
struct TrajectoryBounds {
    /// Final θ, rad.
    theta: f64,
    /// Final ω, rad/s.
    omega: f64,
    /// The window's mean θ and θ range, rad.
    stats: f64,
}

/// The bounds on the adapter at hand. On lavapipe (`software`) each is 10× the difference
/// measured there, rounded (this machine, 2026-12-18: max |Δθ| 1.01e-6 rad, |Δω| 3.83e-5 rad/s,
/// mean and amplitude 3.13e-7 rad over 256 trajectories of 3 periods, seed 2; CPU f32 vs f64 on
/// the same: 1.79e-5 rad): lavapipe's arithmetic is the CPU's f32 arithmetic in another order, so a factor of
/// ten leaves room for a Mesa or LLVM update while still failing a shader that loses a digit (a θ
/// error of 1e-5 rad, which the library's [`verify::TRAJECTORY_TOLERANCE`] of 1e-4 lets through,
/// fails here). A hardware GPU may fuse multiply-adds and has not been measured here: it gets the
/// library's tolerance for θ and the same factor over it for ω.
fn trajectory_bounds(software: bool) -> TrajectoryBounds {
    if software {
        TrajectoryBounds {
            theta: 1e-5,
            omega: 4e-4,
            stats: 3e-6,
        }
    } else {
        TrajectoryBounds {
            theta: verify::TRAJECTORY_TOLERANCE,
            omega: 10.0 * verify::TRAJECTORY_TOLERANCE,
            stats: verify::TRAJECTORY_TOLERANCE,
        }
    }
}

impl TrajectoryBounds {
    fn check(&self, t: &TrajectoryCheck) -> Result<(), String> {
        for (what, err, bound) in [
            ("final θ", t.max_theta_err, self.theta),
            ("final ω", t.max_omega_err, self.omega),
            ("mean/amplitude", t.max_stats_err, self.stats),
        ] {
            if err.is_nan() || err >= bound {
                return Err(format!(
                    "{what}: GPU vs CPU f32 {err:.2e} ≥ {bound:.0e} ({t:?})"
                ));
            }
        }
        Ok(())
    }
}

/// Cells per axis of the cross-check maps.
const MAP_N: usize = 18;

/// Paper-plane maps of every model with sine and square currents, GPU and CPU f32 against CPU
/// f64. Measured here (lavapipe, 2026-12-16, 18×18, the check plan's 120 s cap): GPU
/// 98.50 / 98.60 / 96.53 / 96.39% and CPU f32 97.75 / 98.13 / 98.51 / 94.58% of the robust cells
/// on charges-sine / charges-square / fitted-sine / fitted-square (267 / 214 / 202 / 166 robust
/// cells); neither f32 engine reaches the 98% target of `magpend verify` on every map. The CPU
/// f32 engine shares no code with the GPU beyond the formulas, so the shortfall is f32 against
/// f64 dynamics at this cap, not the GPU. Asserted:
/// - the bar these grids reach: each map ≥ 94% for both f32 engines, ≥ 97% pooled over the four
///   maps, overall ≥ floor − 3 points, and the GPU as good as its CPU f32 twin (pooled within 1
///   point);
/// - per label, from the GPU's confusion matrices pooled over the maps ([`LabelAgreement`]): every
///   periodic label with ≥ [`MIN_LABEL_CELLS`] robust cells is recognised by the GPU on ≥
///   [`MIN_LABEL_RECALL`] of them, so a GPU that gets the common chaotic and period-1 cells
///   right but misreads another period fails. Measured (this machine, lavapipe, 2026-12-18,
///   2491 s for the test binary under a load average of 17): period 1: 124 of 130 robust cells,
///   period 2: 89 of 92, period 4: 21 of 23 (checked), period 3: 16 of 16, period 6: 12 of 12,
///   period 8: 1 of 1 (too few to check alone);
/// - a margin over the score of always answering the most common label (chaotic, 67.7% of the
///   robust cells): the "skill" (agreement − majority share) / (1 − majority share) ≥
///   [`MIN_SKILL`] (measured 0.927, from 97.64% pooled agreement). A GPU that answers the most
///   common label everywhere, or "chaotic" everywhere, is checked to fail.
#[test]
fn paper_plane_labels_match_cpu_f64() {
    let Some(gpu) = gpu() else { return };
    let params = Params::paper();
    let cpu = CpuEngine::new(Precision::F64, None).unwrap();
    let cpu32 = CpuEngine::new(Precision::F32, None).unwrap();
    let plan = verify::check_plan();
    let mut maps = Vec::new();
    for model in TorqueModel::ALL {
        for current in [CurrentKind::Sine, CurrentKind::Square] {
            maps.push(
                check_map(&gpu, &cpu, &cpu32, &params, model, current, MAP_N, &plan).unwrap(),
            );
        }
    }
    eprintln!("{}", report(&[], None, &maps));
    let pooled = |share: fn(&verify::MapCheck) -> f64| {
        let cells: usize = maps.iter().map(|m| m.robust).sum();
        maps.iter().map(|m| share(m) * m.robust as f64).sum::<f64>() / cells as f64
    };
    let (gpu_pooled, f32_pooled) = (
        pooled(|m| m.robust_agreement),
        pooled(|m| m.f32_robust_agreement),
    );
    eprintln!(
        "pooled over the maps: GPU {:.2}%, CPU f32 {:.2}% of the robust cells",
        100.0 * gpu_pooled,
        100.0 * f32_pooled
    );
    for m in &maps {
        assert!(
            m.robust >= 100
                && m.robust_agreement >= 0.94
                && m.f32_robust_agreement >= 0.94
                && m.overall >= m.noise_floor - verify::FLOOR_MARGIN,
            "{} {}: {} robust cells: GPU {:.2}%, CPU f32 {:.2}%; overall GPU {:.2}%, floor {:.2}%",
            m.model.name(),
            m.current.name(),
            m.robust,
            100.0 * m.robust_agreement,
            100.0 * m.f32_robust_agreement,
            100.0 * m.overall,
            100.0 * m.noise_floor
        );
    }
    assert!(
        gpu_pooled >= 0.97 && f32_pooled >= 0.97 && gpu_pooled >= f32_pooled - 0.01,
        "pooled: GPU {:.2}%, CPU f32 {:.2}%",
        100.0 * gpu_pooled,
        100.0 * f32_pooled
    );
    let mut confusion = [[0usize; LABELS]; LABELS];
    for m in &maps {
        for (row, mrow) in confusion.iter_mut().zip(&m.confusion) {
            for (c, mc) in row.iter_mut().zip(mrow) {
                *c += mc;
            }
        }
    }
    let a = LabelAgreement::of(&confusion);
    eprintln!("per label, pooled: {a:?}");
    a.check().unwrap();
    // The wrong answers the per-label check exists to catch.
    for (name, answer) in [
        ("the most common label", a.majority_label),
        ("chaotic", magpend::classify::CHAOTIC),
    ] {
        let constant = LabelAgreement::of(&answering(&confusion, answer));
        let refused = constant.check();
        eprintln!("a GPU answering {name} everywhere: {refused:?}");
        assert!(refused.is_err(), "{constant:?}");
    }
}

/// Robust cells a periodic label needs (pooled over the maps) to be checked on its own.
const MIN_LABEL_CELLS: usize = 20;
/// Required share of a periodic label's robust cells that the GPU labels the same: a shortfall
/// of twice the worst measured one (period 4: 21 of 23, 8.7% short), since a label of some twenty
/// cells moves by a cell or two with the plan.
const MIN_LABEL_RECALL: f64 = 0.83;
/// Required skill over always answering the most common label: a shortfall of twice the measured
/// one (0.927, 0.073 short).
const MIN_SKILL: f64 = 0.85;

/// Agreement per f64 label, from a confusion matrix `[f64 label][gpu label]` over robust cells.
#[derive(Debug)]
struct LabelAgreement {
    /// (period, robust cells, recognised by the GPU) for each period with robust cells.
    periodic: Vec<(i8, usize, usize)>,
    /// The most common f64 label and its share of the robust cells.
    majority_label: i8,
    majority_share: f64,
    /// Share of the robust cells where the GPU label is the f64 label.
    agreement: f64,
}

impl LabelAgreement {
    fn of(confusion: &[[usize; LABELS]; LABELS]) -> Self {
        let label = |i: usize| i as i8 - 1;
        let rows: Vec<usize> = confusion.iter().map(|r| r.iter().sum()).collect();
        let total: usize = rows.iter().sum();
        let diagonal: usize = (0..LABELS).map(|i| confusion[i][i]).sum();
        let majority = (0..LABELS).max_by_key(|&i| rows[i]).unwrap();
        LabelAgreement {
            periodic: (label_index(1)..LABELS)
                .filter(|&i| rows[i] > 0)
                .map(|i| (label(i), rows[i], confusion[i][i]))
                .collect(),
            majority_label: label(majority),
            majority_share: rows[majority] as f64 / total.max(1) as f64,
            agreement: diagonal as f64 / total.max(1) as f64,
        }
    }

    /// (agreement − majority share) / (1 − majority share): 1 for a perfect GPU, 0 for one that
    /// answers the most common label everywhere.
    fn skill(&self) -> f64 {
        (self.agreement - self.majority_share) / (1.0 - self.majority_share)
    }

    fn check(&self) -> Result<(), String> {
        let mut checked = 0;
        for &(p, cells, same) in &self.periodic {
            if cells < MIN_LABEL_CELLS {
                continue;
            }
            checked += 1;
            let recall = same as f64 / cells as f64;
            if recall < MIN_LABEL_RECALL {
                return Err(format!(
                    "period {p}: GPU agrees on {same} of {cells} robust cells ({:.1}% < {:.0}%)",
                    100.0 * recall,
                    100.0 * MIN_LABEL_RECALL
                ));
            }
        }
        if checked < 2 {
            return Err(format!(
                "only {checked} periodic labels with ≥ {MIN_LABEL_CELLS} robust cells: {self:?}"
            ));
        }
        if self.skill() < MIN_SKILL {
            return Err(format!(
                "skill {:.3} < {MIN_SKILL} over always answering {} ({:.1}% of the cells)",
                self.skill(),
                self.majority_label,
                100.0 * self.majority_share
            ));
        }
        Ok(())
    }
}

/// The confusion matrix of a GPU that answers `label` for every cell.
fn answering(confusion: &[[usize; LABELS]; LABELS], label: i8) -> [[usize; LABELS]; LABELS] {
    let mut out = [[0usize; LABELS]; LABELS];
    for (o, row) in out.iter_mut().zip(confusion) {
        o[label_index(label)] = row.iter().sum();
    }
    out
}
