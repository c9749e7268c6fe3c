//! Helpers shared by the integration tests (each test file that needs them has `mod common;`;
//! not every file uses every helper).
#![allow(dead_code)]

use assert_cmd::Command;
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::gpu::{AdapterChoice, GpuEngine};
use magpend::engine::{run_job, Counter};
use magpend::job::{Job, Plan, Record};
use std::io::Write;

/// Says that the running test skips its check because `missing` is not there, or panics when
/// the environment variable `require` is `1` (CI sets each, so there a missing resource fails).
///
/// The line goes to the process's stderr directly, not through `eprintln!`: the test harness
/// captures the `print!` family and shows it only for a failing test, so an `eprintln!` skip is
/// invisible in a plain `cargo test`, while this line appears there (beside `test NAME ... ok`),
/// naming the test. A test cannot report itself as ignored at run time on stable Rust, and
/// making a missing resource fail by default would make the suite red on every machine without
/// lavapipe, Chromium or numpy; a visible line per skipped test is the middle way.
pub fn skip(missing: &str, require: &str) {
    if std::env::var(require).as_deref() == Ok("1") {
        panic!("{require}=1 but {missing}");
    }
    let test = std::thread::current().name().unwrap_or("a test").to_owned();
    let _ = writeln!(
        std::io::stderr().lock(),
        "SKIPPED {test}: {missing}; the check that needs it did not run (set {require}=1 to fail)"
    );
}

/// The GPU engine on the best adapter (lavapipe in CI), or `None` when there is none (the test
/// is skipped, saying so in the `cargo test` output; see [`skip`]); panics instead when
/// `MAGPEND_REQUIRE_GPU=1`.
pub fn gpu() -> Option<GpuEngine> {
    match GpuEngine::new(AdapterChoice::Any) {
        Ok(g) => Some(g),
        Err(e) => {
            skip(
                &format!("no GPU adapter could be opened ({e:#})"),
                "MAGPEND_REQUIRE_GPU",
            );
            None
        }
    }
}

/// A python3 that imports numpy (`MAGPEND_PYTHON`, else `python3`), or `None` when there is
/// none (skipped as [`skip`] says; a failure when `MAGPEND_REQUIRE_NUMPY=1`).
pub fn numpy_python() -> Option<String> {
    let python = std::env::var("MAGPEND_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = std::process::Command::new(&python)
        .args(["-c", "import numpy"])
        .output();
    if probe.map(|o| o.status.success()).unwrap_or(false) {
        Some(python)
    } else {
        skip(
            &format!("`{python}` cannot import numpy"),
            "MAGPEND_REQUIRE_NUMPY",
        );
        None
    }
}

/// The `magpend` binary, ready for arguments.
pub fn magpend() -> Command {
    Command::cargo_bin("magpend").unwrap()
}

/// Runs `magpend args` expecting failure with a single-line error containing `needle`.
pub fn fails_with(args: &[&str], needle: &str) {
    let out = magpend().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one line, got:\n{err}");
    assert!(lines[0].starts_with("Error: "), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: '{needle}' not in: {err}");
}

/// The records of `job` under `plan` on the CPU engine of `precision` with `threads` threads.
pub fn cpu_records(
    job: &Job,
    plan: &Plan,
    precision: Precision,
    threads: Option<usize>,
) -> Vec<Record> {
    let engine = CpuEngine::new(precision, threads).unwrap();
    run_job(&engine, job, plan, &Counter::default()).unwrap()
}
