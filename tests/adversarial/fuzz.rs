//! A seeded fuzz of the whole CLI surface: argument vectors over every subcommand's flags (read
//! from the binary's own `--help`, so a new flag is fuzzed the day it is added), values from a
//! table of hostile numbers, run under an address-space limit and a time bound.
//!
//! Each case starts from a small, fast invocation of one subcommand and replaces or adds one to
//! three flags. It must end by itself within the time bound, neither panic nor die on a signal,
//! exit 0, 1 or 2, print exactly one `Error: ` line when it fails, and, when it succeeds, write no
//! non-finite number to stdout or to a CSV or JSON file. `MAGPEND_FUZZ_CASES` (default 160) and
//! `MAGPEND_FUZZ_SEED` choose the run; a failing case prints the exact command to rerun.

use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The address-space limit of every case (RLIMIT_AS): a hostile count must be refused before it
/// is allocated, not after the machine is out of memory.
const ADDRESS_SPACE: u64 = 8 << 30;

/// The wall-clock bound of one case; the base invocations take well under a second on an idle
/// core, and a refusal a few milliseconds.
const TIME_BOUND: Duration = Duration::from_secs(180);

/// Small, fast invocations: (subcommand, flags with their values, positional arguments).
/// Commands that serve forever (`explore`) or whose smallest run takes minutes (`paper`) are
/// left out; `devices` has no flags.
#[allow(clippy::type_complexity)]
fn bases() -> Vec<(
    &'static str,
    Vec<(&'static str, &'static str)>,
    Vec<&'static str>,
)> {
    let map = vec![
        ("backend", "cpu"),
        ("quiet", ""),
        ("f", "1:5:4"),
        ("im", "0:2:4"),
        ("transient", "10"),
        ("samples", "8"),
    ];
    let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/experiment-demo");
    let record: &'static str = Box::leak(format!("{demo}/sine-3.2Hz-230mA.csv").into_boxed_str());
    let experiment: &'static str = Box::leak(format!("{demo}/experiment.toml").into_boxed_str());
    vec![
        ("map", map.clone(), vec![]),
        (
            "basins",
            vec![
                ("backend", "cpu"),
                ("quiet", ""),
                ("f", "3.2"),
                ("im", "0.17"),
                ("theta", "-0.5:0.5:4"),
                ("omega", "-1:1:4"),
                ("transient", "10"),
                ("samples", "8"),
            ],
            vec![],
        ),
        (
            "sweep",
            vec![
                ("backend", "cpu"),
                ("quiet", ""),
                ("axis", "im:0:2:4"),
                ("f", "3.2"),
                ("transient", "10"),
                ("samples", "8"),
            ],
            vec![],
        ),
        (
            "simulate",
            vec![
                ("f", "3.2"),
                ("im", "0.2"),
                ("transient", "2"),
                ("periods", "4"),
            ],
            vec![],
        ),
        ("orbit", vec![("f", "3.2"), ("im", "0.2")], vec![]),
        (
            "continue",
            vec![
                ("f", "3.2"),
                ("axis", "im:0.15:0.25"),
                ("from", "0.1,0"),
                ("max-points", "6"),
            ],
            vec![],
        ),
        (
            "curves",
            vec![
                ("from", "/nonexistent/bifurcations.json"),
                ("max-points", "6"),
                ("quiet", ""),
            ],
            vec![],
        ),
        (
            "overlay",
            vec![],
            vec!["/nonexistent/map", "/nonexistent/curves"],
        ),
        ("merge", vec![("quiet", "")], vec!["/nonexistent/shard"]),
        ("statics", vec![("i-range", "0:1:4")], vec![]),
        ("hb", vec![("f", "3.2"), ("im-range", "0:1:4")], vec![]),
        ("convert", vec![("a", "1e-3"), ("b", "0.1")], vec![]),
        ("params", vec![], vec![]),
        (
            "verify",
            vec![("n", "2"), ("max-periods", "10"), ("max-time", "5")],
            vec![],
        ),
        (
            "bench",
            vec![
                ("backend", "cpu"),
                ("n", "64"),
                ("periods", "1"),
                ("repeat", "1"),
            ],
            vec![],
        ),
        (
            "classify",
            vec![("f", "3.2"), ("counts-per-rev", "1000")],
            vec![record],
        ),
        (
            "compare",
            vec![
                ("records", "sine-3.2Hz-230mA"),
                ("models", "charges"),
                ("transient", "10"),
                ("quiet", ""),
            ],
            vec![experiment],
        ),
        (
            "fit",
            vec![
                ("fit", "beta"),
                ("records", "square-1.3Hz-300mA"),
                ("seconds", "2"),
                ("quiet", ""),
            ],
            vec![experiment],
        ),
    ]
}

