//! Per-cell ensembles (`map --ensemble K`): K = 1 is the ordinary map byte for byte, D = 0 gives
//! confidence 1 everywhere, a sharded and merged ensemble map equals the unsharded one, the
//! counts add up, and on a 12×12 map of the paper plane's periodic bands (charges, sine, K = 6) the
//! cells of confidence 1 on the CPU f64 engine have the same most frequent label on the GPU (≥ 98%,
//! periodic cells counted apart).

mod common;

use common::{gpu, magpend};
use magpend::classify::CHAOTIC;
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::{run_job, Counter};
use magpend::products::map::{verdict, CellVerdict, Ensemble, MapSpec, LABEL_SLOTS};
use magpend::verify;
use std::path::Path;

/// A small CPU map with a short fixed transient (seconds), plus `extra` arguments.
fn map(dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "map",
        "--f",
        "1:6:7",
        "--im",
        "0.5:3:5",
        "--transient",
        "40",
        "--samples",
        "24",
        "--backend",
        "cpu",
        "--tile",
        "8",
        "--quiet",
        "--out",
    ];
    args.push(dir.to_str().unwrap());
    args.extend_from_slice(extra);
    let out = magpend().args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The data of a version-1 `.npy` file (after its header).
fn npy_data(path: &Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    bytes[10 + header..].to_vec()
}

