//! Black-box tests of the binary: outputs, and one-line errors for bad input.

mod common;

use common::{fails_with, magpend};
use predicates::prelude::*;
use std::path::Path;

fn quick(dir: &Path) -> Vec<String> {
    ["simulate", "--transient", "20", "--periods", "10", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.display().to_string()])
        .collect()
}

#[test]
fn simulate_writes_every_output_and_reports_fig6a_peak() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    magpend()
        .args([
            "simulate",
            "--model",
            "charges",
            "--current",
            "sine",
            "--f",
            "3.2",
            "--im",
            "0.2",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("dominant peaks: 1.6000 Hz"));
    for f in [
        "trajectory.csv",
        "poincare.csv",
        "phase.png",
        "spectrum.png",
        "meta.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["settings"]["steps_per_period"], 1250);
    assert!(meta["version"].is_string());
    assert!((meta["derived"]["sigma_Nm_per_A"].as_f64().unwrap() - 1.6135e-3).abs() < 1e-7);
    let head = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(head.starts_with("t_s,theta_rad,omega_rad_per_s,current_A"));
    let names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        names.iter().all(|n| !n.to_string_lossy().contains(".tmp")),
        "{names:?}"
    );
}

#[test]
fn negative_initial_condition_parses_as_typed() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = quick(dir.path());
    args.extend([
        "--ic".into(),
        "-0.3,0.5".into(),
        "--current".into(),
        "square".into(),
        "--im".into(),
        "0.17".into(),
    ]);
    magpend().args(&args).assert().success();
    let meta = std::fs::read_to_string(dir.path().join("meta.json")).unwrap();
    assert!(meta.contains("\"theta0_rad\": -0.3"), "{meta}");
}

#[test]
fn params_prints_derived_values() {
    magpend().arg("params").assert().success().stdout(
        predicate::str::contains("1.61349e-3")
            .and(predicate::str::contains("3.20513e-3"))
            .and(predicate::str::contains("1.67")),
    );
}

#[test]
fn bad_numbers_are_rejected_with_one_line() {
    fails_with(&["simulate", "--f", "0"], "expected a finite number > 0");
    fails_with(&["simulate", "--f", "-2"], "expected a finite number > 0");
    fails_with(&["simulate", "--f", "nan"], "not finite");
    fails_with(&["simulate", "--im", "inf"], "not finite");
    fails_with(&["simulate", "--ic", "0.1,nan"], "not finite");
    fails_with(&["simulate", "--transient", "-5"], "negative");
    fails_with(&["simulate", "--periods", "-1"], "negative");
    fails_with(
        &["simulate", "--duty", "1.2"],
        "expected a fraction in (0, 1)",
    );
    fails_with(
        &["simulate", "--duty", "0"],
        "expected a fraction in (0, 1)",
    );
    fails_with(&["simulate", "--model", "dipole"], "dipole");
    fails_with(&["simulate", "--current", "triangle"], "triangle");
    fails_with(
        &["simulate", "--dt-max", "0"],
        "expected a finite number > 0",
    );
}

fn with_params(text: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    fails_with(
        &[
            "simulate",
            "--params",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        needle,
    );
    assert!(!out.join("meta.json").exists(), "a failed run left output");
}

#[test]
fn bad_parameter_files_are_named() {
    let paper = include_str!("../assets/params/paper.toml");
    with_params("J = [1", "malformed parameter file");
    with_params(
        &paper.replace("beta = 2.019e-4", "beta = \"x\""),
        "line 6: `beta = \"x\"",
    );
    with_params(&format!("{paper}\nbogus = 1\n"), "bogus");
    with_params(&paper.replace("J = 6.787e-4", "J = 0.0"), "J = 0");
    with_params(&paper.replace("b = 1.818e-2", "b = -1.0"), "b = -1");
    with_params(
        &paper.replace("beta = 2.019e-4", "beta = -1e-4"),
        "beta = -0.0001",
    );
    let direct: String = paper
        .lines()
        .filter(|l| !["k ", "Q ", "r ", "l "].iter().any(|p| l.starts_with(p)))
        .collect::<Vec<_>>()
        .join("\n");
    with_params(
        &format!("{direct}\nsigma = 1e-3\nepsilon = 0\n"),
        "epsilon = 0",
    );
    with_params(&paper.replace("k = 1425.0", ""), "missing: k");
    fails_with(
        &["simulate", "--params", "/nonexistent/p.toml"],
        "cannot read parameter file",
    );
}

#[test]
fn unwritable_output_directory_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain-file");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("sub");
    fails_with(
        &["simulate", "--out", out.to_str().unwrap()],
        "cannot create output directory",
    );
}

