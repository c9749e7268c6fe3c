//! `magpend curves`: from `continue`'s bifurcations.json and from a small map, the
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
fn curves_from_continue_bifurcations() {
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
fn curves_seed_from_a_small_map() {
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
fn curves_bad_input_errors() {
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

/// A `bifurcations.json` of one period doubling (the one-sided orbit's, 3.2 Hz, 0.2835 A) as
/// `continue` writes it, with `edit` applied; its path.
fn bifurcations_file(dir: &Path, name: &str, edit: impl Fn(&mut Value)) -> String {
    let mut v = serde_json::json!({
        "command": "continue",
        "params": {"name": "paper-table-1", "J": 6.787e-4, "beta": 2.019e-4, "C": 1.742e-2,
            "gamma": 5.8e-2, "Mc": 2.223e-4, "Ms": 4.436e-4, "vs": 0.5374, "chi": 5.759,
            "a": 4.253e-2, "b": 1.818e-2, "charges": {"k": 1425.0, "Q": 40.0, "r": 0.1, "l": 1.2}},
        "settings": {
            "axis": "im", "range": [0.25, 0.5], "fixed": {"name": "f", "value": 3.2},
            "model": "charges", "current": "sine", "duty": 0.5, "direction": "both",
            "switch_pd_up_to": 0, "steps_per_period": 1250, "dt_at_range_ends_s": [2.5e-4, 2.5e-4],
            "steps_rule": "N fixed", "from": "0.1,0", "overlay_sweep": null,
            "dt_max_s": 2.5e-4, "min_steps": 400,
            "branch_settings": {"ds": 0.005, "ds_min": 1e-7, "ds_max": 0.02, "max_points": 2000,
                "max_newton": 8, "target_newton": 4, "max_turn": 0.3, "locate_tol": 1e-8,
                "max_locate": 80,
                "newton": {"tol": 1e-11, "max_iter": 30, "max_step": 0.5, "same_point": 1e-7}},
        },
        "bifurcations": [{"kind": "period-doubling", "period": 1, "axis": "im",
            "parameter": 0.28354, "fixed": {"name": "f", "value": 3.2, "unit": "Hz"},
            "state": [0.49103322611, -6.1563175196]}],
    });
    edit(&mut v);
    let path = dir.join(name);
    std::fs::write(&path, v.to_string()).unwrap();
    path.display().to_string()
}

/// `curves` refuses, before anything is written and in one line naming the value: a curve that
/// could not finish in reasonable time or whose steps per period do not fit the step counter
/// (from --dt-max, --min-steps, a --box down to 1e-300 Hz, or the same values read from the
/// bifurcations.json), a largest step below the smallest (which repeated the seed), and a
/// bifurcations.json that is malformed or not physical (a parameter set with J <= 0, period 0, a
/// point at f <= 0, a constant current, a missing setting).
#[test]
fn curves_refuse_costs_and_malformed_seed_files_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let good = bifurcations_file(dir.path(), "good.json", |_| {});
    let with = |extra: &[&str]| -> Vec<String> {
        let mut a = vec!["--from".to_string(), good.clone()];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let file = |name: &str, edit: &dyn Fn(&mut Value)| -> Vec<String> {
        vec!["--from".into(), bifurcations_file(dir.path(), name, edit)]
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (with(&["--dt-max", "1e-12"]), "dt_max = 1e-12 s needs"),
        (
            with(&["--min-steps", "4294967295"]),
            "N = 4294967294 steps per period",
        ),
        (with(&["--box", "1e-300:1:0:1"]), "f = 1e-300 Hz"),
        (with(&["--max-steps", "1000"]), "a curve needs about"),
        (
            with(&["--ds-max", "1e-9"]),
            "ds_max = 1e-9 is below the smallest step ds_min = 1e-6",
        ),
        (
            file("dt.json", &|v| v["settings"]["dt_max_s"] = 1e-12.into()),
            "dt_max = 1e-12 s needs",
        ),
        (
            file("min.json", &|v| {
                v["settings"]["min_steps"] = 4294967295u32.into()
            }),
            "N = 4294967294 steps per period",
        ),
        (
            file("f.json", &|v| {
                v["bifurcations"][0]["fixed"]["value"] = 1e-300.into()
            }),
            "f = 1e-300 Hz",
        ),
        (
            file("j.json", &|v| v["params"]["J"] = (-1.0).into()),
            "parameter J = -1 is invalid",
        ),
        (
            file("p0.json", &|v| v["bifurcations"][0]["period"] = 0.into()),
            "bifurcations[0].period 0 is invalid",
        ),
        (
            file("fneg.json", &|v| {
                v["bifurcations"][0]["fixed"]["value"] = (-3.2).into()
            }),
            "bifurcations[0] at f = -3.2 Hz",
        ),
        (
            file("dc.json", &|v| v["settings"]["current"] = "dc".into()),
            "settings.current dc with duty 0.5 is invalid",
        ),
        (
            file("nodt.json", &|v| {
                v["settings"].as_object_mut().unwrap().remove("dt_max_s");
            }),
            "settings is malformed: missing field `dt_max_s`",
        ),
        (
            file("nolist.json", &|v| v["bifurcations"] = "none".into()),
            "\"bifurcations\" is not a list",
        ),
    ];
    for (args, expected) in cases {
        let a = magpend()
            .arg("curves")
            .args(&args)
            .arg("--quiet")
            .arg("--out")
            .arg(&out)
            .assert()
            .failure();
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// A seed skipped for lying outside the box is listed with its values written short, on stdout
/// and in meta.json: a doubling at f = 1e308 Hz reads `f = 1e308 Hz`, not 309 digits.
#[test]
fn skipped_seeds_write_huge_values_short() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let file = bifurcations_file(dir.path(), "far.json", |v| {
        v["bifurcations"][0]["fixed"]["value"] = 1e308.into()
    });
    let a = magpend()
        .args([
            "curves",
            "--from",
            &file,
            "--box",
            "3.1:3.3:0.2:0.5",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    let line = stdout
        .lines()
        .find(|l| l.starts_with("skipped:"))
        .expect("a skipped line");
    assert!(
        line.contains("at f = 1e308 Hz, I_m = 0.28354 A): outside the box"),
        "{line}"
    );
    assert!(line.len() < 200, "{line}");
    let skipped = json(&out.join("meta.json"))["results"]["skipped_seeds"].clone();
    assert_eq!(skipped.as_array().unwrap().len(), 1, "{skipped}");
    assert!(
        skipped[0].as_str().unwrap().contains("f = 1e308 Hz")
            && skipped[0].as_str().unwrap().len() < 200,
        "{skipped}"
    );
}