/// One flag of a subcommand as its `--help` lists it.
#[derive(Clone, Debug)]
struct Flag {
    name: String,
    /// `None` for a switch; else the value's placeholder (`HZ`, `MIN:MAX:N`, ...).
    placeholder: Option<String>,
    /// The listed `Possible values`, for enumerations.
    choices: Vec<String>,
}

/// The flags of `magpend SUB --help`, without `--help`, `--version` and `--out` (every case
/// writes into its own temporary folder), and whether SUB takes `--out`.
fn flags_of(sub: &str) -> (Vec<Flag>, bool) {
    let out = Command::new(env!("CARGO_BIN_EXE_magpend"))
        .args([sub, "--help"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{sub} --help failed");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let takes_out = text.contains("--out <");
    let mut flags: Vec<Flag> = Vec::new();
    let mut in_choices = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        if let Some(rest) = trimmed
            .strip_prefix("--")
            .or_else(|| trimmed.get(4..).and_then(|r| r.strip_prefix("--")))
            .filter(|_| indent <= 6 && (trimmed.starts_with("--") || trimmed.starts_with('-')))
        {
            in_choices = false;
            let mut words = rest.splitn(2, [' ', '=']);
            let name = words.next().unwrap_or("").trim_end_matches(',').to_string();
            let placeholder = words
                .next()
                .and_then(|w| w.trim().strip_prefix('<'))
                .and_then(|w| w.split('>').next())
                .map(str::to_string);
            if !["help", "version", "out"].contains(&name.as_str()) && !name.is_empty() {
                flags.push(Flag {
                    name,
                    placeholder,
                    choices: Vec::new(),
                });
            }
        } else if trimmed.starts_with("Possible values:") {
            in_choices = true;
        } else if in_choices && trimmed.starts_with("- ") {
            let value = trimmed[2..]
                .split([':', ' '])
                .next()
                .unwrap_or("")
                .to_string();
            if let Some(flag) = flags.last_mut() {
                flag.choices.push(value);
            }
        } else if in_choices && !trimmed.is_empty() && !trimmed.starts_with('-') {
            in_choices = false;
        }
    }
    (flags, takes_out)
}

/// Hostile scalars: zero, negatives, the edges of u32 and u64, tiny and huge, non-finite, empty.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "4294967295",
    "4294967296",
    "4294967297",
    "18446744073709551615",
    "18446744073709551616",
    "1e-300",
    "1e300",
    "-1e300",
    "NaN",
    "inf",
    "-inf",
    "",
    "0.5",
    "3",
];

/// Hostile axes (`MIN:MAX:N` and its relatives).
const AXES: &[&str] = &[
    "1:0:8",
    "0:1:4294967295",
    "0:1:18446744073709551615",
    "0:1:0",
    "0:1:1",
    "nan:1:4",
    "0:inf:4",
    "-1e300:1e300:4",
    "0:1e-300:4",
    "1:1:4",
    "0:1",
    "0:1:-3",
    "0:1:4:5",
    "im:0:1:4294967297",
    "f:1e300:1e301:4",
    "f:0:0:2",
];

/// Hostile pairs and lists.
const LISTS: &[&str] = &[
    "nan,0",
    "1e300,0",
    "0",
    "0,0,0",
    "",
    "inf,-inf",
    ",",
    "1,",
    "0/0",
    "1/0",
    "5/4",
    "4294967296/4294967297",
];

/// Hostile paths, all inside the case's own folder or certainly absent; never a folder that
/// `--force` could clear outside it.
const PATHS: &[&str] = &[
    "",
    ".",
    "/nonexistent/x",
    "/dev/null",
    "a/b/c",
    "missing.toml",
];