#[test]
fn statics_hb_convert_write_outputs_and_reject_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let st = dir.path().join("st");
    magpend()
        .args(["statics", "--i-range", "-0.5:1:31", "--out"])
        .arg(&st)
        .assert()
        .success()
        .stdout(predicate::str::contains("I* = 8.481781e-3 A"));
    for f in [
        "equilibria.png",
        "eigenvalues.png",
        "potential.png",
        "torque.png",
        "meta.json",
        "equilibria_charges.csv",
        "barriers.csv",
    ] {
        assert!(st.join(f).is_file(), "{f}");
    }
    let hb = dir.path().join("hb");
    magpend()
        .args(["hb", "--im-range", "0.1:0.5:5", "--out"])
        .arg(&hb)
        .assert()
        .success();
    assert!(hb.join("hb.csv").is_file() && hb.join("hb.png").is_file());
    magpend()
        .args(["convert"])
        .assert()
        .success()
        .stdout(predicate::str::contains("r = 1.000000e-1 m"));
    fails_with(&["statics", "--i-range", "0:1:1"], "at least 2 points");
    fails_with(&["hb", "--current", "dc"], "expected sine or square");
    fails_with(&["convert", "--a", "0.1"], "--a and --b go together");
}

/// A tiny map with a short plan (the outputs, not the physics, are under test here).
fn small_map(dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "map",
        "--f",
        "2:6:5",
        "--im",
        "0:1:3",
        "--min-periods",
        "20",
        "--max-periods",
        "60",
        "--quiet",
        "--out",
    ];
    let d = dir.display().to_string();
    args.push(&d);
    args.extend_from_slice(extra);
    magpend().args(&args).assert().success();
}

#[test]
fn map_writes_every_output_with_the_documented_shapes() {
    let dir = tempfile::tempdir().unwrap();
    small_map(dir.path(), &["--lyapunov"]);
    for name in [
        "label.npy",
        "mean_theta.npy",
        "amplitude.npy",
        "periods.npy",
        "lyapunov.npy",
        "final_state.npy",
        "poincare.npy",
        "summary.csv",
        "map.png",
        "figure.png",
        "periods.png",
        "lyapunov.png",
        "meta.json",
    ] {
        assert!(dir.path().join(name).is_file(), "{name} missing");
    }
    let label = std::fs::read(dir.path().join("label.npy")).unwrap();
    let header = String::from_utf8_lossy(&label[..128.min(label.len())]).to_string();
    assert!(
        header.contains("'descr': '|i1'") && header.contains("'shape': (3, 5)"),
        "{header}"
    );
    let raw = image::open(dir.path().join("map.png")).unwrap();
    assert_eq!((raw.width(), raw.height()), (5, 3), "one pixel per cell");
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["settings"]["f_Hz"]["n"], 5);
    assert_eq!(meta["settings"]["backend"], "cpu");
    assert!(meta["results"]["instance_steps"].as_u64().unwrap() > 0);
    assert!(meta["params"].is_object(), "{meta}");
    assert!(!std::fs::read_dir(dir.path()).unwrap().any(|e| e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .contains(".tmp-")));
}

