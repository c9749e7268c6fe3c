//! The `orbit` and `continue` commands: outputs, printed results and one-line errors.

use assert_cmd::Command;
use predicates::prelude::*;

fn magpend() -> Command {
    Command::cargo_bin("magpend").unwrap()
}

#[test]
fn orbit_command_writes_orbit_json_and_phase_portrait() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    magpend()
        .args([
            "orbit",
            "--f",
            "3.2",
            "--im",
            "0.2",
            "--transient",
            "300",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("period-2 orbit"))
        .stdout(predicate::str::contains("multipliers: 0.8339"))
        .stdout(predicate::str::contains("stable"));
    let o = magpend::products::orbit::read_orbit(&out.join("orbit.json")).unwrap();
    assert_eq!(o.period, 2);
    assert!(o.residual < 1e-11 && o.floquet.stable);
    assert!(std::fs::metadata(out.join("phase.png")).unwrap().len() > 10_000);
    // The orbit continues from its orbit.json.
    let c = dir.path().join("c");
    magpend()
        .args(["continue", "--axis", "im:0.15:0.25", "--from"])
        .arg(out.join("orbit.json"))
        .arg("--out")
        .arg(&c)
        .assert()
        .success()
        .stdout(predicate::str::contains("branch 0: period 2"));
    let csv = std::fs::read_to_string(c.join("branch.csv")).unwrap();
    assert!(csv.starts_with("branch,period,point,k,param,theta_rad,omega_rad_per_s"));
    assert!(csv.lines().count() > 10);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(c.join("bifurcations.json")).unwrap())
            .unwrap();
    assert_eq!(json["settings"]["steps_per_period"], 1250);
    assert!(json["bifurcations"].is_array());
    assert!(std::fs::metadata(c.join("branch.png")).unwrap().len() > 10_000);
}

