//! The documentation against the code it describes:
//!
//! - the command reference (`docs/guide/reference/commands.md`) is `magpend <cmd> --help` for every
//!   subcommand, as the binary prints it; regenerate it after changing a command with
//!   `MAGPEND_WRITE_REFERENCE=1 cargo test --release --test docs command_reference`;
//! - every relative link and image in `README.md` and `docs/**/*.md` names a file that exists, and
//!   every `#anchor` a heading of its page;
//! - the README's commands run, in the order the README gives them: every line of a ```` ```sh ````
//!   block that starts with `magpend ` is run by `sh` in one scratch folder with the built binary first
//!   on `PATH`, and must exit 0 (other lines, such as `cargo install --path .`, are set-up steps and
//!   are not run); the tutorial's commands the same way, in an ignored test (minutes, not seconds).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The generated command reference, relative to the crate root.
const REFERENCE: &str = "docs/guide/reference/commands.md";

/// Set to 1 to rewrite the command reference from the binary instead of comparing.
const WRITE_REFERENCE: &str = "MAGPEND_WRITE_REFERENCE";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_magpend"))
}

/// `magpend ARGS --help` as printed (stdout), failing the test on a non-zero exit.
fn help(args: &[&str]) -> String {
    let out = Command::new(bin())
        .args(args)
        .arg("--help")
        .env_remove("COLUMNS")
        .output()
        .expect("run magpend --help");
    assert!(out.status.success(), "magpend {args:?} --help failed");
    String::from_utf8(out.stdout).expect("help is UTF-8")
}

/// The subcommands listed under `Commands:` in `magpend --help`, in that order (without `help`).
fn subcommands(top: &str) -> Vec<String> {
    let mut names = vec![];
    let mut inside = false;
    for line in top.lines() {
        if line.starts_with("Commands:") {
            inside = true;
            continue;
        }
        if inside {
            if !line.starts_with("  ") {
                break;
            }
            // A command line is indented by two spaces; its description's continuation by more.
            if line.as_bytes().get(2).is_some_and(|b| *b != b' ') {
                let name = line.split_whitespace().next().unwrap_or_default();
                if name != "help" {
                    names.push(name.to_string());
                }
            }
        }
    }
    names
}

/// The command reference page, made from the binary's help texts.
fn reference() -> String {
    let top = help(&[]);
    let commands = subcommands(&top);
    assert!(
        commands.len() >= 10,
        "expected the subcommands under 'Commands:' in magpend --help, found {commands:?}"
    );
    let mut page = String::from(
        "# Command reference\n\n\
         Every subcommand's `--help`, as `magpend` prints it. This page is generated from the binary\n\
         (`tests/docs.rs` fails when it no longer matches); after changing a command, regenerate it with\n\n\
         ```sh\n\
         MAGPEND_WRITE_REFERENCE=1 cargo test --release --test docs command_reference\n\
         ```\n\n\
         Units everywhere: seconds, hertz, radians, rad/s, amperes, N·m. The files each command writes are\n\
         described in [outputs](outputs.md).\n\n",
    );
    for c in &commands {
        page.push_str(&format!("- [`magpend {c}`](#magpend-{c})\n"));
    }
    page.push_str("\n## `magpend`\n\n```text\n");
    page.push_str(top.trim_end());
    page.push_str("\n```\n");
    for c in &commands {
        page.push_str(&format!("\n## `magpend {c}`\n\n```text\n"));
        page.push_str(help(&[c]).trim_end());
        page.push_str("\n```\n");
    }
    page
}

#[test]
fn command_reference_matches_the_binarys_help() {
    let want = reference();
    let path = root().join(REFERENCE);
    if std::env::var(WRITE_REFERENCE).as_deref() == Ok("1") {
        std::fs::write(&path, &want).expect("write the command reference");
        eprintln!("wrote {}", path.display());
        return;
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    if have != want {
        let line = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| have.lines().count().min(want.lines().count()));
        panic!(
            "{REFERENCE} no longer matches `magpend <cmd> --help` (first difference at line {}:\n  page:   {:?}\n  binary: {:?});\nregenerate it with `{WRITE_REFERENCE}=1 cargo test --release --test docs command_reference`",
            line + 1,
            have.lines().nth(line).unwrap_or("<end of page>"),
            want.lines().nth(line).unwrap_or("<end of help>"),
        );
    }
}

/// The markdown files checked for links: README.md and every `.md` under docs/.
fn markdown_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "md") {
                out.push(p);
            }
        }
    }
    let mut files = vec![root().join("README.md")];
    walk(&root().join("docs"), &mut files);
    files
}

/// The text outside fenced code blocks, line by line (code blocks hold commands, not links).
fn prose(text: &str) -> Vec<&str> {
    let mut fenced = false;
    text.lines()
        .filter(|l| {
            if l.trim_start().starts_with("```") {
                fenced = !fenced;
                return false;
            }
            !fenced
        })
        .collect()
}

