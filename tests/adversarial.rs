//! The guarantees an adversarial user tests, reproduced against the binary: each test asserts
//! the exit status, the one-line message and what is left on disk.

mod common;
#[path = "adversarial/fuzz.rs"]
mod fuzz;

use common::magpend;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

/// A small, fast tiled map (4 tiles of 16 cells).
fn map_args(out: &Path, samples: &str) -> Vec<String> {
    let args = "map --backend cpu --quiet --f 1:5:8 --im 0:2:8 --transient 20 --tile 16 --samples";
    args.split(' ')
        .map(String::from)
        .chain([
            samples.to_string(),
            "--out".into(),
            out.display().to_string(),
        ])
        .collect()
}

fn run(args: &[String]) -> Output {
    magpend().args(args).output().unwrap()
}

/// Asserts failure with exactly one stderr line, starting `Error: ` and containing `needle`.
fn one_line_error(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "succeeded: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got:\n{err}");
    assert!(lines[0].starts_with("Error: "), "{err}");
    assert!(err.contains(needle), "'{needle}' not in: {err}");
}

fn fails(args: &[&str], needle: &str) -> Output {
    let out = magpend().args(args).output().unwrap();
    one_line_error(&out, needle);
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn tile(dir: &Path, t: usize) -> PathBuf {
    dir.join("tiles").join(format!("tile-{t:06}.rec"))
}

#[test]
fn tiles_without_a_manifest_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let r = tmp.path().join("r");
    assert!(run(&map_args(&r, "20")).status.success());
    std::fs::remove_file(r.join("manifest.json")).unwrap();
    let before = std::fs::read(r.join("mean_theta.npy")).unwrap();
    let out = run(&map_args(&r, "30"));
    one_line_error(&out, "holds 4 tile file(s) but no manifest.json");
    assert_eq!(std::fs::read(r.join("mean_theta.npy")).unwrap(), before);
    assert!(tile(&r, 0).exists(), "nothing removed without --force");
    // --force removes the old run and computes the new one.
    let mut forced = map_args(&r, "30");
    forced.push("--force".into());
    assert!(run(&forced).status.success());
    let meta = std::fs::read_to_string(r.join("meta.json")).unwrap();
    assert!(meta.contains("\"samples\": 30"), "{meta}");
}

#[test]
fn foreign_or_relabelled_tiles_are_recomputed_and_merge_refuses_them() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    assert!(run(&map_args(&a, "20")).status.success());
    assert!(run(&map_args(&b, "30")).status.success());
    std::fs::copy(tile(&b, 1), tile(&a, 1)).unwrap();
    let out = run(&map_args(&a, "20"));
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tile-000001.rec is damaged (was computed for another job"),
        "{err}"
    );
    // The recomputed tile is this run's again.
    let again = run(&map_args(&a, "20"));
    assert!(again.status.success() && again.stderr.is_empty());

    // A manifest edited to another axis does not relabel its tiles: all are recomputed.
    let text = std::fs::read_to_string(a.join("manifest.json")).unwrap();
    std::fs::write(
        a.join("manifest.json"),
        text.replacen("\"max\": 5.0", "\"max\": 6.0", 1),
    )
    .unwrap();
    let mut wider = map_args(&a, "20");
    wider[5] = "1:6:8".into();
    let out = run(&wider);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(err.matches("computed for another job").count(), 4, "{err}");

    // merge: shards of one job, with a foreign tile copied in.
    let (s0, s1) = (tmp.path().join("s0"), tmp.path().join("s1"));
    for (i, s) in [&s0, &s1].into_iter().enumerate() {
        let mut args = map_args(s, "20");
        args.extend(["--shard".into(), format!("{i}/2")]);
        assert!(run(&args).status.success());
    }
    std::fs::copy(tile(&b, 1), tile(&s1, 1)).unwrap();
    let merged = tmp.path().join("merged");
    let out = magpend()
        .args(["merge", "--quiet", "--out"])
        .arg(&merged)
        .args([&s0, &s1])
        .output()
        .unwrap();
    one_line_error(&out, "tile 1 is damaged in every shard directory");
    assert!(!merged.exists(), "a refused merge leaves no folder");
}

