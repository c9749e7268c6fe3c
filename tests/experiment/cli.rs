//! `magpend classify` and `compare` on the command line: what they print and write, and their
//! refusals in one line; the classify product's folder claim without the CLI.

use assert_cmd::Command;
use magpend::products::classify::{self, ClassifySpec};
use magpend::products::driver::{Dest, ProductError};
use std::path::Path;

fn demo(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/experiment-demo")
        .join(name)
}

fn magpend() -> Command {
    Command::cargo_bin("magpend").unwrap()
}

#[test]
fn classify_prints_the_period_and_writes_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = magpend()
        .arg("classify")
        .arg(demo("sine-3.2Hz-500mA.csv"))
        .args(["--f", "3.2", "--counts-per-rev", "1000", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.lines().any(|l| l == "period: 1"), "{text}");
    assert!(text.contains("SYNTHETIC"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("classify.json")).unwrap())
            .unwrap();
    assert_eq!(json["results"]["period"], 1);
    assert_eq!(json["synthetic"], true);
    assert!(json["method"]["differentiator"]
        .as_str()
        .unwrap()
        .contains("Savitzky-Golay"));
    for f in ["phase.png", "strobe.csv"] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
}

/// Runs `magpend args` expecting a one-line error containing every needle.
fn fails_with(args: &[&str], needles: &[&str]) {
    let out = magpend().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' not in: {err}");
    }
}

#[test]
fn bad_records_and_experiments_are_refused_in_one_line_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("r.csv");
    std::fs::write(&rec, "t,theta\n0,0\n0.1,nan\n").unwrap();
    let out = dir.path().join("out");
    let (r, o) = (rec.to_str().unwrap(), out.to_str().unwrap());
    fails_with(
        &["classify", r, "--f", "3.2", "--out", o],
        &["r.csv line 3", "theta = nan"],
    );
    std::fs::write(&rec, "t,theta\n0,0\n0.1,0.01\n0.2,0.02\n").unwrap();
    fails_with(
        &["classify", r, "--f", "3.2", "--out", o],
        &["r.csv line 4", "needs at least"],
    );
    let exp = dir.path().join("e.toml");
    std::fs::write(
        &exp,
        "[[record]]\nfile = \"r.csv\"\ncurrent = \"square\"\nim = 0.2\n",
    )
    .unwrap();
    fails_with(
        &["compare", exp.to_str().unwrap(), "--out", o],
        &["e.toml line 3", "without f"],
    );
    fails_with(&["classify", r, "--f", "-1", "--out", o], &["-1"]);
    assert!(!out.exists(), "a refused run writes nothing");
}

#[test]
fn classify_refuses_another_products_folder() {
    let dir = tempfile::tempdir().unwrap();
    magpend::io::outdir::claim(dir.path(), "map", false)
        .unwrap()
        .finish()
        .unwrap();
    let spec = ClassifySpec {
        record: demo("sine-3.2Hz-500mA.csv"),
        f: 3.2,
        counts_per_rev: Some(1000.0),
        resolution: None,
        skip: 0.0,
        half_width: None,
    };
    let e = classify::run(&spec, &Dest::new(dir.path()), &magpend::Counter::default()).unwrap_err();
    assert!(matches!(e, ProductError::Folder(_)), "{e}");
}
