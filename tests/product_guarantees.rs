//! The guarantees every product's library `run` gives without the CLI: a folder that another
//! product owns is refused (`ProductError::Folder`) and left as it was; a job over the caller's
//! step limit is refused (`ProductError::Cost`) before the folder is claimed; modes that do not
//! combine are refused (`ProductError::Invalid`). Statics, overlay, merge, classify and paper
//! integrate nothing (paper's panels are other products' runs), so they have no cost to refuse.

use magpend::io::outdir::{self, OutDirError};
use magpend::job::{AxisSpec, PointRange, Shard, Transient};
use magpend::observe::Counter;
use magpend::products::basins::{self, BasinGrid, BasinSpec};
use magpend::products::classify::{self, ClassifySpec};
use magpend::products::compare::{self, CompareSpec};
use magpend::products::driver::{Dest, ProductError};
use magpend::products::hb::{self, HbSpec};
use magpend::products::map::{self, MapReport, MapRun, MapSpec, MergeSpec};
use magpend::products::overlay::{self, OverlaySpec};
use magpend::products::paper::{self, PaperSpec};
use magpend::products::statics::{self, StaticsSpec};
use magpend::products::sweep::{self, SweepRange, SweepRun};
use magpend::products::trajectory::{self, SimulateSpec};
use magpend::{CpuEngine, CurrentKind, Params, Plan, Precision, TorqueModel};
use std::path::Path;

/// A plan of a few periods per instance.
fn quick() -> Plan {
    Plan {
        transient: Transient::Fixed { periods: 4 },
        samples: 4,
        ..Plan::default()
    }
}

fn cpu() -> CpuEngine {
    CpuEngine::new(Precision::F64, Some(1)).unwrap()
}

/// A folder written by another product: its marker names `other`.
fn foreign(dir: &Path) -> Vec<u8> {
    outdir::claim(dir, "other", false)
        .unwrap()
        .finish()
        .unwrap();
    std::fs::read(dir.join(outdir::MARKER)).unwrap()
}

/// A 3 x 2 map of the paper plane.
fn small_map() -> MapSpec {
    MapSpec::builder()
        .f(1.0, 4.0, 3)
        .im(0.0, 1.0, 2)
        .build()
        .unwrap()
}

fn basin_spec() -> BasinSpec {
    BasinSpec {
        params: Params::paper(),
        model: TorqueModel::Charges,
        current: CurrentKind::Sine,
        duty: 0.5,
        grid: BasinGrid {
            theta: AxisSpec {
                min: -0.5,
                max: 0.5,
                n: 2,
            },
            omega: AxisSpec {
                min: -1.0,
                max: 1.0,
                n: 2,
            },
            f: 3.2,
            im: 0.17,
            probes: vec![],
        },
        tol: Default::default(),
        metrics: None,
        images: false,
        engine_choice: None,
    }
}

fn sweep_spec() -> SweepRun {
    SweepRun::new(SweepRange::parse("im:0:1:3").unwrap())
}

fn simulate_spec() -> SimulateSpec {
    SimulateSpec {
        transient_periods: Some(2),
        periods: 2,
        ..SimulateSpec::new(3.2, 0.2)
    }
}

fn statics_spec() -> StaticsSpec {
    StaticsSpec {
        params: Params::paper(),
        i_range: PointRange {
            min: 0.0,
            max: 1.0,
            n: 3,
        },
        torque_current: 1.0,
        potential_currents: vec![0.0, 0.5],
        theta_max: 0.6,
        search_max: 1.0,
    }
}

fn hb_spec() -> HbSpec {
    HbSpec {
        params: Params::paper(),
        current: CurrentKind::Sine,
        duty: 0.5,
        f: 3.2,
        im_range: PointRange {
            min: 0.1,
            max: 0.5,
            n: 2,
        },
        model: TorqueModel::Charges,
        ic: None,
        transient_seconds: 2.0,
        periods: 4,
        dt_max: 2.5e-4,
        min_steps: 400,
        simulate: true,
        exact: false,
    }
}