#[test]
fn a_second_writer_fails_at_once_and_a_dead_holders_lock_is_taken_over() {
    let tmp = tempfile::tempdir().unwrap();
    let r = tmp.path().join("r");
    let long = "map --backend cpu --quiet --f 0.5:5:64 --im 0:2:64 --transient 3000 --samples 20 --tile 16 --out";
    let mut first = std::process::Command::new(assert_cmd::cargo::cargo_bin("magpend"))
        .args(long.split(' '))
        .arg(&r)
        .spawn()
        .unwrap();
    let lock = r.join(".magpend.lock");
    let t0 = std::time::Instant::now();
    // The lock and the manifest (the run's identity, compared after the SIGKILL below).
    while !(std::fs::read_to_string(&lock).is_ok_and(|t| t.starts_with("pid "))
        && r.join("manifest.json").exists())
    {
        assert!(
            t0.elapsed().as_secs() < 20,
            "the first run never took the lock"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let started = std::time::Instant::now();
    let out = run(&map_args(&r, "30"));
    one_line_error(
        &out,
        &format!("is in use by another magpend (pid {}", first.id()),
    );
    assert!(started.elapsed().as_secs() < 5, "the second writer waited");
    first.kill().unwrap(); // SIGKILL: no handler runs; the kernel drops the flock
    first.wait().unwrap();
    assert!(lock.exists(), "the dead holder's lock file stays");
    // Same product, another run: the manifest refuses it; the stale lock does not.
    let out = run(&map_args(&r, "30"));
    one_line_error(&out, "holds a different run (plan.samples");
    let mut forced = map_args(&r, "30");
    forced.push("--force".into());
    let out = run(&forced);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn products_do_not_overwrite_each_other_and_foreign_dirs_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let r = tmp.path().join("r");
    assert!(run(&map_args(&r, "20")).status.success());
    let label = std::fs::read(r.join("label.npy")).unwrap();
    let basins = "basins --backend cpu --quiet --transient 20 --samples 20 --theta=-0.5:0.5:4 --omega=-1:1:4 --out";
    let out = magpend().args(basins.split(' ')).arg(&r).output().unwrap();
    one_line_error(&out, "holds a 'map' output (written by `");
    assert_eq!(std::fs::read(r.join("label.npy")).unwrap(), label);
    let mut ics = map_args(&r, "20");
    ics.retain(|a| a != "--tile" && a != "16");
    ics.extend(["--ics".into(), "2".into()]);
    one_line_error(&run(&ics), "not 'map --ics'");
    let merged = magpend()
        .args(["merge", "--quiet", "--out"])
        .arg(&r)
        .arg(&r)
        .output()
        .unwrap();
    one_line_error(&merged, "not 'merge'");
    // --force: the map's files go, the basins' come.
    let out = magpend()
        .args(basins.split(' '))
        .arg(&r)
        .arg("--force")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let left = names(&r);
    assert!(left.contains(&"attractors.json".to_string()), "{left:?}");
    for gone in [
        "manifest.json",
        "tiles",
        "map.png",
        "summary.csv",
        "figure.png",
    ] {
        assert!(!left.contains(&gone.to_string()), "{gone} left: {left:?}");
    }
    // A folder of someone else's files, and the root, are never written into.
    let home = tmp.path().join("home");
    std::fs::create_dir(&home).unwrap();
    std::fs::write(home.join("thesis.tex"), "...").unwrap();
    let mut args = map_args(&home, "20");
    args.push("--force".into());
    one_line_error(
        &run(&args),
        "is not empty (1 entries) and is not a magpend output directory",
    );
    assert_eq!(names(&home), ["thesis.tex"]);
    one_line_error(&run(&map_args(Path::new("/"), "20")), "/ is not empty");
}

#[test]
fn counters_and_allocations_are_checked_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 9] = [
        (
            &["map", "--transient", "4294967295", "--samples", "20"],
            "periods per instance; at most 4294967295",
        ),
        (
            &["basins", "--transient", "4294967290"],
            "periods per instance",
        ),
        (
            &["sweep", "--transient", "4294967290"],
            "periods per instance",
        ),
        (
            &[
                "map",
                "--f",
                "1e-10:2e-10:2",
                "--transient",
                "20",
                "--samples",
                "20",
            ],
            "steps per period; at most 4294967294",
        ),
        (&["map", "--dt-max", "1e-12"], "steps per period"),
        (
            &[
                "map",
                "--f",
                "1:2:1",
                "--im",
                "0:1:1",
                "--min-steps",
                "4294967295",
                "--transient",
                "20",
                "--samples",
                "20",
            ],
            "GB of memory (stage tables)",
        ),
        (
            &[
                "map",
                "--f",
                "1:2:1",
                "--im",
                "0:1:1",
                "--samples",
                "100000000",
                "--transient",
                "2",
            ],
            "GB of memory (sample windows)",
        ),
        (&["basins", "--f", "1e-9"], "steps per period"),
        (&["sweep", "--axis", "f:1e-12:1e-11:2"], "steps per period"),
    ];
    for (args, needle) in cases {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--backend", "cpu", "--quiet", "--out", o]);
        fails(&a, needle);
        assert!(!out.exists(), "{args:?} left {:?}", names(&out));
    }
    fails(
        &[
            "map",
            "--backend",
            "cpu",
            "--f",
            "0.2:10:4096",
            "--im",
            "0:5:4096",
            "--out",
            o,
        ],
        "instance-steps, above the limit of 1e13",
    );
    fails(
        &[
            "hb",
            "--simulate",
            "--transient-seconds",
            "1e308",
            "--out",
            o,
        ],
        "instance-steps",
    );
    fails(
        &["hb", "--simulate", "--f", "1e-9", "--out", o],
        "steps per period",
    );
    fails(&["simulate", "--f", "1e-9", "--out", o], "steps per period");
    fails(&["simulate", "--f", "1e308", "--out", o], "steps requested");
    assert!(!out.exists());
}

