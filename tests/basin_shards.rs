//! Basin pictures in shards: the merged shards equal the unsharded picture byte for byte (the merge
//! computes the probes and the metrics), an interrupted shard resumes from its tiles, and a merge
//! missing a shard names it.

use magpend::classify::attractor::IdentityTolerance;
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::job::{AxisSpec, Plan, Shard, Transient};
use magpend::model::{CurrentKind, Params, TorqueModel};
use magpend::observe::{Counter, Event, Observer};
use magpend::products::basin_metrics::MetricsSpec;
use magpend::products::basins::{self, BasinGrid, BasinReport, BasinSpec};
use magpend::products::driver::{Dest, ProductError};
use magpend::products::map::{MapError, MergeSpec};
use magpend::products::merge;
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
        params: Params::paper(),
        model: TorqueModel::Charges,
        current: CurrentKind::Sine,
        duty: 0.5,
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
        engine_choice: None,
        shard: None,
        tile: None,
    };
    let plan = Plan {
        transient: Transient::Fixed { periods: 100 },
        ..Plan::default()
    };
    let engine = CpuEngine::new(Precision::F64, Some(2)).unwrap();
    let root = tempfile::tempdir().unwrap();
    let whole = root.path().join("whole");
    basins::run(
        &spec,
        &plan,
        &engine,
        &Dest::new(&whole),
        &Counter::default(),
    )
    .unwrap();

    let dirs: Vec<_> = (0..2)
        .map(|i| root.path().join(format!("shard-{i}")))
        .collect();
    let shard = |i: usize| BasinSpec {
        shard: Some(Shard { index: i, count: 2 }),
        tile: Some(16),
        ..spec.clone()
    };
    let run_shard = |i: usize, observer: &dyn Observer| {
        basins::run(&shard(i), &plan, &engine, &Dest::new(&dirs[i]), observer)
    };
    run_shard(0, &Counter::default()).unwrap();
    let stop = StopAfter {
        after: 1,
        computed: AtomicUsize::new(0),
    };
    let err = run_shard(1, &stop).unwrap_err();
    assert!(
        matches!(
            &err,
            ProductError::Failed(e) if matches!(
                e.downcast_ref::<MapError>(),
                Some(MapError::Interrupted { done: 1, total: 2, .. })
            )
        ),
        "{err}"
    );
    let Ok(BasinReport::Shard(again)) = run_shard(1, &Counter::default()) else {
        panic!("the shard's rerun resumes it")
    };
    assert_eq!((again.tiles, again.resumed), (2, 1));

    let part = MergeSpec {
        dirs: dirs[..1].to_vec(),
        min_confidence: 0.5,
    };
    let err = merge::run(
        &part,
        &Dest::new(&root.path().join("part")),
        &Counter::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&err, ProductError::Invalid(text) if text.contains("shard(s) 1 of 2")),
        "{err}"
    );
    let merged = root.path().join("merged");
    let all = MergeSpec {
        dirs: dirs.clone(),
        min_confidence: 0.5,
    };
    merge::run(&all, &Dest::new(&merged), &Counter::default()).unwrap();
    files_equal(&whole, &merged);
}