/// The demo experiment (synthetic records shipped in assets/).
fn demo(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/experiment-demo")
        .join(file)
}

/// One record of the demo experiment against the charges model.
fn compare_spec() -> CompareSpec {
    CompareSpec {
        experiment: demo("experiment.toml"),
        models: Some(vec![TorqueModel::Charges]),
        params: None,
        records: Some(vec!["sine-3.2Hz-230mA".into()]),
        transient: compare::DEFAULT_TRANSIENT,
        sweep_step: 0.1,
    }
}

/// Each product with a cost, run into `dest`.
fn costly(dest: &Dest<'_>) -> Vec<(&'static str, Result<(), ProductError>)> {
    let (plan, engine, quiet) = (quick(), cpu(), Counter::default());
    let ics = MapRun {
        ics: 2,
        ..MapRun::new(small_map())
    };
    vec![
        (
            "map",
            map::run(&MapRun::new(small_map()), &plan, &engine, dest, &quiet).map(drop),
        ),
        (
            "map --ics",
            map::run(&ics, &plan, &engine, dest, &quiet).map(drop),
        ),
        (
            "basins",
            basins::run(&basin_spec(), &plan, &engine, dest, &quiet).map(drop),
        ),
        (
            "sweep",
            sweep::run(&sweep_spec(), &plan, &engine, dest, &quiet).map(drop),
        ),
        (
            "simulate",
            trajectory::run(&simulate_spec(), dest, &quiet).map(drop),
        ),
        ("hb", hb::run(&hb_spec(), dest, &quiet).map(drop)),
        (
            "compare",
            compare::run(&compare_spec(), &Plan::default(), &engine, dest, &quiet).map(drop),
        ),
    ]
}

#[test]
fn every_product_refuses_a_folder_that_another_product_owns() {
    let tmp = tempfile::tempdir().unwrap();
    // Inputs of the products that read other products' folders: a map and its shards, curves.
    let (plan, engine, quiet) = (quick(), cpu(), Counter::default());
    let whole = tmp.path().join("map");
    map::run(
        &MapRun::new(small_map()),
        &plan,
        &engine,
        &Dest::new(&whole),
        &quiet,
    )
    .unwrap();
    let shards: Vec<_> = (0..2)
        .map(|i| {
            let dir = tmp.path().join(format!("shard{i}"));
            let run = MapRun {
                shard: Shard { index: i, count: 2 },
                tile: Some(2),
                ..MapRun::new(small_map())
            };
            let report = map::run(&run, &plan, &engine, &Dest::new(&dir), &quiet).unwrap();
            assert!(matches!(report, MapReport::Shard(_)));
            dir
        })
        .collect();
    let curves = tmp.path().join("curves.json");
    std::fs::write(
        &curves,
        r#"{"curves": [{"kind": "fold", "period": 1, "points": [{"f": 1.5, "im": 0.2}, {"f": 3.0, "im": 0.8}]}]}"#,
    )
    .unwrap();

    let dir = tmp.path().join("taken");
    let marker = foreign(&dir);
    let dest = Dest::new(&dir);
    let mut results = costly(&dest);
    let panels = std::cell::Cell::new(0);
    let panel = |_: &[String], _: &Path| {
        panels.set(panels.get() + 1);
        Ok(())
    };
    results.extend([
        (
            "statics",
            statics::run(&statics_spec(), &dest, &quiet).map(drop),
        ),
        (
            "classify",
            classify::run(
                &ClassifySpec {
                    record: demo("sine-3.2Hz-230mA.csv"),
                    f: 3.2,
                    counts_per_rev: Some(1000.0),
                    resolution: None,
                    skip: 0.0,
                    half_width: None,
                },
                &dest,
                &quiet,
            )
            .map(drop),
        ),
        (
            "overlay",
            overlay::run(
                &OverlaySpec {
                    map: whole.clone(),
                    curves,
                },
                &dest,
                &quiet,
            )
            .map(drop),
        ),
        (
            "merge",
            map::merge(
                &MergeSpec {
                    dirs: shards,
                    min_confidence: 0.9,
                },
                &dest,
                &quiet,
            )
            .map(drop),
        ),
        (
            "paper",
            paper::run(
                &PaperSpec {
                    full: false,
                    backend: "cpu".into(),
                },
                &dest,
                &quiet,
                &panel,
            ),
        ),
    ]);
    for (product, result) in results {
        match result {
            Err(ProductError::Folder(OutDirError::OtherProduct { there, here, .. })) => {
                assert_eq!((there.as_str(), here.as_str()), ("other", product));
            }
            other => panic!("{product}: expected the folder refused, got {other:?}"),
        }
        assert_eq!(
            std::fs::read(dir.join(outdir::MARKER)).unwrap(),
            marker,
            "{product}: the marker is untouched"
        );
    }
    assert_eq!(panels.get(), 0, "no panel ran");
}