#[test]
fn ranges_that_overflow_are_refused_up_front() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tmp.path().join("o");
    let o = o.to_str().unwrap();
    fails(
        &["map", "--f", "1:5:1", "--im=-1e308:1e308:1", "--out", o],
        "is too wide",
    );
    fails(
        &["basins", "--theta=-1e308:1e308:4", "--out", o],
        "is too wide",
    );
    fails(
        &["sweep", "--axis", "im:0:1e308:3", "--out", o],
        "is too wide",
    );
    fails(
        &["statics", "--i-range=-1e308:1e308:3", "--out", o],
        "is too wide",
    );
    fails(
        &["hb", "--im-range=-1e308:1e308:3", "--out", o],
        "is too wide",
    );
    for args in [
        ["statics", "--i-range", "0:1:4000000000"],
        ["hb", "--im-range", "0.01:1:4000000000"],
        ["sweep", "--axis", "im:0:1:4000000000"],
    ] {
        let mut a = args.to_vec();
        a.extend(["--out", o]);
        fails(&a, "N = 4000000000 in '");
        fails(&a, "is too many points: expected at most 1000000");
    }
    fails(
        &["statics", "--search-max", "1e308", "--out", o],
        "--search-max 1e308 rad is too large",
    );
    fails(
        &["statics", "--theta-max", "1e308", "--out", o],
        "--theta-max 1e308 rad is too large",
    );
    assert!(!Path::new(o).exists());
}

#[test]
fn a_failed_write_leaves_no_temporary_file() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("a.npy");
    let mut f = magpend::io::atomic::AtomicFile::create(&path).unwrap();
    f.write(b"partial").unwrap();
    // Make the rename fail: the target is a non-empty directory.
    std::fs::create_dir(&path).unwrap();
    std::fs::write(path.join("x"), "").unwrap();
    assert!(f.commit().is_err());
    assert_eq!(names(tmp.path()), ["a.npy"], "the temporary file is gone");
}

#[test]
fn messages_are_short_and_say_what_to_type() {
    let long = format!("1:5:{}", "9".repeat(100_000));
    let out = magpend().args(["map", "--f", &long]).output().unwrap();
    one_line_error(&out, "more characters)");
    assert!(out.stderr.len() < 1000, "{} bytes echoed", out.stderr.len());
    fails(
        &["map", "--f", "-1:5:8"],
        "is written with '=', e.g. --f=-1:5:8",
    );
    fails(
        &["map", "--tile", "1000000000000"],
        "is too large: expected a whole number from 1 to 4294967295",
    );
    fails(&["map", "--f=2e308:3:4"], "2e308 is not finite");
    fails(
        &["map", "--f=1e308:1e307:3"],
        "MIN = 1e308 is not below MAX = 1e307",
    );
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("paper");
    let started = std::time::Instant::now();
    fails(
        &["paper", "--backend", "bogus", "--out", p.to_str().unwrap()],
        "--backend 'bogus' is not a backend: expected one of auto, cpu, gpu",
    );
    assert!(started.elapsed().as_secs() < 5 && !p.exists());
}

