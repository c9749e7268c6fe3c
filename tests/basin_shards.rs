//! Basin pictures in shards: the merged shards equal the unsharded picture byte for byte (the merge
//! computes the probes and the metrics), an interrupted shard resumes from its tiles, and a merge
//! missing a shard names it.

use magpend::classify::attractor::IdentityTolerance;
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::job::{AxisSpec, Job, Plan, Shard, Transient};
use magpend::model::{CurrentKind, Params, TorqueModel};
use magpend::observe::{Counter, Event, Observer};
use magpend::products::basin_metrics::MetricsSpec;
use magpend::products::basin_shards::{self, ShardRun};
use magpend::products::basins::{self, BasinGrid, BasinSpec};
use magpend::products::map::MapError;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Asks to stop once `after` tiles were computed.
struct StopAfter {
    after: usize,
    computed: AtomicUsize,
}

impl Observer for StopAfter {
    fn done(&self, _: u64, _: u64) {}

    fn event(&self, event: &Event<'_>) {
        if let Event::TileDone { resumed: false, .. } = event {
            self.computed.fetch_add(1, Ordering::SeqCst);
        }
    }

    fn stop_requested(&self) -> bool {
        self.computed.load(Ordering::SeqCst) >= self.after
    }
}

fn files_equal(a: &Path, b: &Path) {
    for name in [
        "attractor.npy",
        "label.npy",
        "mean_theta.npy",
        "amplitude.npy",
        "basins.png",
        "basins_figure.png",
    ] {
        assert!(
            std::fs::read(a.join(name)).unwrap() == std::fs::read(b.join(name)).unwrap(),
            "{name} differs"
        );
    }
    // attractors.json holds the metrics' wall time; everything else must be the same.
    let json = |d: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("attractors.json")).unwrap())
                .unwrap();
        v["metrics"]["wall_time_s"] = serde_json::Value::Null;
        v
    };
    assert_eq!(json(a), json(b));
}

#[test]
fn basin_shards_merged_equal_the_unsharded_picture_and_an_interrupted_shard_resumes() {
    let spec = BasinSpec {
        base: Job {
            params: Params::paper(),
            model: TorqueModel::Charges,
            current: CurrentKind::Sine,
            duty: 0.5,
            instances: Vec::new(),
        },
        grid: BasinGrid {
            theta: AxisSpec {
                min: -0.5,
                max: 0.5,
                n: 8,
            },
            omega: AxisSpec {
                min: -1.0,
                max: 1.0,
                n: 8,
            },
            f: 3.2,
            im: 0.17,
            probes: vec![[-0.3, 0.5]],
        },
        tol: IdentityTolerance::default(),
        metrics: Some(MetricsSpec {
            samples: Some(4),
            ..MetricsSpec::default()
        }),
        images: true,
    };
    let plan = Plan {
        transient: Transient::Fixed { periods: 100 },
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, Some(2)).unwrap();
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    basins::run(
        &whole,
        &engine,
        &spec,
        &plan,
        serde_json::json!({}),
        &Counter::default(),
    )
    .unwrap();

    let dirs: Vec<_> = (0..2)
        .map(|i| root.path().join(format!("shard-{i}")))
        .collect();
    let opts = |i: usize| ShardRun {
        dir: &dirs[i],
        tile: Some(16),
        shard: Shard { index: i, count: 2 },
        resume: false,
        max_steps: u64::MAX,
    };
    basin_shards::run_shard(&spec, &plan, &engine, &opts(0), &Counter::default()).unwrap();
    let stop = StopAfter {
        after: 1,
        computed: AtomicUsize::new(0),
    };
    let err = basin_shards::run_shard(&spec, &plan, &engine, &opts(1), &stop).unwrap_err();
    assert!(
        matches!(
            err,
            MapError::Interrupted {
                done: 1,
                total: 2,
                ..
            }
        ),
        "{err}"
    );
    let again =
        basin_shards::run_shard(&spec, &plan, &engine, &opts(1), &Counter::default()).unwrap();
    assert_eq!((again.tiles, again.resumed), (2, 1));

    let err = basin_shards::merge(&dirs[..1], &root.path().join("part"), &Counter::default())
        .unwrap_err();
    assert!(
        matches!(&err, MapError::MissingTiles { shards, .. } if shards == &[1]),
        "{err}"
    );
    let merged = root.path().join("merged");
    basin_shards::merge(&dirs, &merged, &Counter::default()).unwrap();
    files_equal(&whole, &merged);
}