/// A small xorshift generator: the same seed gives the same cases on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a>(&mut self, from: &'a [&'a str]) -> &'a str {
        from[self.below(from.len())]
    }
}

/// A hostile value for `flag`, chosen by the kind its placeholder names.
fn hostile(flag: &Flag, rng: &mut Rng) -> String {
    let p = flag.placeholder.as_deref().unwrap_or("");
    if !flag.choices.is_empty() && rng.below(2) == 0 {
        return flag.choices[rng.below(flag.choices.len())].clone();
    }
    let table: &[&str] = if p.contains(':') {
        AXES
    } else if p.contains(',') || p.contains('/') {
        LISTS
    } else if p.contains("FILE")
        || p.contains("DIR")
        || p.contains("JSON")
        || p.contains("CURVES")
        || p.contains("TOML")
    {
        PATHS
    } else if !flag.choices.is_empty() || p.contains("NAME") {
        &["bogus", "", "0", "99"]
    } else {
        NUMBERS
    };
    // Now and then a value from another kind's table: a path where a number is expected, etc.
    match rng.below(8) {
        0 => rng.pick(AXES).to_string(),
        1 => rng.pick(LISTS).to_string(),
        _ => rng.pick(table).to_string(),
    }
}

/// What went wrong in one case, or `None`.
fn judge(
    status: Option<i32>,
    took: Duration,
    stderr: &str,
    written: &[(String, String)],
    base_nan: &[String],
) -> Option<String> {
    let Some(code) = status else {
        return Some(if took >= TIME_BOUND {
            format!("no exit within {TIME_BOUND:?}")
        } else {
            "killed by a signal".into()
        });
    };
    if stderr.contains("panicked") || code == 101 {
        return Some(format!("panic (exit {code}): {}", last_lines(stderr)));
    }
    if ![0, 1, 2].contains(&code) {
        return Some(format!("exit {code}: {}", last_lines(stderr)));
    }
    if code != 0 {
        let errors: Vec<&str> = stderr
            .lines()
            .filter(|l| l.starts_with("Error: "))
            .collect();
        if errors.len() != 1 {
            return Some(format!(
                "exit {code} with {} `Error: ` lines: {}",
                errors.len(),
                last_lines(stderr)
            ));
        }
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
        if last != Some(errors[0]) {
            return Some(format!(
                "the error is not the last line: {}",
                last_lines(stderr)
            ));
        }
        return None;
    }
    // NaN marks "undefined" in some tables (no off-centre equilibrium at I = 0, an amplitude
    // the first harmonic cannot give): a file may hold NaN when the base run's file does too.
    written
        .iter()
        .find(|(name, text)| {
            has_word(text, &["inf", "infinity", "-inf"])
                || (has_word(text, &["nan"]) && !base_nan.contains(name))
        })
        .map(|(name, _)| format!("exit 0 with a non-finite number in {name}"))
}

fn last_lines(s: &str) -> String {
    let lines: Vec<&str> = s.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(3)..].join(" | ")
}

/// Whether `text` holds one of `words` (lower case) as a whole word, case-insensitively (so
/// `info` and `infinite` do not count).
fn has_word(text: &str, words: &[&str]) -> bool {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .any(|w| words.contains(&w.to_ascii_lowercase().as_str()))
}

/// Stdout and every CSV file written under `dir`, as (name relative to `dir`, text). JSON is
/// left out: serde writes a non-finite number as `null`, and its descriptions name NaN.
fn written_text(stdout: &str, dir: &Path) -> Vec<(String, String)> {
    let mut texts = vec![("stdout".to_string(), stdout.to_string())];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().and_then(|x| x.to_str()) == Some("csv") {
                if let Ok(text) = std::fs::read_to_string(&path) {
                    let name = path.strip_prefix(dir).unwrap_or(&path);
                    texts.push((name.display().to_string(), text));
                }
            }
        }
    }
    texts
}

/// Runs one argument vector in `dir` under the limits; returns (exit code, wall time, stdout,
/// stderr). The child is killed at the time bound.
fn run_case(args: &[String], dir: &Path) -> (Option<i32>, Duration, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_magpend"));
    cmd.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: ADDRESS_SPACE,
                rlim_max: ADDRESS_SPACE,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd.spawn().unwrap();
    let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut s).ok();
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut s).ok();
        s
    });
    let code = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if start.elapsed() >= TIME_BOUND {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let took = start.elapsed();
    let stdout = String::from_utf8_lossy(&reader.join().unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&err_reader.join().unwrap()).into_owned();
    (code, took, stdout, stderr)
}