#[test]
fn a_map_records_the_square_currents_effective_duty() {
    let tmp = tempfile::tempdir().unwrap();
    let r = tmp.path().join("r");
    let mut args = map_args(&r, "20");
    args.extend(["--current", "square", "--duty", "1e-9"].map(String::from));
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(r.join("meta.json")).unwrap()).unwrap();
    let d = &meta["settings"]["effective_duty"];
    // Cell centres 1.25..4.75 Hz at dt_max 2.5e-4 s: N about 3200 down to 844, one step on
    // (the duty 1e-9 is clamped to one step), so the effective duty is 1/N.
    let (min, max) = (d["min"].as_f64().unwrap(), d["max"].as_f64().unwrap());
    for (duty, n) in [(min, 3200.0), (max, 844.0)] {
        let steps = 1.0 / duty;
        assert!(
            (steps - n).abs() <= 2.0 && steps.round() % 2.0 == 0.0,
            "{meta}"
        );
    }
    assert_eq!(meta["settings"]["duty"].as_f64(), Some(1e-9));
}

#[test]
fn ambiguous_or_overflowing_parameter_sets_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let paper = magpend::model::params::PAPER_TOML;
    let o = tmp.path().join("o");
    let cases = [
        (
            format!("{paper}\nsigma = 1e-3\nepsilon = 2e-3\n"),
            "gives both k, Q, r, l and sigma, epsilon",
        ),
        (
            paper.replace("gamma = 5.800e-2", "gamma = 1e308"),
            "(C + gamma) / J = inf: expected a finite value (check C, gamma, J)",
        ),
        (
            paper.replace("r = ", "r = 1e300 #"),
            "epsilon = inf: expected a finite value (check r, l or epsilon)",
        ),
        (
            paper.replace("beta = ", "# beta = "),
            "missing field `beta`",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let file = tmp.path().join(format!("p{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = fails(
            &[
                "simulate",
                "--params",
                file.to_str().unwrap(),
                "--out",
                o.to_str().unwrap(),
            ],
            needle,
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("line 1"), "{err}");
    }
    assert!(!o.exists(), "nothing written");
}

/// Pieces of values as a user might mistype them: numbers of every size, signs, separators, words.
const PIECES: [&str; 24] = [
    "0",
    "1",
    "7",
    "-",
    "+",
    ".",
    "e",
    "E",
    ":",
    ",",
    " ",
    "inf",
    "nan",
    "NaN",
    "1e308",
    "-1e308",
    "1e-308",
    "1e300",
    "18446744073709551616",
    "4294967296",
    "é",
    "0x10",
    "_",
    "99999999999999999999999999",
];

/// A value made of up to 6 pieces, or any short string at all.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => proptest::collection::vec(proptest::sample::select(&PIECES[..]), 0..7)
            .prop_map(|p| p.concat()),
        1 => "\\PC{0,12}",
        1 => any::<f64>().prop_map(|x| x.to_string()),
    ]
}

/// A value as the parsers see it: one token, `A:B:C` or `A,B`.
fn argument() -> impl Strategy<Value = String> {
    prop_oneof![
        token(),
        (token(), token(), token()).prop_map(|(a, b, c)| format!("{a}:{b}:{c}")),
        (token(), token()).prop_map(|(a, b)| format!("{a},{b}")),
    ]
}

/// A bounded number of cases, the same on every run (a fixed seed; no failure files written);
/// `PROPTEST_CASES=N` runs N instead (a longer search on a quiet machine).
fn bounded(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|n| n.parse().ok())
            .unwrap_or(cases),
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(12),
        ..ProptestConfig::default()
    }
}

/// Whether `err` names (part of) `input`: the whole, or one of its `:`/`,` separated parts.
fn names_value(err: &str, input: &str) -> bool {
    let cut: String = input.chars().take(40).collect();
    err.contains(&cut)
        || input
            .split([':', ','])
            .any(|p| !p.trim().is_empty() && err.contains(p))
}

