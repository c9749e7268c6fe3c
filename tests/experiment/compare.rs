//! compare: a record against the model and parameters that made it differs by about the
//! encoder's step; against the other model it does not. And the product's guarantees (folder
//! claim, cost check) without the CLI.

use magpend::experiment::synth::{demo_truth, params_toml, synthesize, upsweep, SynthSpec};
use magpend::experiment::{Drive, DriveKind};
use magpend::job::Plan;
use magpend::products::compare::{self, CompareSpec, Comparison};
use magpend::products::driver::{Dest, ProductError};
use magpend::{Counter, CpuEngine, Precision, TorqueModel};
use std::f64::consts::TAU;
use std::path::Path;

/// Encoder step: 0.36°.
const Q: f64 = TAU / 1000.0;

/// Writes an experiment of model charges with the demo's parameters into `dir`: a period-1 and
/// a period-2 sine record (3.2 Hz at 500 and 200 mA, 200 Hz, 12 s after 100 s) and a
/// four-point sine up-sweep at 3.2 Hz (period 1 all along).
fn experiment(dir: &Path) -> std::path::PathBuf {
    let truth = demo_truth();
    std::fs::write(dir.join("truth.toml"), params_toml(&truth, &["synthetic"])).unwrap();
    let mut toml = String::from("params = \"truth.toml\"\n");
    for (name, im) in [("p1", 0.5), ("p2", 0.2)] {
        let spec = SynthSpec {
            model: TorqueModel::Charges,
            drive: Drive {
                kind: DriveKind::Sine,
                f: Some(3.2),
                im,
                duty: 0.5,
            },
            ic: [0.1, 0.0],
            start: 0.37,
            transient: 100.0,
            duration: 12.0,
            rate: 200.0,
            jitter: 0.1,
            resolution: Some(Q),
            noise: 0.0,
            seed: 1,
        };
        let s = synthesize(&truth, &spec).unwrap();
        std::fs::write(
            dir.join(format!("{name}.csv")),
            s.record.to_csv(Some(1000.0)),
        )
        .unwrap();
        toml += &format!("[[record]]\nfile = \"{name}.csv\"\ncurrent = \"sine\"\nf = 3.2\nim = {im}\ncounts_per_rev = 1000\n");
    }
    let drive = Drive {
        kind: DriveKind::Sine,
        f: Some(3.2),
        im: 0.0,
        duty: 0.5,
    };
    let a = upsweep(
        &truth,
        TorqueModel::Charges,
        &drive,
        &[0.5, 1.0, 1.5, 2.0],
        [0.1, 0.0],
        60.0,
        5.0,
        200.0,
        Some(Q),
        0.0,
        2,
    )
    .unwrap();
    std::fs::write(dir.join("up.csv"), a.to_csv()).unwrap();
    toml += "[[record]]\nfile = \"up.csv\"\nkind = \"amplitude\"\ncurrent = \"sine\"\nf = 3.2\n";
    let path = dir.join("experiment.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

fn spec(path: &Path) -> CompareSpec {
    CompareSpec {
        experiment: path.to_path_buf(),
        models: Some(vec![TorqueModel::Charges, TorqueModel::Fitted]),
        params: None,
        records: None,
        transient: compare::DEFAULT_TRANSIENT,
        sweep_step: 0.1,
    }
}

#[test]
fn a_record_is_within_the_encoder_step_of_its_own_model_and_far_from_the_other() {
    let dir = tempfile::tempdir().unwrap();
    let path = experiment(dir.path());
    let out = dir.path().join("out");
    let cpu = CpuEngine::new(Precision::F64, None).unwrap();
    let rep = compare::run(
        &spec(&path),
        &Plan::default(),
        &cpu,
        &Dest::new(&out),
        &Counter::default(),
    )
    .unwrap();
    assert_eq!(rep.records.len(), 3);
    for c in &rep.records {
        match c {
            Comparison::Trajectory(t) => {
                let (own, other) = (&t.models[0], &t.models[1]);
                assert_eq!(own.model, TorqueModel::Charges);
                let dtheta = (own.theta_m - t.measured.theta_m).abs();
                eprintln!(
                    "{}: own theta_m off {dtheta:.2e}, distance {:.2e}; other period {:?}, theta_m off {:.2e}, distance {:.2e}",
                    t.name,
                    own.portrait_distance,
                    other.label,
                    (other.theta_m - t.measured.theta_m).abs(),
                    other.portrait_distance
                );
                assert_eq!(own.period_agrees, Some(true), "{}: {own:?}", t.name);
                assert!(
                    dtheta < Q && own.portrait_distance < Q,
                    "{}: theta_m off by {dtheta:.2e}, distance {:.2e}",
                    t.name,
                    own.portrait_distance
                );
                let far = other.period_agrees == Some(false)
                    || other.portrait_distance > 3.0 * Q
                    || (other.theta_m - t.measured.theta_m).abs() > 3.0 * Q;
                assert!(
                    far && other.portrait_distance > 2.0 * own.portrait_distance,
                    "{}: {other:?} vs {own:?}",
                    t.name
                );
            }
            Comparison::Amplitude(a) => {
                assert!(
                    a.models[0].theta_m_max_error < Q,
                    "{:?} vs {:?}",
                    a.models[0].theta_m_at_record,
                    a.theta_m
                );
                assert!(
                    a.models[1].theta_m_max_error > 3.0 * Q,
                    "{:?} vs {:?}",
                    a.models[1].theta_m_at_record,
                    a.theta_m
                );
            }
        }
    }
    for file in [
        "compare.json",
        "compare.csv",
        "compare-p1.png",
        "compare-p2.png",
        "compare-up.png",
    ] {
        assert!(out.join(file).exists(), "{file}");
    }
}

#[test]
fn compare_refuses_another_products_folder_and_a_cost_over_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let path = experiment(dir.path());
    let cpu = CpuEngine::new(Precision::F64, None).unwrap();
    let other = dir.path().join("other");
    magpend::io::outdir::claim(&other, "map", false)
        .unwrap()
        .finish()
        .unwrap();
    let e = compare::run(
        &spec(&path),
        &Plan::default(),
        &cpu,
        &Dest::new(&other),
        &Counter::default(),
    )
    .unwrap_err();
    assert!(matches!(e, ProductError::Folder(_)), "{e}");
    let out = dir.path().join("out");
    let dest = Dest {
        max_steps: 1,
        ..Dest::new(&out)
    };
    let e = compare::run(
        &spec(&path),
        &Plan::default(),
        &cpu,
        &dest,
        &Counter::default(),
    )
    .unwrap_err();
    assert!(matches!(e, ProductError::Cost(_)), "{e}");
    assert!(
        !out.exists(),
        "nothing is written before the cost is checked"
    );
    let e = compare::run(
        &CompareSpec {
            records: Some(vec!["p3".into()]),
            ..spec(&path)
        },
        &Plan::default(),
        &cpu,
        &Dest::new(&out),
        &Counter::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("--records names 'p3'"), "{e}");
}