/// numpy reads the arrays (CI installs python3-numpy and sets MAGPEND_REQUIRE_NUMPY=1).
#[test]
fn map_arrays_load_in_numpy() {
    let Some(python) = common::numpy_python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    small_map(dir.path(), &[]);
    let script = "import numpy as np, sys\n\
d = sys.argv[1]\n\
l = np.load(d + '/label.npy'); assert l.dtype == np.int8 and l.shape == (3, 5), (l.dtype, l.shape)\n\
p = np.load(d + '/periods.npy'); assert p.shape == (3, 5) and (p >= 20).all(), p\n\
m = np.load(d + '/mean_theta.npy'); assert m.dtype == np.float64 and np.isfinite(m).all()\n\
s = np.load(d + '/final_state.npy'); assert s.shape == (3, 5, 2)\n\
print('ok', l.tolist())\n";
    let out = std::process::Command::new(&python)
        .args(["-c", script, &dir.path().display().to_string()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_map_folder_holds_its_axes_as_cell_centres() {
    // --f 2:6:5 has cells 0.8 Hz wide centred at 2.4, 3.2, ...; --im 0:1:3 cells of 1/3 A.
    let dir = tempfile::tempdir().unwrap();
    small_map(dir.path(), &[]);
    let (f, f_shape) = magpend::io::npy::read::<f64>(&dir.path().join("f.npy")).unwrap();
    let (im, im_shape) = magpend::io::npy::read::<f64>(&dir.path().join("im.npy")).unwrap();
    assert_eq!((f_shape, im_shape), (vec![5], vec![3]));
    let want_f = [2.4, 3.2, 4.0, 4.8, 5.6];
    let want_im = [1.0 / 6.0, 0.5, 5.0 / 6.0];
    for (got, want) in f.iter().zip(want_f).chain(im.iter().zip(want_im)) {
        assert!((got - want).abs() < 1e-12, "{f:?} {im:?}");
    }
}

#[test]
fn map_is_deterministic_across_threads_at_the_cli() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    small_map(a.path(), &["--threads", "1"]);
    small_map(b.path(), &["--threads", "2"]);
    for name in [
        "label.npy",
        "mean_theta.npy",
        "amplitude.npy",
        "periods.npy",
        "final_state.npy",
        "map.png",
    ] {
        assert_eq!(
            std::fs::read(a.path().join(name)).unwrap(),
            std::fs::read(b.path().join(name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn map_bad_inputs_give_one_line_errors() {
    fails_with(&["map", "--f", "5:1:10"], "MIN = 5 is not below MAX = 1");
    fails_with(&["map", "--im", "1:1:10"], "is not below MAX");
    fails_with(&["map", "--f", "0.2:10:0"], "N = 0");
    fails_with(&["map", "--f", "0:10:4"], "expected frequencies > 0 Hz");
    fails_with(&["map", "--f", "1:2"], "is not MIN:MAX:N");
    fails_with(
        &["map", "--f", "0.2:10:1000000", "--im", "0:5:1000000"],
        "reduce N in --f or --im",
    );
    fails_with(&["map", "--backend", "quantum"], "expected one of");
    fails_with(&["map", "--current", "dc"], "expected sine or square");
    fails_with(&["map", "--samples", "1"], "expected at least 2");
    fails_with(
        &["map", "--min-periods", "50", "--max-periods", "10"],
        "expected max >= min",
    );
    fails_with(&["map", "--tol-theta", "0"], "expected a finite number > 0");
}

/// `--ics K`: K initial conditions per cell, distinct attractors counted per cell (Fig 20b window).
#[test]
fn map_with_several_ics_counts_attractors_per_cell() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().display().to_string();
    magpend()
        .args([
            "map",
            "--current",
            "square",
            "--f",
            "3.0:3.4:2",
            "--im",
            "0.15:0.19:2",
            "--ics",
            "6",
            "--quiet",
            "--out",
            &d,
        ])
        .assert()
        .success();
    for name in [
        "label.npy",
        "n_attractors.npy",
        "multistability.png",
        "multistability_figure.png",
        "multistability.json",
        "figure.png",
    ] {
        assert!(dir.path().join(name).is_file(), "{name} missing");
    }
    let n = std::fs::read(dir.path().join("n_attractors.npy")).unwrap();
    let header = String::from_utf8_lossy(&n[..128]).to_string();
    assert!(header.contains("'shape': (2, 2)"), "{header}");
    // Fig 20b: both one-sided orbits coexist near f = 3.2 Hz, I_m = 0.17 A.
    let counts: Vec<u32> = n[128..]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert!(
        counts.iter().all(|&c| c >= 1) && counts.iter().any(|&c| c >= 2),
        "{counts:?}"
    );
    fails_with(
        &["map", "--ics", "4", "--shard", "0/2"],
        "computed in memory",
    );
}