#[test]
fn every_product_with_a_cost_refuses_one_over_the_limit_before_claiming_its_folder() {
    let tmp = tempfile::tempdir().unwrap();
    // Another product's folder: the cost is refused first, so it is never claimed.
    let dir = tmp.path().join("taken");
    let marker = foreign(&dir);
    let dest = Dest {
        max_steps: 1,
        ..Dest::new(&dir)
    };
    for (product, result) in costly(&dest) {
        assert!(
            matches!(result, Err(ProductError::Cost(_))),
            "{product}: expected the cost refused, got {result:?}"
        );
        assert_eq!(
            std::fs::read(dir.join(outdir::MARKER)).unwrap(),
            marker,
            "{product}"
        );
    }
    // And a new folder is not even created.
    let fresh = tmp.path().join("fresh");
    for (product, result) in costly(&Dest {
        max_steps: 1,
        ..Dest::new(&fresh)
    }) {
        assert!(matches!(result, Err(ProductError::Cost(_))), "{product}");
        assert!(!fresh.exists(), "{product} created its folder");
    }
}

#[test]
fn modes_that_do_not_combine_are_refused_by_the_library() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let (plan, engine, quiet) = (quick(), cpu(), Counter::default());
    let cases = [
        (
            MapRun {
                ics: 3,
                shard: Shard { index: 0, count: 2 },
                ..MapRun::new(small_map())
            },
            "--ics 3 maps are computed in memory",
        ),
        (
            MapRun {
                ics: 2,
                ensemble: Some(3),
                ..MapRun::new(small_map())
            },
            "--ics and --ensemble are two kinds of multi-IC map",
        ),
        (
            MapRun {
                floquet: true,
                shard: Shard { index: 1, count: 2 },
                ..MapRun::new(small_map())
            },
            "--floquet refines the cells of a whole single-IC map",
        ),
        (
            MapRun {
                perturb: 1e-3,
                ..MapRun::new(small_map())
            },
            "expected --ensemble K with them",
        ),
    ];
    for (run, words) in cases {
        match map::run(&run, &plan, &engine, &Dest::new(&dir), &quiet) {
            Err(ProductError::Invalid(text)) => assert!(text.contains(words), "{text}"),
            other => panic!("{words}: got {other:?}"),
        }
    }
    let duty = BasinSpec {
        duty: 0.3,
        ..basin_spec()
    };
    match basins::run(&duty, &plan, &engine, &Dest::new(&dir), &quiet) {
        Err(ProductError::Invalid(text)) => {
            assert!(text.contains("applies to --current square only"), "{text}")
        }
        other => panic!("got {other:?}"),
    }
    let both = SweepRun {
        im: Some(vec![0.3]),
        ..sweep_spec()
    };
    match sweep::run(&both, &plan, &engine, &Dest::new(&dir), &quiet) {
        Err(ProductError::Invalid(text)) => {
            assert!(text.contains("--im 0.3 conflicts with --axis im"), "{text}")
        }
        other => panic!("got {other:?}"),
    }
    assert!(!dir.exists(), "a refusal creates no folder");
}