proptest! {
    #![proptest_config(bounded(512))]

    #[test]
    fn argument_parsers_never_panic_and_name_the_value(s in argument()) {
        use magpend::cli::parse;
        let results = std::panic::catch_unwind(|| {
            [
                parse::finite(&s).map(|_| ()),
                parse::positive(&s).map(|_| ()),
                parse::duty(&s).map(|_| ()),
                parse::periods(&s).map(|_| ()),
                parse::count(&s).map(|_| ()),
                parse::big_count(&s).map(|_| ()),
                parse::ic(&s).map(|_| ()),
                parse::axis(&s).map(|_| ()),
                parse::point_range(&s).map(|_| ()),
                magpend::products::sweep::SweepRange::parse(&s).map(|_| ()),
                magpend::job::tiles::Shard::parse(&s).map(|_| ()),
            ]
        });
        prop_assert!(results.is_ok(), "a parser panicked on {s:?}");
        for (i, r) in results.unwrap().iter().enumerate() {
            if let Err(e) = r {
                prop_assert!(!e.contains('\n') && !e.is_empty(), "parser {i}, {s:?}: {e}");
                prop_assert!(names_value(e, &s), "parser {i}, {s:?}: {e}");
            }
        }
        if let Ok(a) = parse::axis(&s) {
            prop_assert!(a.min.is_finite() && a.max.is_finite() && a.min < a.max && a.n >= 1, "{s:?}");
        }
        if let Ok(r) = parse::point_range(&s) {
            prop_assert!(r.n <= parse::MAX_POINTS, "{s:?}");
            prop_assert!(r.points().iter().all(|x| x.is_finite()), "{s:?}");
        }
        if let Ok(x) = parse::positive(&s) {
            prop_assert!(x.is_finite() && x > 0.0, "{s:?}");
        }
        if let Ok(d) = parse::duty(&s) {
            prop_assert!(d > 0.0 && d < 1.0, "{s:?}");
        }
    }

    #[test]
    fn parameter_files_never_panic_and_name_the_key(
        pick in any::<proptest::sample::Index>(),
        how in 0..3usize,
        token in token(),
    ) {
        use magpend::model::Params;
        let paper = magpend::model::params::PAPER_TOML;
        let keyed: Vec<(usize, &str)> = paper
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.starts_with('#'))
            .filter_map(|(i, l)| l.split_once(" = ").map(|(k, _)| (i, k.trim())))
            .collect();
        let (line, key) = keyed[pick.index(keyed.len())];
        let text: String = paper
            .lines()
            .enumerate()
            .flat_map(|(i, l)| match (i == line, how) {
                (false, _) => vec![l.to_string()],
                (true, 0) => vec![format!("{key} = {token}")],
                (true, 1) => vec![],
                (true, _) => vec![l.to_string(), l.to_string()],
            })
            .collect::<Vec<_>>()
            .join("\n");
        let result = std::panic::catch_unwind(|| Params::from_toml_str(&text, "p.toml"));
        prop_assert!(result.is_ok(), "the loader panicked on {key} = {token:?} (case {how})");
        match result.unwrap() {
            Ok(p) => {
                let optional = how == 1 && key == "name";
                prop_assert!(how == 0 || optional, "{key} removed or repeated yet accepted");
                prop_assert!(p.natural_frequency().is_finite() || p.c + p.gamma < 0.0);
                prop_assert!(p.sigma().is_finite() && p.epsilon().is_finite());
            }
            Err(e) => {
                let e = e.to_string();
                prop_assert!(!e.contains('\n'), "{key} = {token:?}: {e}");
                prop_assert!(e.contains(key), "{key} = {token:?} (case {how}): {e}");
                prop_assert!(!e.contains("line 1:"), "{key} = {token:?}: {e}");
            }
        }
    }
}

#[test]
fn conversions_and_simulations_that_overflow_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    fails(
        &["convert", "--a", "1e308", "--b", "1e-308"],
        "converting a = 1e308 N·m, b = 1e-308 rad gives sigma = NaN: expected inputs whose conversion is finite",
    );
    let h = tmp.path().join("hb");
    let h = h.to_str().unwrap();
    let args =
        "hb --simulate --ic=1e308,0 --im-range 0.01:0.02:2 --periods 2 --transient-seconds 1";
    let mut args: Vec<&str> = args.split(' ').collect();
    args.extend(["--out", h]);
    fails(&args, "diverged (non-finite state)");
    assert!(!Path::new(h).exists(), "no table of NaNs, no empty folder");
    // The ranges themselves are refused before anything runs.
    fails(
        &["hb", "--im-range=-1e308:1e308:3", "--out", h],
        "is too wide",
    );
}

#[test]
fn a_cause_is_printed_once_and_merge_names_its_engine_in_words() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tmp.path().join("o");
    let out = fails(
        &[
            "simulate",
            "--params",
            tmp.path().to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
        ],
        "Is a directory (os error 21)",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("os error 21").count(), 1, "{err}");
    let (s0, s1) = (tmp.path().join("s0"), tmp.path().join("s1"));
    for (i, s) in [&s0, &s1].into_iter().enumerate() {
        let mut args = map_args(s, "20");
        args.extend(["--shard".into(), format!("{i}/2")]);
        assert!(run(&args).status.success());
    }
    let merged = tmp.path().join("merged");
    let out = magpend()
        .args(["merge", "--out"])
        .arg(&merged)
        .args([&s0, &s1])
        .output()
        .unwrap();
    assert!(out.status.success());
    let meta = std::fs::read_to_string(merged.join("meta.json")).unwrap();
    let meta: serde_json::Value = serde_json::from_str(&meta).unwrap();
    let engine = meta["results"]["engine"].as_str().unwrap();
    assert!(
        engine.starts_with("backend cpu") && !engine.contains('{'),
        "{engine}"
    );
}