fn f64s(path: &Path) -> Vec<f64> {
    npy_data(path)
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Files of an ordinary map run (everything but the run's own bookkeeping and timing).
const ORDINARY: [&str; 10] = [
    "label.npy",
    "mean_theta.npy",
    "amplitude.npy",
    "periods.npy",
    "final_state.npy",
    "poincare.npy",
    "summary.csv",
    "map.png",
    "figure.png",
    "periods.png",
];

#[test]
fn ensemble_of_one_is_the_ordinary_map_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let (plain, one) = (tmp.path().join("plain"), tmp.path().join("one"));
    map(&plain, &[]);
    map(&one, &["--ensemble", "1"]);
    for name in ORDINARY {
        assert!(
            std::fs::read(plain.join(name)).unwrap() == std::fs::read(one.join(name)).unwrap(),
            "{name} differs"
        );
    }
    assert_eq!(
        std::fs::read(one.join("label_mode.npy")).unwrap(),
        std::fs::read(plain.join("label.npy")).unwrap()
    );
    assert!(f64s(&one.join("confidence.npy")).iter().all(|&c| c == 1.0));
}

#[test]
fn zero_perturbation_gives_confidence_one() {
    let tmp = tempfile::tempdir().unwrap();
    map(tmp.path(), &["--ensemble", "3", "--perturb", "0"]);
    let c = f64s(&tmp.path().join("confidence.npy"));
    assert_eq!(c.len(), 35);
    assert!(c.iter().all(|&c| c == 1.0), "{c:?}");
}

#[test]
fn sharded_ensemble_merges_to_the_unsharded_map_and_counts_add_up() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let ens = ["--ensemble", "4", "--perturb", "1e-3"];
    map(&whole, &ens);
    let shards: Vec<_> = (0..2).map(|i| tmp.path().join(format!("s{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let shard = format!("{i}/2");
        map(d, &[&ens[..], &["--shard", &shard]].concat());
    }
    let merged = tmp.path().join("merged");
    let out = magpend()
        .arg("merge")
        .args(&shards)
        .args(["--quiet", "--out", merged.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in [
        "label.npy",
        "label_mode.npy",
        "confidence.npy",
        "label_counts.npy",
        "settled_share.npy",
        "transient_limited.npy",
        "figure.png",
        "confidence.png",
    ] {
        assert!(
            std::fs::read(whole.join(name)).unwrap() == std::fs::read(merged.join(name)).unwrap(),
            "{name} differs"
        );
    }
    let counts: Vec<u32> = npy_data(&whole.join("label_counts.npy"))
        .chunks(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let conf = f64s(&whole.join("confidence.npy"));
    for (cell, c) in counts.chunks(LABEL_SLOTS).zip(&conf) {
        assert_eq!(cell.iter().sum::<u32>(), 4);
        assert_eq!(*cell.iter().max().unwrap() as f64 / 4.0, *c);
    }
    let meta = std::fs::read_to_string(whole.join("meta.json")).unwrap();
    assert!(meta.contains("uncertain_share"), "{meta}");
}

/// The agreement of the GPU's most frequent label with the CPU f64 one, over the cells of
/// confidence 1 on the CPU.
#[derive(Debug)]
struct ModeAgreement {
    /// Cells of confidence 1 on the CPU f64 engine.
    confident: usize,
    /// Those whose mode is a period 1..=10.
    periodic: usize,
    /// Confident cells where the GPU mode is the CPU mode.
    same: usize,
    /// Confident periodic cells where the GPU mode is the CPU mode.
    periodic_same: usize,
}

impl ModeAgreement {
    /// Counts over the cells' CPU verdicts and the GPU modes (the same cell order).
    fn of(cpu: &[CellVerdict], gpu_modes: &[i8]) -> Self {
        let mut a = ModeAgreement {
            confident: 0,
            periodic: 0,
            same: 0,
            periodic_same: 0,
        };
        for (c, &g) in cpu.iter().zip(gpu_modes) {
            if c.confidence < 1.0 {
                continue;
            }
            let same = usize::from(c.mode == g);
            a.confident += 1;
            a.same += same;
            if c.mode >= 1 {
                a.periodic += 1;
                a.periodic_same += same;
            }
        }
        a
    }

    /// Whether the agreement is what a correct GPU engine gives: at least `min_periodic`
    /// confident periodic cells (so that an engine that never settles cannot pass on the
    /// chaotic cells alone), the GPU mode = the CPU mode on ≥ 98% of the confident periodic
    /// cells, and on ≥ 95% of all confident cells (the chaotic ones at this cap include cells
    /// still in a transient, which f32 may end earlier or later than f64).
    fn check(&self, min_periodic: usize) -> Result<(), String> {
        let share = |a: usize, b: usize| a as f64 / b.max(1) as f64;
        if self.periodic < min_periodic {
            return Err(format!(
                "only {} confident periodic cells (< {min_periodic}): {self:?}",
                self.periodic
            ));
        }
        if share(self.periodic_same, self.periodic) < 0.98 {
            return Err(format!(
                "GPU mode = CPU mode on {} of {} confident periodic cells (< 98%)",
                self.periodic_same, self.periodic
            ));
        }
        if share(self.same, self.confident) < 0.95 {
            return Err(format!(
                "GPU mode = CPU mode on {} of {} confident cells (< 95%)",
                self.same, self.confident
            ));
        }
        Ok(())
    }
}

/// The GPU check of ensembles: a 12×12 map (charges, sine) over f 1.2–3.6 Hz × I_m 0.5–5 A, the
/// window of the paper plane where the 48×48 map shows the period-1 and period-2 bands, K = 6
/// (offsets 1e-6 on a circle), one job of 864 instances on each engine, under the cross-check's
/// plan (`verify::check_plan`: 120 s, 600 periods). The whole paper plane at a 60 s cap, as this
/// test ran before, gave 254 confident cells of 256 of which 3 were periodic (this machine,
/// 2026-12-18): an engine that never settles would have scored 98.8% there. The test therefore
/// requires [`MIN_CONFIDENT_PERIODIC`] confident periodic cells and ≥ 98% agreement on them
/// (≥ 95% on all confident cells), and checks that a GPU answering "chaotic" everywhere fails
/// ([`ModeAgreement::check`]).
///
/// Measured on lavapipe (this machine, 2026-12-18, load average ≈ 17): 70 of 144 cells of
/// confidence 1, 33 of them periodic; GPU mode = CPU f64 mode on 33 of the 33 periodic and 68 of
/// the 70 (97.1%; the two others are chaotic at the cap in every f64 run, not so on the GPU);
/// 399 s for the test binary, as the whole-plane 16×16 run at 60 s took (398 s).
#[test]
fn confident_cells_agree_between_cpu_f64_and_gpu() {
    let Some(gpu) = gpu() else { return };
    const N: usize = 12;
    let k = 6;
    let spec = MapSpec::builder()
        .f(1.2, 3.6, N)
        .im(0.5, 5.0, N)
        .ensemble(Ensemble::circle(k, 1e-6))
        .build()
        .unwrap();
    let plan = verify::check_plan();
    let job = spec.job();
    assert_eq!(job.instances.len(), N * N * k);
    let cpu = CpuEngine::new(Precision::F64, None).unwrap();
    let on_cpu = run_job(&cpu, &job, &plan, &Counter::default()).unwrap();
    let on_gpu = run_job(&gpu, &job, &plan, &Counter::default()).unwrap();
    let (mut cpu_verdicts, mut gpu_modes) = (Vec::new(), Vec::new());
    for (i, (c, g)) in on_cpu.chunks(k).zip(on_gpu.chunks(k)).enumerate() {
        let last = plan.schedule(spec.f.centre(i % N)).last;
        cpu_verdicts.push(verdict(c, &plan, last));
        gpu_modes.push(verdict(g, &plan, last).mode);
    }
    let a = ModeAgreement::of(&cpu_verdicts, &gpu_modes);
    eprintln!("ensemble {N}x{N} K={k}: {a:?}");
    a.check(MIN_CONFIDENT_PERIODIC).unwrap();
    // The wrong answer the test exists to catch: an engine that never settles.
    let never_settles = ModeAgreement::of(&cpu_verdicts, &vec![CHAOTIC; gpu_modes.len()]);
    let refused = never_settles.check(MIN_CONFIDENT_PERIODIC);
    eprintln!("a GPU answering chaotic everywhere: {refused:?}");
    assert!(refused.is_err(), "{never_settles:?}");
}

/// Confident periodic cells the 12×12 ensemble check needs: three quarters of the 33 measured,
/// so that a change of the plan or the classifier may move a few cells without failing the test,
/// while 98% of this many still allows no disagreement.
const MIN_CONFIDENT_PERIODIC: usize = 25;