#[test]
fn orbit_errors_name_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    magpend()
        .args([
            "orbit",
            "--f",
            "3.2",
            "--im",
            "0.2",
            "--guess",
            "0.4838605627,-7.2672502087",
            "--period",
            "4",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .failure()
        .stderr(predicate::str::contains(
            "least period 2, not the requested 4: use --period 2",
        ));
    magpend()
        .args(["orbit", "--guess", "0.1,0", "--out"])
        .arg(dir.path())
        .assert()
        .failure()
        .stderr(predicate::str::contains("--period"));
    magpend()
        .args(["orbit", "--current", "dc", "--out"])
        .arg(dir.path())
        .assert()
        .failure()
        .stderr(predicate::str::contains("no forcing period"));
}

#[test]
fn continue_errors_name_the_value() {
    let dir = tempfile::tempdir().unwrap();
    for (args, msg) in [
        (
            vec!["--axis", "f:0:3", "--from", "0.1,0"],
            "leaves the physical domain",
        ),
        (
            vec!["--axis", "im:-1:2", "--from", "0.1,0"],
            "expected amplitudes >= 0 A",
        ),
        (
            vec!["--axis", "im:0:2", "--im", "0.3", "--from", "0.1,0"],
            "conflicts with --axis im",
        ),
        (
            vec!["--axis", "im:0:2", "--from", "nonsense"],
            "not an orbit.json, a sweep directory or THETA0,OMEGA0",
        ),
    ] {
        magpend()
            .arg("continue")
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .assert()
            .failure()
            .stderr(predicate::str::contains(msg));
    }
}

/// The data of a little-endian `.npy` file of version 1.0 as raw bytes after its header.
fn npy_data(path: &std::path::Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    bytes[10 + header..].to_vec()
}

/// `map --floquet`: |μ|max is finite exactly on the periodic cells (none of
/// whose Newton fails on this small 3.2 Hz patch), in (0, 1) there (the cells are attractors), and
/// floquet.npy holds both multipliers of each with |μ1| or |μ2| equal to |μ|max.
#[test]
fn map_floquet_writes_multipliers_of_the_periodic_cells() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    magpend()
        .args([
            "map",
            "--f",
            "3.0:3.4:3",
            "--im",
            "0.1:0.4:3",
            "--floquet",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("floquet: "));
    let labels: Vec<i8> = npy_data(&out.join("label.npy"))
        .into_iter()
        .map(|b| b as i8)
        .collect();
    let f64s = |name: &str| -> Vec<f64> {
        npy_data(&out.join(name))
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    let (max_abs, mult) = (f64s("floquet_max.npy"), f64s("floquet.npy"));
    assert_eq!((labels.len(), max_abs.len(), mult.len()), (9, 9, 36));
    let periodic = labels.iter().filter(|l| (1..=10).contains(*l)).count();
    assert!(periodic >= 4, "{labels:?}");
    for i in 0..9 {
        if (1..=10).contains(&labels[i]) {
            let m = &mult[4 * i..4 * i + 4];
            let big = m[0].hypot(m[1]).max(m[2].hypot(m[3]));
            assert!(
                max_abs[i] > 0.0 && max_abs[i] < 1.0,
                "cell {i}: {}",
                max_abs[i]
            );
            assert!((big - max_abs[i]).abs() < 1e-12, "cell {i}: {m:?}");
        } else {
            assert!(max_abs[i].is_nan() && mult[4 * i..4 * i + 4].iter().all(|v| v.is_nan()));
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("floquet.json")).unwrap()).unwrap();
    assert_eq!(json["results"]["refined"], periodic);
    assert_eq!(json["results"]["newton_failed"], 0);
    assert_eq!(json["results"]["not_periodic"], 9 - periodic);
    assert!(std::fs::metadata(out.join("floquet.png")).unwrap().len() > 5_000);
    // --floquet needs the whole single-IC map.
    magpend()
        .args([
            "map",
            "--f",
            "3:3.4:3",
            "--im",
            "0.1:0.4:3",
            "--floquet",
            "--ics",
            "2",
            "--out",
        ])
        .arg(dir.path().join("x"))
        .assert()
        .failure()
        .stderr(predicate::str::contains(
            "expected --ics 1 and no --ensemble or --shard",
        ));
}

/// `hb --exact` (Fig 6b, section 3.1): the exact branch from (0.1, 0) at 3.2 Hz is the symmetric
/// period-2 orbit of Fig 6A; exact.csv holds its θm along I_m, and at 0.2 A it is the θm of
/// `magpend orbit` there.
#[test]
fn hb_exact_adds_the_continued_branch() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("h");
    magpend()
        .args([
            "hb",
            "--f",
            "3.2",
            "--im-range",
            "0.15:0.25:5",
            "--exact",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let csv = std::fs::read_to_string(out.join("exact.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "curve,period,im_A,theta_m_rad,mean_theta_rad,stable"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert!(rows.len() > 5, "{csv}");
    let p2: Vec<&Vec<String>> = rows.iter().filter(|r| r[1] == "2").collect();
    assert!(!p2.is_empty(), "{csv}");
    // θm at 0.2 A interpolated between the branch points on either side of it.
    let pt = |r: &Vec<String>| (r[2].parse::<f64>().unwrap(), r[3].parse::<f64>().unwrap());
    let theta_m = p2
        .windows(2)
        .find_map(|w| {
            let ((a, ta), (b, tb)) = (pt(w[0]), pt(w[1]));
            ((a - 0.2) * (b - 0.2) <= 0.0 && a != b).then(|| ta + (tb - ta) * (0.2 - a) / (b - a))
        })
        .expect("the period-2 branch spans 0.2 A");
    // θm of the Fig 6A orbit at 0.2 A (tests/orbit.rs).
    let o = magpend::orbit::shoot(
        &magpend::orbit::Strobe::new(
            magpend::model::Params::paper(),
            magpend::model::TorqueModel::Charges,
            magpend::model::Current {
                kind: magpend::model::CurrentKind::Sine,
                amplitude: 0.2,
                duty: 0.5,
            },
            3.2,
            magpend::integrate::StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400),
        )
        .unwrap(),
        [0.4838605627, -7.2672502087],
        2,
        &magpend::orbit::NewtonSettings::default(),
    )
    .unwrap();
    assert!(
        (theta_m - o.theta_m).abs() < 1e-3,
        "{theta_m} vs {}",
        o.theta_m
    );
    assert!(std::fs::metadata(out.join("hb.png")).unwrap().len() > 10_000);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta.json")).unwrap()).unwrap();
    assert!(!meta["exact"]["curves"].as_array().unwrap().is_empty());
}

/// The one line a refused command prints on stderr (asserting that it failed and said one line).
fn refused(args: &[&str], out: &std::path::Path) -> String {
    let a = magpend()
        .args(args)
        .arg("--out")
        .arg(out)
        .assert()
        .failure();
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    err
}

/// Runs `magpend orbit` of Fig 6A into `out` (with `extra` arguments).
fn fig6a_orbit(out: &std::path::Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    magpend()
        .args(["orbit", "--f", "3.2", "--im", "0.2", "--transient", "300"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .assert()
}

/// `orbit` and `continue` claim their folder like every product: a marker names the product
/// and its settings; another product's folder, a different run and a foreign folder are refused
/// (the foreign folder's file untouched), the same run again is accepted, and --force replaces.
#[test]
fn orbit_and_continue_claim_their_folders() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("o");
    fig6a_orbit(&o, &[]).success();
    let marker: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join(".magpend-dir.json")).unwrap())
            .unwrap();
    assert_eq!(marker["product"], "orbit");
    assert_eq!(
        marker["files"],
        serde_json::json!(["orbit.json", "phase.png"])
    );
    fig6a_orbit(&o, &[]).success();
    let err = String::from_utf8_lossy(
        &fig6a_orbit(&o, &["--tol", "1e-10"])
            .failure()
            .get_output()
            .stderr,
    )
    .to_string();
    assert!(
        err.contains("holds a different 'orbit' run (newton.tol"),
        "{err}"
    );
    fig6a_orbit(&o, &["--tol", "1e-10", "--force"]).success();
    let from = o.join("orbit.json");
    let from = from.to_str().unwrap();
    let err = refused(&["continue", "--axis", "im:0.15:0.25", "--from", from], &o);
    assert!(err.contains("holds a 'orbit' output"), "{err}");
    assert!(err.contains("--force to replace it"), "{err}");
    let c = dir.path().join("c");
    magpend()
        .args([
            "continue",
            "--axis",
            "im:0.19:0.21",
            "--max-points",
            "20",
            "--from",
            from,
            "--out",
        ])
        .arg(&c)
        .assert()
        .success();
    let marker: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(c.join(".magpend-dir.json")).unwrap())
            .unwrap();
    assert_eq!(marker["product"], "continue");
    let err =
        String::from_utf8_lossy(&fig6a_orbit(&c, &[]).failure().get_output().stderr).to_string();
    assert!(err.contains("holds a 'continue' output"), "{err}");
    let foreign = dir.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let err = refused(
        &["continue", "--axis", "im:0.19:0.21", "--from", from],
        &foreign,
    );
    assert!(err.contains("is not a magpend output directory"), "{err}");
    let err = String::from_utf8_lossy(&fig6a_orbit(&foreign, &[]).failure().get_output().stderr)
        .to_string();
    assert!(err.contains("is not a magpend output directory"), "{err}");
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);
}

/// A search or branch that could not finish in reasonable time, or whose steps per period do not
/// fit the step counter, is refused before anything is written, in one line naming the value:
/// steps per period from --dt-max 1e-12 or --min-steps 4294967295, a transient of 2^32 periods,
/// --f 1e6 (its default transient of 100 s is 1e8 periods), a range down to 1e-300 Hz, 2^32 − 1
/// points per branch.
#[test]
fn newton_commands_refuse_costs_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let cont = ["continue", "--axis", "im:0.15:0.25", "--from", "0.1,0"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["orbit", "--dt-max", "1e-12"], "dt_max = 1e-12 s needs"),
        (
            vec!["orbit", "--min-steps", "4294967295"],
            "N = 4294967294 steps per period",
        ),
        (
            vec!["orbit", "--transient", "4294967296"],
            "a transient of 4294967296 periods",
        ),
        (
            vec!["orbit", "--f", "1e6"],
            "a transient of 100000000 periods",
        ),
        (
            vec!["orbit", "--transient", "300", "--max-steps", "1000"],
            "above the limit of 1000",
        ),
        (
            [&cont[..], &["--dt-max", "1e-12"]].concat(),
            "dt_max = 1e-12 s needs",
        ),
        (
            [&cont[..], &["--min-steps", "4294967295"]].concat(),
            "N = 4294967294 steps per period",
        ),
        (
            [&cont[..], &["--transient", "4294967296"]].concat(),
            "a transient of 4294967296 periods",
        ),
        (
            [&cont[..], &["--max-points", "4294967295"]].concat(),
            "4294967295 points",
        ),
        (
            vec!["continue", "--axis", "f:1e-300:1", "--from", "0.1,0"],
            "f = 1e-300 Hz",
        ),
        (
            vec![
                "continue", "--axis", "im:0:1", "--f", "1e6", "--from", "0.1,0",
            ],
            "a transient of 100000000 periods",
        ),
    ];
    for (args, expected) in cases {
        let err = refused(&args, &out);
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// Flags that a start ignores, and settings that cannot step, are refused instead of being
/// silently dropped: --start/--period/--transient with an orbit.json start, --transient with
/// --guess, --duty without a square current, a largest step below the smallest (which repeated
/// the start point), a switching limit above the largest period.
#[test]
fn newton_commands_refuse_flags_their_mode_ignores() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("o");
    fig6a_orbit(&o, &[]).success();
    let from = o.join("orbit.json");
    let from = from.to_str().unwrap();
    let out = dir.path().join("c");
    let axis = ["continue", "--axis", "im:0.15:0.25"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            [&axis[..], &["--from", from, "--start", "0.2"]].concat(),
            "--start 0.2 applies to a THETA0,OMEGA0 start only",
        ),
        (
            [&axis[..], &["--from", from, "--transient", "10"]].concat(),
            "--transient 10 applies to a THETA0,OMEGA0 start only",
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--ds-max", "1e-9"]].concat(),
            "ds_max = 1e-9 is below the smallest step ds_min = 1e-7",
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--duty", "0.3"]].concat(),
            "--duty 0.3 applies to --current square only",
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--switch-pd", "4294967295"]].concat(),
            "--switch-pd 4294967295 is above the largest period 64",
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--start", "0.5"]].concat(),
            "--start 0.5 lies outside the range 0.15..0.25",
        ),
        (
            vec![
                "orbit",
                "--guess",
                "0.48,-7.27",
                "--period",
                "2",
                "--transient",
                "10",
            ],
            "--transient 10 applies to a start from --ic, not to --guess",
        ),
    ];
    for (args, expected) in cases {
        let err = refused(&args, &out);
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// An orbit.json start that is malformed or edited is one error line naming what is wrong (never
/// a panic), and nothing is written: no points (`"points": []`), a period of 0 or without its
/// points, steps per period 0, a frequency or a parameter set that is not physical, a constant
/// current, no "orbit", not JSON.
#[test]
fn malformed_orbit_json_starts_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("o");
    fig6a_orbit(&o, &[]).success();
    let good: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("orbit.json")).unwrap()).unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["orbit"]["points"] = serde_json::json!([])),
            "0 Poincaré points for period 2",
        ),
        (
            Box::new(|v| v["orbit"]["period"] = 0.into()),
            "period 0 is invalid",
        ),
        (
            Box::new(|v| v["orbit"]["period"] = 3.into()),
            "2 Poincaré points for period 3",
        ),
        (
            Box::new(|v| v["orbit"]["map"]["n"] = 0.into()),
            "steps per period n = 0",
        ),
        (
            Box::new(|v| v["orbit"]["map"]["f"] = (-1.0).into()),
            "frequency f = -1 Hz",
        ),
        (
            Box::new(|v| v["orbit"]["map"]["params"]["J"] = (-1.0).into()),
            "parameter J = -1 is invalid",
        ),
        (
            Box::new(|v| v["orbit"]["map"]["current"]["kind"] = "dc".into()),
            "no forcing period",
        ),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("orbit");
            }),
            "holds no \"orbit\"",
        ),
        (
            Box::new(|v| v["orbit"]["points"] = "none".into()),
            "has a malformed \"orbit\"",
        ),
    ];
    let out = dir.path().join("c");
    for (k, (edit, expected)) in cases.into_iter().enumerate() {
        let mut v = good.clone();
        edit(&mut v);
        let path = dir.path().join(format!("orbit-{k}.json"));
        std::fs::write(&path, v.to_string()).unwrap();
        let err = refused(
            &[
                "continue",
                "--axis",
                "im:0.15:0.25",
                "--from",
                path.to_str().unwrap(),
            ],
            &out,
        );
        assert!(err.contains(expected), "case {k}: {err}");
        assert!(!out.exists());
    }
    let path = dir.path().join("not.json");
    std::fs::write(&path, "{\"orbit\": [").unwrap();
    let err = refused(
        &[
            "continue",
            "--axis",
            "im:0.15:0.25",
            "--from",
            path.to_str().unwrap(),
        ],
        &out,
    );
    assert!(err.contains("is not JSON"), "{err}");
}