/// Every name under `dir`, folders included (relative paths), sorted.
fn tree(dir: &Path) -> Vec<String> {
    let mut all = Vec::new();
    for name in names(dir) {
        let path = dir.join(&name);
        if path.is_dir() {
            all.extend(tree(&path).into_iter().map(|n| format!("{name}/{n}")));
        }
        all.push(name);
    }
    all.sort();
    all
}

fn temporaries(dir: &Path) -> Vec<String> {
    tree(dir)
        .into_iter()
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

/// Starts `args` (stderr captured), waits until `ready(dir)`, sends SIGINT, and returns the exit
/// status, stderr and the seconds from the signal to the exit.
fn interrupt_when(
    args: &[String],
    dir: &Path,
    ready: impl Fn(&Path) -> bool,
) -> (std::process::ExitStatus, String, f64) {
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("magpend"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !ready(dir) {
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "finished ({status}) before the phase to interrupt: {:?}",
                tree(dir)
            );
        }
        assert!(t0.elapsed().as_secs() < 60, "the phase never came");
        std::thread::sleep(Duration::from_millis(2));
    }
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let signalled = Instant::now();
    let out = child.wait_with_output().unwrap();
    let took = signalled.elapsed().as_secs_f64();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
        took,
    )
}

/// The stop-at-once line is the last one on stderr, and the only error.
fn stopped_at_once(status: std::process::ExitStatus, err: &str, took: f64) {
    assert_eq!(status.code(), Some(130), "{status}: {err}");
    assert!(took < 1.0, "took {took:.2} s to stop: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        lines.iter().filter(|l| l.starts_with("Error")).count(),
        1,
        "{err}"
    );
    assert!(
        lines
            .last()
            .unwrap()
            .starts_with("Error: interrupted: stopped at once ("),
        "{err}"
    );
}

#[test]
fn a_first_sigint_while_a_map_writes_its_outputs_stops_at_once_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let r = tmp.path().join("r");
    // Cheap cells, many of them: the outputs take a few tenths of a second after the last tile.
    let args: Vec<String> = "map --backend cpu --quiet --f 1:5:500 --im 0:2:500 --transient 0 --samples 20 --min-steps 2 --dt-max 100 --tile 125000 --out"
        .split(' ')
        .map(String::from)
        .chain([r.display().to_string()])
        .collect();
    let all_tiles = |dir: &Path| -> bool {
        let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
            return false;
        };
        let m: serde_json::Value = serde_json::from_str(&text).unwrap();
        let t = &m["tiling"];
        let n = |a: &str, b: &str| t[a].as_u64().unwrap().div_ceil(t[b].as_u64().unwrap());
        let count = n("rows", "block_rows") * n("cols", "block_cols");
        names(&dir.join("tiles"))
            .iter()
            .filter(|n| n.ends_with(".rec"))
            .count() as u64
            == count
    };
    let (status, err, took) = interrupt_when(&args, &r, all_tiles);
    stopped_at_once(status, &err, took);
    assert_eq!(temporaries(&r), Vec::<String>::new());
    assert!(!r.join("meta.json").exists(), "stopped before the end");
    // What was written is complete and recorded (so --force can remove it).
    let marker: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(r.join(".magpend-dir.json")).unwrap())
            .unwrap();
    for name in names(&r).iter().filter(|n| n.ends_with(".npy")) {
        assert!(
            marker["files"]
                .as_array()
                .unwrap()
                .contains(&name.as_str().into()),
            "{name} not in {marker}"
        );
    }
    let tiles: Vec<Vec<u8>> = (0..4)
        .map(|t| std::fs::read(tile(&r, t)).unwrap())
        .collect();
    let again = run(&args);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(r.join("meta.json").exists() && r.join("figure.png").exists());
    for (t, bytes) in tiles.iter().enumerate() {
        assert!(
            &std::fs::read(tile(&r, t)).unwrap() == bytes,
            "tile {t} recomputed"
        );
    }
}