/// A line without its inline code spans (`` `...` ``).
fn without_code(line: &str) -> String {
    line.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 0)
        .map(|(_, s)| s)
        .collect::<Vec<_>>()
        .join("")
}

/// The link targets of a page: what follows `](` up to the closing parenthesis.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = vec![];
    for line in prose(text) {
        let line = without_code(line);
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            rest = &rest[i + 2..];
            if let Some(j) = rest.find(')') {
                out.push(rest[..j].trim().to_string());
                rest = &rest[j + 1..];
            }
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, spaces to hyphens, punctuation dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a page's headings (a repeated heading gets `-1`, `-2`, ... as on GitHub).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in prose(text) {
        let t = line.trim_start_matches('#');
        if t.len() < line.len() && t.starts_with(' ') {
            let base = slug(t);
            let mut a = base.clone();
            let mut k = 0;
            while out.contains(&a) {
                k += 1;
                a = format!("{base}-{k}");
            }
            out.insert(a);
        }
    }
    out
}

#[test]
fn every_relative_link_in_the_docs_resolves() {
    let mut broken = vec![];
    let mut checked = 0;
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let dest = if path.is_empty() {
                file.clone()
            } else {
                file.parent().unwrap().join(path)
            };
            let shown = file.strip_prefix(root()).unwrap_or(&file).display();
            if !dest.exists() {
                broken.push(format!("{shown}: {target} (no such file)"));
                continue;
            }
            if let Some(a) = anchor {
                if dest.extension().is_some_and(|e| e == "md") {
                    let there = std::fs::read_to_string(&dest).unwrap();
                    if !anchors(&there).contains(a) {
                        broken.push(format!("{shown}: {target} (no heading with that anchor)"));
                    }
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} links found: is the link parser broken?"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

/// The commands of a page's ```` ```sh ```` blocks that start with `magpend `, in order, with
/// backslash-continued lines joined.
fn sh_commands(text: &str) -> Vec<String> {
    let mut out = vec![];
    let mut in_sh = false;
    let mut pending = String::new();
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("```") {
            in_sh = !in_sh && t == "```sh";
            pending.clear();
            continue;
        }
        if !in_sh {
            continue;
        }
        if let Some(head) = t.strip_suffix('\\') {
            pending.push_str(head.trim_end());
            pending.push(' ');
            continue;
        }
        pending.push_str(t);
        let cmd = std::mem::take(&mut pending);
        if cmd.starts_with("magpend ") || cmd == "magpend" {
            out.push(cmd);
        }
    }
    out
}

/// Runs every `magpend` command of `page`'s sh blocks in order in one scratch folder; fails on the
/// first non-zero exit or a command that outlasts `limit`.
fn run_page_commands(page: &str, limit: Duration) {
    let text = std::fs::read_to_string(root().join(page)).unwrap();
    let commands = sh_commands(&text);
    assert!(!commands.is_empty(), "no magpend command found in {page}");
    let scratch = tempfile::tempdir().unwrap();
    let bin_dir = bin().parent().unwrap().to_path_buf();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for cmd in &commands {
        let start = Instant::now();
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(cmd)
            .current_dir(scratch.path())
            .env("PATH", &path)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if start.elapsed() > limit {
                child.kill().ok();
                child.wait().ok();
                panic!("{page}: `{cmd}` ran past {limit:?}");
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let mut err = String::new();
        use std::io::Read;
        child.stderr.take().unwrap().read_to_string(&mut err).ok();
        let tail: Vec<&str> = err.lines().rev().take(5).collect();
        assert!(
            status.success(),
            "{page}: `{cmd}` failed ({status}):\n{}",
            tail.into_iter().rev().collect::<Vec<_>>().join("\n")
        );
        eprintln!("{page}: {:6.1} s  {cmd}", start.elapsed().as_secs_f64());
    }
}

#[test]
fn the_readmes_commands_run_in_order() {
    run_page_commands("README.md", Duration::from_secs(900));
}

/// The tutorial's commands (a few minutes on 2 cores):
/// `cargo test --release --test docs -- --ignored tutorial`.
#[test]
#[ignore]
fn the_tutorials_commands_run_in_order() {
    run_page_commands("docs/guide/tutorial.md", Duration::from_secs(1800));
}

#[test]
fn the_parsers_find_what_the_pages_hold() {
    let page = "text [a](x.md) `[not](y.md)` ![img](../i.png)\n```sh\nmagpend map \\\n  --out d\ncargo build\n```\n```text\nmagpend explore\n```\n# A `code` heading, twice\n# A code heading, twice\n";
    assert_eq!(link_targets(page), ["x.md", "../i.png"]);
    assert_eq!(sh_commands(page), ["magpend map --out d"]);
    let a = anchors(page);
    assert!(a.contains("a-code-heading-twice") && a.contains("a-code-heading-twice-1"));
    assert_eq!(
        subcommands(
            "x\n\nCommands:\n  map    The map\n         more\n  help   Print\n\nOptions:\n  -h\n"
        ),
        ["map"]
    );
}
