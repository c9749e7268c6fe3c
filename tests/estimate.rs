//! `--estimate`: the instance-steps it states are what the run then integrates (exactly with a
//! fixed transient, for the job and for a shard; within the stated error with the adaptive one),
//! its disk figure is the arrays' size, and its time is within a factor 2 of the run's on this
//! machine.

mod common;

use magpend::classify::attractor::IdentityTolerance;
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::select::{Backend, EngineChoice};
use magpend::job::{AxisSpec, MemoryStore, Plan, Shard, Transient};
use magpend::model::{CurrentKind, Params, TorqueModel};
use magpend::observe::Counter;
use magpend::products::basin_estimate;
use magpend::products::basins::{self, BasinGrid, BasinReport, BasinSpec};
use magpend::products::driver::Dest;
use magpend::products::map::{self, EstimateRun, MapSpec};
use std::path::Path;
use std::sync::Mutex;

/// One test at a time: the time measured must not share the cores with the other test.
static ALONE: Mutex<()> = Mutex::new(());

/// The number after `key` in `text` (the first line holding it).
fn number_after(text: &str, key: &str) -> f64 {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("'{key}' not in:\n{text}"));
    let rest = &text[at + key.len()..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("no number after '{key}' in:\n{text}"))
}

/// The selected backend's expected time in seconds.
fn selected_seconds(text: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.contains("(selected):"))
        .unwrap_or_else(|| panic!("no selected backend in:\n{text}"));
    let v = number_after(line, "(selected): ");
    let unit = line.split("(selected): ").nth(1).unwrap().split(' ').nth(1);
    match unit {
        Some("s") => v,
        Some("min") => 60.0 * v,
        Some("h") => 3600.0 * v,
        other => panic!("unit {other:?} in {line}"),
    }
}

fn meta(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("meta.json")).unwrap()).unwrap()
}

/// A 16×32 map of the paper plane's low currents above 1 Hz with a 100 s cap: a fifth of its
/// instance-steps are saved by cells that settle early. Each frequency's 32 instances fill the f64
/// engine's 8 lanes four times, and 16 frequencies keep both threads busy, as in a large map
/// (lanes and threads left idle make a small map slower per instance-step than the calibration,
/// which fills them: a 9×16 map ran at 0.66–0.73 of the estimate's speed, this one at 0.90).
const ADAPTIVE: &[&str] = &[
    "map",
    "--f",
    "1:10:16",
    "--im",
    "0:1:32",
    "--max-time",
    "100",
];

