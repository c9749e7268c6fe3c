//! `magpend curves` (issue 13): from `continue`'s bifurcations.json and from a small map, the
//! outputs (curves.json as the overlay reads it, curves.csv, curves.png, meta.json) and one-line
//! errors.

mod common;

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

fn magpend() -> Command {
    Command::cargo_bin("magpend").unwrap()
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The keys of the curves.json contract, and every curve's points inside the box.
fn check_contract(v: &Value) {
    let bx = &v["box"];
    let (f0, f1) = (bx["f"][0].as_f64().unwrap(), bx["f"][1].as_f64().unwrap());
    let (i0, i1) = (bx["im"][0].as_f64().unwrap(), bx["im"][1].as_f64().unwrap());
    assert!(v["settings"].is_object());
    assert!(v["codim2_checked"].as_array().unwrap().len() >= 4);
    assert!(v["codim2_not_checked"].is_array());
    for (i, c) in v["curves"].as_array().unwrap().iter().enumerate() {
        assert_eq!(c["id"], i);
        let kind = c["kind"].as_str().unwrap();
        assert!(
            ["fold", "period-doubling", "neimark-sacker"].contains(&kind),
            "{kind}"
        );
        assert!(c["period"].as_u64().unwrap() >= 1);
        assert!(c["closed"].is_boolean());
        assert_eq!(c["ends"].as_array().unwrap().len(), 2);
        assert!(c["codim2"].is_array() && !c["seeds"].as_array().unwrap().is_empty());
        let points = c["points"].as_array().unwrap();
        assert!(points.len() >= 2);
        for p in points {
            let (f, im) = (p["f"].as_f64().unwrap(), p["im"].as_f64().unwrap());
            assert!(f >= f0 && f <= f1 && im >= i0 && im <= i1, "({f}, {im})");
            assert!(p["theta"].is_f64() && p["omega"].is_f64());
            let mu = p["multipliers"].as_array().unwrap();
            assert!(mu.len() == 2 && mu[0]["re"].is_f64() && mu[0]["im"].is_f64());
        }
        for x in c["codim2"].as_array().unwrap() {
            assert!(x["point"].as_u64().unwrap() < points.len() as u64);
        }
    }
}

/// numpy reads curves.csv (one row per point of curves.json); skipped without numpy unless CI
/// requires it.
fn check_numpy(dir: &Path, rows: usize) {
    let Some(python) = common::numpy_python() else {
        return;
    };
    let script = "import numpy as np, json, sys\n\
d = sys.argv[1]\n\
a = np.genfromtxt(d + '/curves.csv', delimiter=',', names=True, dtype=None, encoding='utf-8')\n\
a = np.atleast_1d(a)\n\
j = json.load(open(d + '/curves.json'))\n\
assert len(a) == sum(len(c['points']) for c in j['curves']) == int(sys.argv[2]), len(a)\n\
assert np.isfinite(a['f_hz']).all() and np.isfinite(a['mu1_re']).all()\n\
print('ok', len(a))\n";
    let out = std::process::Command::new(&python)
        .args(["-c", script])
        .arg(dir)
        .arg(rows.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn points(v: &Value) -> usize {
    v["curves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["points"].as_array().unwrap().len())
        .sum()
}

/// `continue` along I_m at 3.2 Hz finds the one-sided orbit's fold and two doublings; `curves
/// --from` traces the three curves through them across a small box.
#[test]
fn issue13_curves_from_continue_bifurcations() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("c");
    magpend()
        .args([
            "continue",
            "--axis",
            "im:0.25:0.5",
            "--f",
            "3.2",
            "--from",
            "0.1,0",
            "--start",
            "0.5",
            "--out",
        ])
        .arg(&c)
        .assert()
        .success()
        .stdout(predicate::str::contains("PD im = 0.2835441"));
    let out = dir.path().join("curves");
    magpend()
        .args([
            "curves",
            "--box",
            "3.1:3.3:0.2:0.5",
            "--max-points",
            "12",
            "--quiet",
            "--from",
        ])
        .arg(c.join("bifurcations.json"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("curve 0: LP P1"))
        .stdout(predicate::str::contains("curve 2: PD P1"));
    let v = json(&out.join("curves.json"));
    check_contract(&v);
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 3);
    assert_eq!(v["settings"]["steps_per_period"], 1292);
    assert_eq!(json(&out.join("meta.json"))["command"], "curves");
    let csv = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert!(csv.starts_with(
        "curve,kind,period,point,f_hz,im_a,theta_rad,omega_rad_per_s,mu1_re,mu1_im,mu2_re,mu2_im"
    ));
    assert_eq!(csv.lines().count(), points(&v) + 1);
    assert!(std::fs::metadata(out.join("curves.png")).unwrap().len() > 10_000);
    check_numpy(&out, points(&v));
    // --kind pd traces the two doublings only; a continue directory is accepted as --from.
    let pd = dir.path().join("pd");
    magpend()
        .args([
            "curves",
            "--kind",
            "pd",
            "--box",
            "3.15:3.25:0.2:0.5",
            "--max-points",
            "4",
            "--quiet",
            "--from",
        ])
        .arg(&c)
        .arg("--out")
        .arg(&pd)
        .assert()
        .success();
    let v = json(&pd.join("curves.json"));
    assert!(v["curves"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["kind"] == "period-doubling"));
    assert_eq!(v["curves"].as_array().unwrap().len(), 2);
}

/// `curves --seed-from` on a small map with a P1 | P2 boundary: the period-doubling curve of the
/// one-sided orbit is traced from the boundary's cells, and the pairs it crosses are not located
/// again; the box is the map's extent.
#[test]
fn issue13_curves_seed_from_a_small_map() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m");
    magpend()
        .args([
            "map",
            "--f",
            "3.0:3.4:6",
            "--im",
            "0.25:0.45:5",
            "--backend",
            "cpu",
            "--quiet",
            "--out",
        ])
        .arg(&m)
        .assert()
        .success();
    let out = dir.path().join("curves");
    magpend()
        .args(["curves", "--max-points", "30", "--quiet", "--seed-from"])
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("map boundary pairs"));
    let v = json(&out.join("curves.json"));
    check_contract(&v);
    assert_eq!(v["box"]["f"], serde_json::json!([3.0, 3.4]));
    assert_eq!(v["box"]["im"], serde_json::json!([0.25, 0.45]));
    let pd: Vec<&Value> = v["curves"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["kind"] == "period-doubling" && c["period"] == 1)
        .collect();
    assert_eq!(pd.len(), 1, "one P1 doubling curve: {:#}", v["results"]);
    assert!(
        pd[0]["cell_pairs"].as_u64().unwrap() >= 3,
        "{}",
        pd[0]["cell_pairs"]
    );
    let pairs = &v["results"]["map_pairs"];
    assert!(pairs["boundary_pairs"].as_u64().unwrap() > 10);
    assert!(pairs["crossed_by_a_traced_curve"].as_u64().unwrap() >= 2);
    check_numpy(&out, points(&v));
}

/// Bad input: one line naming the value and what was expected, non-zero exit, nothing written.
#[test]
fn issue13_curves_bad_input_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--from".into(),
                dir.path().join("none.json").display().to_string(),
            ],
            "expected the bifurcations.json of `magpend continue`",
        ),
        (
            vec!["--seed-from".into(), dir.path().display().to_string()],
            "expected a map directory",
        ),
        (
            vec![
                "--from".into(),
                "x.json".into(),
                "--box".into(),
                "4:2:0:1".into(),
            ],
            "expected finite ranges MIN < MAX",
        ),
        (
            vec![
                "--from".into(),
                "x.json".into(),
                "--box".into(),
                "1:2:3".into(),
            ],
            "is not FMIN:FMAX:IMIN:IMAX",
        ),
        (
            vec![
                "--from".into(),
                "x.json".into(),
                "--seed-from".into(),
                "m".into(),
            ],
            "cannot be used with",
        ),
        (
            vec![],
            "expected --from BIFURCATIONS.JSON or --seed-from MAPDIR",
        ),
    ];
    for (args, expected) in cases {
        let a = magpend()
            .arg("curves")
            .args(&args)
            .arg("--out")
            .arg(&out)
            .assert()
            .failure()
            .stderr(predicate::str::contains(expected));
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        if !err.starts_with("error:") {
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        }
    }
    // A file that is not a bifurcations.json.
    let other = dir.path().join("other.json");
    std::fs::write(&other, r#"{"command": "orbit"}"#).unwrap();
    magpend()
        .args(["curves", "--from"])
        .arg(&other)
        .arg("--out")
        .arg(&out)
        .assert()
        .failure()
        .stderr(predicate::str::contains(
            "was not written by `magpend continue`",
        ));
    assert!(!out.exists(), "nothing written");
}