#[test]
fn a_first_sigint_while_writing_a_table_stops_at_once_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let s = tmp.path().join("s");
    let args: Vec<String> = "simulate --periods 1000 --transient 0 --csv-rows-per-period 200 --out"
        .split(' ')
        .map(String::from)
        .chain([s.display().to_string()])
        .collect();
    let writing = |dir: &Path| {
        names(dir)
            .iter()
            .any(|n| n.starts_with(".trajectory.csv.tmp-"))
    };
    let (status, err, took) = interrupt_when(&args, &s, writing);
    stopped_at_once(status, &err, took);
    assert!(err.contains("1 file(s) being written removed"), "{err}");
    assert!(
        !s.exists(),
        "the folder it made holds nothing: {:?}",
        tree(&s)
    );
}

#[test]
fn a_rerun_with_other_settings_is_refused_for_every_product() {
    let tmp = tempfile::tempdir().unwrap();
    let quick = "--transient 20 --samples 20 --backend cpu --quiet";
    let cases: [(&str, &str, &str, &str); 7] = [
        (
            "basins",
            "--theta=-0.5:0.5:3 --omega=-1:1:3",
            "--im 0.18",
            "im: 0.17 vs 0.18",
        ),
        (
            "sweep",
            "--axis im:0:1:3 --direction independent",
            "--axis im:0:1:4",
            "axis.range.n: 3 vs 4",
        ),
        (
            "map",
            "--ics 2 --f 1:5:2 --im 0:2:2",
            "--ics 3",
            "ics: 2 vs 3",
        ),
        (
            "simulate",
            "--periods 5 --transient 5",
            "--ic 0.2,0",
            "ic: [0.1,0.0] vs [0.2,0.0]",
        ),
        ("hb", "--im-range 0.01:1:5", "--f 3.3", "f: 3.2 vs 3.3"),
        (
            "statics",
            "--i-range 0:1:11",
            "--theta-max 0.5",
            "theta_max: 0.6 vs 0.5",
        ),
        (
            "basins",
            "--theta=-0.5:0.5:3 --omega=-1:1:3",
            "--samples 24",
            "plan.samples: 20 vs 24",
        ),
    ];
    for (i, (cmd, base, change, difference)) in cases.into_iter().enumerate() {
        let dir = tmp.path().join(format!("d{i}"));
        let mut args: Vec<String> = std::iter::once(cmd)
            .chain(base.split(' '))
            .chain(if ["basins", "sweep", "map"].contains(&cmd) {
                quick.split(' ').collect::<Vec<_>>()
            } else {
                vec![]
            })
            .map(String::from)
            .chain(["--out".to_string(), dir.display().to_string()])
            .collect();
        let first = run(&args);
        assert!(
            first.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&first.stderr)
        );
        // The same settings again: computed again, accepted.
        assert!(run(&args).status.success(), "{cmd} again");
        let meta = std::fs::read(dir.join("meta.json")).unwrap();
        let plain = args.clone();
        let (flag, value) = change.split_once(' ').unwrap();
        match args.iter().position(|a| a == flag) {
            Some(at) => args[at + 1] = value.to_string(),
            None => args.extend([flag.to_string(), value.to_string()]),
        }
        let refused = run(&args);
        one_line_error(
            &refused,
            &format!("holds a different '{}' run ({difference}, there vs here): use another --out, or --force", if cmd == "map" { "map --ics" } else { cmd }),
        );
        assert!(
            std::fs::read(dir.join("meta.json")).unwrap() == meta,
            "{cmd}: untouched"
        );
        args.push("--force".into());
        let forced = run(&args);
        assert!(
            forced.status.success(),
            "{cmd} --force: {}",
            String::from_utf8_lossy(&forced.stderr)
        );
        assert!(
            std::fs::read(dir.join("meta.json")).unwrap() != meta,
            "{cmd}: replaced"
        );
        // And now the first settings are the different run.
        one_line_error(&run(&plain), "holds a different");
    }
}