/// `continue --from SWEEP_DIR` refuses a model, current or parameter set other than the sweep's,
/// as an orbit.json start does, naming the difference; `--overlay-sweep` names its folder in
/// every mismatch (another fixed value, another model, another parameter set); a sweep folder
/// whose tables are malformed is one error line.
#[test]
fn continue_from_a_sweep_refuses_other_physics_naming_the_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let sw = dir.path().join("sw");
    magpend()
        .args([
            "sweep",
            "--axis",
            "im:0.18:0.22:3",
            "--f",
            "3.2",
            "--direction",
            "up",
        ])
        .args(["--backend", "cpu", "--quiet", "--out"])
        .arg(&sw)
        .assert()
        .success();
    let sws = sw.to_str().unwrap();
    let toml = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/params/paper.toml"),
    )
    .unwrap()
    .replace("J = 6.787e-4", "J = 7e-4");
    let params = dir.path().join("heavier.toml");
    std::fs::write(&params, toml).unwrap();
    let out = dir.path().join("c");
    let axis = ["continue", "--axis", "im:0.18:0.22"];
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            [&axis[..], &["--from", sws, "--model", "fitted"]].concat(),
            format!("--from {sws} holds a charges sweep with a sine current (duty 0.5): pass --model charges"),
        ),
        (
            [&axis[..], &["--from", sws, "--params", params.to_str().unwrap()]].concat(),
            format!("--params differs from the parameter set in --from {sws} (J: 0.0006787 vs 0.0007"),
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--f", "3.0", "--overlay-sweep", sws]].concat(),
            format!("--overlay-sweep {sws}: the sweep runs along im at f = [3.2] Hz, not along im at 3"),
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--model", "fitted", "--overlay-sweep", sws]].concat(),
            format!("--overlay-sweep {sws} holds a charges sweep"),
        ),
        (
            [&axis[..], &["--from", "0.1,0", "--params", params.to_str().unwrap(), "--overlay-sweep", sws]].concat(),
            format!("--overlay-sweep {sws} holds a sweep of another parameter set than this run's (J: 0.0006787 vs 0.0007"),
        ),
    ];
    for (args, expected) in cases {
        let err = refused(&args, &out);
        assert!(err.contains(&expected), "{args:?}: {err}");
        assert!(!out.exists());
    }
    // Malformed tables.
    let csv = std::fs::read_to_string(sw.join("sweep.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let bad = dir.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    for f in ["meta.json", "poincare.csv"] {
        std::fs::copy(sw.join(f), bad.join(f)).unwrap();
    }
    let mut cells: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    cells[10] = "NaN".into();
    lines[1] = cells.join(",");
    std::fs::write(bad.join("sweep.csv"), lines.join("\n")).unwrap();
    let err = refused(
        &[&axis[..], &["--from", bad.to_str().unwrap()]].concat(),
        &out,
    );
    assert!(
        err.contains("'NaN' in") && err.contains("is not a finite number"),
        "{err}"
    );
    std::fs::write(bad.join("sweep.csv"), format!("{}\n", lines[0])).unwrap();
    let err = refused(
        &[&axis[..], &["--from", bad.to_str().unwrap()]].concat(),
        &out,
    );
    assert!(
        err.contains("holds no steps at the fixed value 3.2"),
        "{err}"
    );
    assert!(!out.exists());
}