#[test]
fn estimate_states_the_instance_steps_and_time_the_run_then_reports() {
    let _alone = ALONE.lock().unwrap_or_else(|p| p.into_inner());
    let out = common::magpend()
        .args(ADAPTIVE)
        .args(["--estimate", "--quiet"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bound = number_after(&text, "instance-steps: at most ");
    let expected = number_after(&text, "instance-steps: expected ");
    let error = number_after(&text, &format!("expected {expected} ± "));
    let seconds = selected_seconds(&text);

    let dir = tempfile::tempdir().unwrap();
    common::magpend()
        .args(ADAPTIVE)
        .args(["--quiet", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let results = &meta(dir.path())["results"];
    let steps = results["instance_steps"].as_f64().unwrap();
    let wall = results["wall_time_s"].as_f64().unwrap();
    eprintln!("estimated {expected} ± {error} (at most {bound}) instance-steps in {seconds} s; the run: {steps} in {wall} s");
    assert!(
        steps <= bound && steps < 0.9 * bound,
        "{steps} vs bound {bound}:\n{text}"
    );
    assert!(
        error > 0.0 && (expected - steps).abs() <= 3.0 * error,
        "expected {expected} ± {error}, the run integrated {steps}:\n{text}"
    );
    assert!(
        (0.5..=2.0).contains(&(seconds / wall)),
        "estimated {seconds} s, the run took {wall} s:\n{text}"
    );
}

#[test]
fn a_fixed_transient_is_estimated_exactly_for_the_job_its_shards_and_its_arrays() {
    let _alone = ALONE.lock().unwrap_or_else(|p| p.into_inner());
    let spec = MapSpec::builder()
        .f(2.0, 6.0, 8)
        .im(0.5, 2.0, 6)
        .build()
        .unwrap();
    let plan = Plan {
        transient: Transient::Fixed { periods: 40 },
        samples: 24,
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, Some(2)).unwrap();
    let choice = EngineChoice {
        backend: Backend::Cpu,
        precision: Precision::F64,
        threads: Some(2),
        adapter: None,
    };
    let tiling = spec.tiling(6);
    let mut shard_steps = 0;
    let mut arrays_estimated = 0;
    for index in 0..3 {
        let shard = Shard { index, count: 3 };
        let opts = EstimateRun {
            tile: Some(6),
            shard,
            choice: &choice,
            max_steps: u64::MAX,
            ics: 1,
            floquet: false,
        };
        let est = map::estimate(&spec, &plan, &engine, &opts, &Counter::default()).unwrap();
        let mine = est.shard.expect("a shard was asked for");
        let run = map::run_tiles(
            &spec,
            &plan,
            &engine,
            &MemoryStore::new(tiling),
            shard,
            &Counter::default(),
        )
        .unwrap();
        assert_eq!(mine.steps.expected, run.computed_steps, "shard {index}/3");
        assert_eq!(mine.steps.bound, run.computed_steps, "shard {index}/3");
        assert_eq!(est.steps.expected, est.steps.bound);
        arrays_estimated = est.disk.arrays;
        shard_steps += run.computed_steps;
    }

    let dir = tempfile::tempdir().unwrap();
    let args = [
        "map",
        "--f",
        "2:6:8",
        "--im",
        "0.5:2:6",
        "--transient",
        "40",
        "--samples",
        "24",
    ];
    let out = common::magpend()
        .args(args)
        .args(["--estimate", "--quiet", "--backend", "cpu"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    common::magpend()
        .args(args)
        .args(["--quiet", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let steps = meta(dir.path())["results"]["instance_steps"]
        .as_u64()
        .unwrap();
    assert_eq!(
        number_after(&text, "instance-steps: expected ") as u64,
        steps,
        "{text}"
    );
    assert_eq!(
        number_after(&text, "instance-steps: at most ") as u64,
        steps,
        "{text}"
    );
    assert_eq!(shard_steps, steps);
    let arrays: u64 = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".npy"))
        .map(|e| e.metadata().unwrap().len())
        .sum();
    assert_eq!(
        arrays, arrays_estimated,
        "bytes of .npy arrays written vs estimated"
    );
}

#[test]
fn a_fixed_transient_basin_picture_is_estimated_exactly_with_its_probes_and_its_shards() {
    let _alone = ALONE.lock().unwrap_or_else(|p| p.into_inner());
    let axis = |min, max| AxisSpec { min, max, n: 8 };
    let spec = BasinSpec {
        params: Params::paper(),
        model: TorqueModel::Charges,
        current: CurrentKind::Sine,
        duty: 0.5,
        grid: BasinGrid {
            theta: axis(-0.5, 0.5),
            omega: axis(-1.0, 1.0),
            f: 3.2,
            im: 0.17,
            probes: vec![[-0.3, 0.5], [0.2, -0.4]],
        },
        tol: IdentityTolerance::default(),
        metrics: None,
        images: false,
        engine_choice: None,
        shard: None,
        tile: None,
    };
    let plan = Plan {
        transient: Transient::Fixed { periods: 40 },
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, Some(2)).unwrap();
    let choice = EngineChoice {
        backend: Backend::Cpu,
        precision: Precision::F64,
        threads: Some(2),
        adapter: None,
    };
    let root = tempfile::tempdir().unwrap();
    let whole_dir = root.path().join("whole");
    let Ok(BasinReport::Picture(whole)) = basins::run(
        &spec,
        &plan,
        &engine,
        &Dest::new(&whole_dir),
        &Counter::default(),
    ) else {
        panic!("the whole picture is computed")
    };

    let mut shard_steps = 0;
    for index in 0..2 {
        let shard = Shard { index, count: 2 };
        let opts = basin_estimate::EstimateRun {
            tile: Some(16),
            shard: Some(shard),
            choice: &choice,
            max_steps: u64::MAX,
        };
        let est =
            basin_estimate::estimate(&spec, &plan, &engine, &opts, &Counter::default()).unwrap();
        assert_eq!(
            est.steps.bound, whole.instance_steps,
            "the job with its probes"
        );
        assert_eq!(est.steps.expected, whole.instance_steps);
        assert_eq!(est.instances, 66);
        let mine = est.shard.expect("a shard was asked for");
        let dir = root.path().join(format!("shard-{index}"));
        let sharded = BasinSpec {
            shard: Some(shard),
            tile: Some(16),
            ..spec.clone()
        };
        let Ok(BasinReport::Shard(run)) = basins::run(
            &sharded,
            &plan,
            &engine,
            &Dest::new(&dir),
            &Counter::default(),
        ) else {
            panic!("shard {index}/2 is computed")
        };
        assert_eq!(mine.steps.bound, run.computed_steps, "shard {index}/2");
        assert_eq!(mine.steps.expected, run.computed_steps, "shard {index}/2");
        shard_steps += run.computed_steps;
    }
    // The shards integrate the 64 cells; the merge, the 2 probes.
    assert_eq!(66 * shard_steps, 64 * whole.instance_steps);
}
