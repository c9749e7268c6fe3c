//! The layers of DESIGN.md ("Layout"): a module imports only from its own layer or below. Every
//! `src/**/*.rs` is read, each `crate::X` (and `super::` reaching the crate root) is resolved to a
//! top-level module, and an import of a higher layer fails the test, naming the file and line.

use std::path::{Path, PathBuf};

/// Top-level modules by layer, lowest first (DESIGN.md, "Layout"); `text` (how messages write
/// numbers) sits at the bottom, `trajectory` beside `job` (it integrates a job's instance on the
/// reference path), `main` with the CLI.
const LAYERS: &[(&str, u8)] = &[
    ("integrate", 1),
    ("record", 1),
    ("choice", 1),
    ("text", 1),
    ("model", 2),
    ("classify", 2),
    ("observe", 2),
    ("job", 3),
    ("trajectory", 3),
    ("engine", 4),
    ("io", 4),
    ("orbit", 4),
    ("experiment", 4),
    ("render", 5),
    ("analysis", 5),
    ("products", 6),
    ("verify", 6),
    ("roofline", 6),
    ("explore", 7),
    ("cli", 7),
    ("main", 7),
];

/// Macros exported at the crate root, by the module that defines them.
const MACROS: &[(&str, &str)] = &[("with_torque_law", "model")];

fn layer(module: &str) -> Option<u8> {
    let module = MACROS
        .iter()
        .find(|(m, _)| *m == module)
        .map_or(module, |(_, owner)| owner);
    LAYERS.iter().find(|(m, _)| *m == module).map(|&(_, l)| l)
}

/// The module path of a source file: `src/a/b.rs` and `src/a/b/mod.rs` are `a::b`; `main.rs` is
/// `main`; `lib.rs` is the root (empty).
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    match last.as_str() {
        "mod.rs" | "lib.rs" => {}
        other => parts.push(other.trim_end_matches(".rs").to_string()),
    }
    parts
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a line: without a `//` comment (doc comments name higher modules in links, which
/// are no imports) and without string literals.
fn code(line: &str) -> String {
    let mut out = String::new();
    let mut in_str = false;
    let mut prev = ' ';
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if in_str {
            if c == '"' && prev != '\\' {
                in_str = false;
            }
            prev = if prev == '\\' && c == '\\' { ' ' } else { c };
            continue;
        }
        if c == '/' && chars.peek() == Some(&'/') {
            break;
        }
        if c == '"' {
            in_str = true;
            prev = ' ';
            continue;
        }
        out.push(c);
    }
    out
}

/// The first segment of each path in `crate::{a::b, c}` or `crate::a`: `rest` is what follows
/// `crate::`.
fn first_segments(rest: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let Some(group) = rest.strip_prefix('{') else {
        return vec![ident(rest)];
    };
    let mut depth = 0;
    let mut items = vec![String::new()];
    for c in group.chars() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => break,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(String::new());
                continue;
            }
            _ => {}
        }
        items.last_mut().unwrap().push(c);
    }
    items.iter().map(|i| ident(i)).collect()
}

/// The top-level modules that a line (of a file at `path`, a module `depth` deep) names through
/// `crate::` or through `super::` chains that reach the crate root.
fn imports(line: &str, depth: usize) -> Vec<String> {
    let line = code(line);
    let mut found = Vec::new();
    let bytes = line.as_bytes();
    let boundary =
        |i: usize| i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
    for (i, _) in line.match_indices("crate::") {
        if boundary(i) && !line[..i].ends_with('$') {
            found.extend(first_segments(&line[i + "crate::".len()..]));
        }
    }
    let mut i = 0;
    while let Some(at) = line[i..].find("super::") {
        let start = i + at;
        let mut end = start;
        let mut k = 0;
        while line[end..].starts_with("super::") {
            end += "super::".len();
            k += 1;
        }
        if boundary(start) && k >= depth {
            found.extend(first_segments(&line[end..]));
        }
        i = end;
    }
    found
}

/// Every import of a higher layer in `src`: (file, line number, line, module imported).
fn upward(root: &Path) -> Vec<(String, usize, String, String)> {
    let src = root.join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let mut found = Vec::new();
    for file in files {
        let module = module_path(&src, &file);
        let Some(here) = module.first().and_then(|m| layer(m)) else {
            // lib.rs (the root re-exports every layer) and unknown modules (checked below).
            continue;
        };
        let text = std::fs::read_to_string(&file).unwrap();
        let name = file.strip_prefix(root).unwrap().display().to_string();
        for (n, line) in text.lines().enumerate() {
            for target in imports(line, module.len()) {
                if let Some(there) = layer(&target) {
                    if there > here && target != module[0] {
                        found.push((name.clone(), n + 1, line.trim().to_string(), target));
                    }
                }
            }
        }
    }
    found
}

#[test]
fn no_module_imports_from_a_higher_layer() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let found = upward(root);
    let unexpected: Vec<String> = found
        .iter()
        .map(|(file, n, line, target)| {
            format!("{file}:{n}: imports {target} (layer above): {line}")
        })
        .collect();
    assert!(
        unexpected.is_empty(),
        "imports from a higher layer (DESIGN.md, Layout):\n{}",
        unexpected.join("\n")
    );
}

#[test]
fn every_top_level_module_has_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if name == "lib" || path.extension().is_some_and(|e| e != "rs") {
            continue;
        }
        if layer(&name).is_none() {
            missing.push(name);
        }
    }
    assert!(
        missing.is_empty(),
        "top-level modules without a layer in this test and DESIGN.md: {missing:?}"
    );
}

#[test]
fn imports_are_read_through_groups_and_super_chains() {
    assert_eq!(
        imports("use crate::{engine::Engine, job::{Plan, Job}};", 1),
        ["engine", "job"]
    );
    assert_eq!(
        imports("    let x = crate::products::map::load_map(d);", 2),
        ["products"]
    );
    assert_eq!(imports("use super::super::cli::parse;", 2), ["cli"]);
    assert!(
        imports("use super::super::x;", 3).is_empty(),
        "stays inside"
    );
    assert!(
        imports("/// see [`crate::products`]", 1).is_empty(),
        "a doc link"
    );
    assert!(
        imports(r#"let s = "crate::cli";"#, 1).is_empty(),
        "a string"
    );
    assert!(
        imports("$crate::model::x", 1).is_empty(),
        "a macro's own path"
    );
}