/// Shell-quotes an argument vector for the failure report.
fn quoted(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if a.is_empty() || a.contains([' ', '\'', '"', '|', '*', '$']) {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn hostile_argument_vectors_over_every_subcommand_end_cleanly() {
    let cases: usize = std::env::var("MAGPEND_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(160);
    let seed: u64 = std::env::var("MAGPEND_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x9e37_79b9_7f4a_7c15);
    let mut rng = Rng(seed | 1);
    let bases = bases();
    let mut helps: BTreeMap<&str, Vec<Flag>> = BTreeMap::new();
    let mut takes_out: BTreeMap<&str, bool> = BTreeMap::new();
    for (sub, ..) in &bases {
        let (flags, out) = flags_of(sub);
        helps.insert(sub, flags);
        takes_out.insert(sub, out);
    }
    let root = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    // The base invocations themselves must pass; the files where they write NaN are noted.
    let mut base_nan: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for (sub, base, positional) in &bases {
        let mut args = vec![sub.to_string()];
        for (name, value) in base {
            args.push(if value.is_empty() {
                format!("--{name}")
            } else {
                format!("--{name}={value}")
            });
        }
        if takes_out[sub] {
            args.push("--out=out".into());
        }
        args.extend(positional.iter().map(|p| p.to_string()));
        let dir = root.path().join(format!("base-{sub}"));
        std::fs::create_dir_all(&dir).unwrap();
        let (code, took, stdout, stderr) = run_case(&args, &dir);
        let written = written_text(&stdout, &dir);
        let expected_ok = !["curves", "overlay", "merge"].contains(sub);
        assert!(
            !expected_ok || code == Some(0),
            "base `magpend {}` failed: {stderr}",
            quoted(&args)
        );
        if let Some(why) = judge(code, took, &stderr, &[], &[]) {
            failures.push(format!("base: {why}\n    magpend {}", quoted(&args)));
        }
        let nan = written
            .into_iter()
            .filter(|(_, text)| has_word(text, &["nan"]))
            .map(|(name, _)| name)
            .collect();
        base_nan.insert(sub, nan);
        let _ = std::fs::remove_dir_all(&dir);
    }
    let mut outcomes: BTreeMap<i32, usize> = BTreeMap::new();
    for case in 0..cases {
        let (sub, base, positional) = &bases[rng.below(bases.len())];
        let flags = &helps[sub];
        let mut chosen: Vec<(String, String)> = base
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        for _ in 0..=rng.below(3) {
            let flag = &flags[rng.below(flags.len())];
            let value = match flag.placeholder {
                Some(_) => hostile(flag, &mut rng),
                None => String::new(),
            };
            chosen.retain(|(k, _)| k != &flag.name);
            chosen.push((flag.name.clone(), value));
        }
        let dir = root.path().join(format!("case-{case}"));
        std::fs::create_dir_all(&dir).unwrap();
        let mut args = vec![sub.to_string()];
        for (name, value) in &chosen {
            let is_switch = flags
                .iter()
                .find(|f| &f.name == name)
                .is_some_and(|f| f.placeholder.is_none());
            if is_switch {
                args.push(format!("--{name}"));
            } else {
                args.push(format!("--{name}={value}"));
            }
        }
        if takes_out[sub] {
            args.push("--out=out".into());
        }
        args.extend(positional.iter().map(|p| p.to_string()));
        let (code, took, stdout, stderr) = run_case(&args, &dir);
        *outcomes.entry(code.unwrap_or(-1)).or_default() += 1;
        let written = written_text(&stdout, &dir);
        if let Some(why) = judge(code, took, &stderr, &written, &base_nan[sub]) {
            failures.push(format!(
                "case {case} ({:.1} s): {why}\n    magpend {}",
                took.as_secs_f64(),
                quoted(&args)
            ));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    eprintln!("fuzz: {cases} cases, seed {seed}, exit codes {outcomes:?}");
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed (seed {seed}):\n{}",
        failures.len(),
        failures.join("\n")
    );
}