#[test]
fn flags_that_a_mode_ignores_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tmp.path().join("o");
    let o = o.to_str().unwrap();
    let cases: [(&[&str], &str); 8] = [
        (
            &["map", "--adapter", "0"],
            "--adapter '0' names a GPU adapter, which --backend cpu does not use",
        ),
        (
            &["basins", "--backend", "cpu", "--adapter", "llvmpipe"],
            "which --backend cpu does not use",
        ),
        (
            &["sweep", "--backend", "gpu", "--threads", "2"],
            "--threads 2 sets the CPU engine's threads, which --backend gpu does not use",
        ),
        (
            &["map", "--transient", "10", "--min-periods", "5"],
            "'--transient <PERIODS>' cannot be used with '--min-periods <PERIODS>'",
        ),
        (
            &["basins", "--transient", "10", "--max-time", "50"],
            "cannot be used with '--max-time <SECONDS>'",
        ),
        (
            &["sweep", "--transient", "10", "--check-every", "4"],
            "cannot be used with '--check-every <PERIODS>'",
        ),
        (
            &["simulate", "--duty", "0.3"],
            "--duty 0.3 applies to --current square only, not sine",
        ),
        (
            &["map", "--min-confidence", "0.5"],
            "required arguments were not provided: --ensemble <K>",
        ),
    ];
    for (args, needle) in cases {
        let mut a = args.to_vec();
        a.extend(["--out", o]);
        fails(&a, needle);
        assert!(!Path::new(o).exists(), "{args:?}");
    }
    fails(
        &["map", "--ics", "2", "--tile", "16", "--out", o],
        "expected no --shard, --resume or --tile with them",
    );
    // --min-periods that outlast --max-time: min-periods wins, said on stderr (a short --max-time
    // over a wide f range is a documented use, so it is not refused).
    let out = magpend()
        .args("map --backend cpu --quiet --f 1:5:1 --im 0:1:1 --min-periods 400 --max-periods 400 --max-time 60 --samples 20 --out".split(' '))
        .arg(o)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(
        err.trim(),
        "warning: --min-periods 400 at f = 3.0000 Hz last 133 s, above --max-time 60 s: below f = 6.6667 Hz cells run --min-periods periods (lower --min-periods for --max-time to hold)"
    );
}

#[test]
fn a_full_disk_is_one_line_and_leaves_no_temporary_file() {
    let tmp = tempfile::tempdir().unwrap();
    let bin = assert_cmd::cargo::cargo_bin("magpend");
    // RLIMIT_FSIZE: a write past 16 KiB fails with EFBIG, as a full disk fails with ENOSPC.
    let cases = [
        ("map --backend cpu --quiet --f 1:5:32 --im 0:2:32 --transient 20 --samples 20 --tile 1024", "tile-000000.rec"),
        ("map --backend cpu --quiet --f 1:5:32 --im 0:2:32 --transient 20 --samples 20 --tile 256", ".npy"),
        ("simulate --periods 40 --transient 10", "trajectory.csv"),
        ("basins --backend cpu --quiet --theta=-0.5:0.5:8 --omega=-1:1:8 --transient 20 --samples 20", ".png"),
    ];
    for (i, (args, what)) in cases.into_iter().enumerate() {
        let dir = tmp.path().join(format!("d{i}"));
        let out = std::process::Command::new("bash")
            .arg("-c")
            .arg(format!(
                "trap '' XFSZ; ulimit -f 16; exec \"$0\" {args} --out \"$1\""
            ))
            .arg(&bin)
            .arg(&dir)
            .output()
            .unwrap();
        one_line_error(&out, "File too large (os error 27)");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("cannot write {}", dir.display())) && err.contains(what),
            "{args}: {err}"
        );
        assert_eq!(temporaries(&dir), Vec::<String>::new(), "{args}");
    }
}

#[test]
fn bench_refuses_the_other_engines_flags_and_work_over_the_limit() {
    fails(
        &["bench", "--backend", "cpu", "--steps", "100"],
        "--steps is the GPU kernel's (--backend gpu): --backend cpu does not use it",
    );
    fails(
        &["bench", "--backend", "gpu", "--precision", "f32"],
        "--precision is the CPU engine's (--backend cpu): --backend gpu does not use it",
    );
    fails(
        &["bench", "--backend", "cpu", "--n", "4294967295"],
        "--n 4294967295: expected at most 4096",
    );
    // 64² instances × 5 periods × 20000 steps at the lowest f, 2^32 times: far over 1e13.
    let started = Instant::now();
    fails(
        &["bench", "--backend", "cpu", "--repeat", "4294967295"],
        "--repeat 4294967295",
    );
    assert!(started.elapsed() < Duration::from_secs(10));
}

#[test]
fn threads_beyond_four_per_core_are_refused_before_any_work() {
    let most = 4 * std::thread::available_parallelism().map_or(1, |n| n.get());
    let over = most.max(16) + 1;
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("never-written");
    for args in [
        vec!["bench".to_string(), "--backend".into(), "cpu".into()],
        map_args(&out_dir, "32"),
    ] {
        let mut args = args;
        args.push(format!("--threads={over}"));
        let out = run(&args);
        one_line_error(
            &out,
            &format!("--threads {over}: expected 1 to {}", over - 1),
        );
        assert!(
            !out_dir.exists(),
            "a refused run left {}",
            out_dir.display()
        );
    }
}
