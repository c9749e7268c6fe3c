//! Issue 13, items 4–5: bifurcation curves drawn over a map's figures (`map --overlay`,
//! `magpend overlay`) and the share of the map's P1|P2 boundary they explain.

mod common;

use common::{fails_with, magpend};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// One map with `--lyapunov` shared by the tests that only read it.
fn shared_map() -> &'static Path {
    static MAP: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, path) = MAP.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = small_map(dir.path(), "shared", &["--lyapunov"]);
        (dir, path)
    });
    path
}

/// A quick 16 × 12 CPU map over f 2.6–3.4 Hz × I_m 0.8–2 A (left edge of the period-1 tongue).
fn small_map(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    magpend()
        .args([
            "map",
            "--backend",
            "cpu",
            "--f",
            "2.6:3.4:16",
            "--im",
            "0.8:2:12",
            "--transient",
            "240",
            "--samples",
            "24",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .args(extra)
        .assert()
        .success();
    out
}

/// A curves.json with one period-doubling curve along f = `f` and one fold curve along
/// I_m = 1.4 A.
fn curves_file(dir: &Path, f: f64) -> PathBuf {
    let point = |f: f64, im: f64| json!({"f": f, "im": im, "theta": 0.0, "omega": 0.0});
    let doc = json!({
        "box": {"f": [2.6, 3.4], "im": [0.8, 2.0]},
        "curves": [
            {"id": 0, "kind": "period-doubling", "period": 1,
             "points": [point(f, 0.7), point(f, 1.3), point(f, 2.1)]},
            {"id": 1, "kind": "fold", "period": 2,
             "points": [point(2.5, 1.4), point(3.5, 1.4)]},
        ],
    });
    let path = dir.join(format!("curves-{f}.json"));
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    path
}

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

/// Pixels of `a` and `b` that differ, as (x, y).
fn changed(a: &image::RgbImage, b: &image::RgbImage) -> Vec<(u32, u32)> {
    assert_eq!(a.dimensions(), b.dimensions());
    a.enumerate_pixels()
        .filter(|(x, y, p)| *p != b.get_pixel(*x, *y))
        .map(|(x, y, _)| (x, y))
        .collect()
}

fn meta(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn issue13_overlay_draws_the_curves_over_the_map_figure_and_nothing_else_changes() {
    let dir = tempfile::tempdir().unwrap();
    let map = shared_map();
    let curves = curves_file(dir.path(), 3.0);
    let out = dir.path().join("o");
    magpend()
        .arg("overlay")
        .arg(map)
        .arg(&curves)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicates::str::contains(
            "2 curves over figure.png, lyapunov.png",
        ))
        .stderr(predicates::str::contains("P1|P2"));
    let (before, after) = (rgb(&map.join("figure.png")), rgb(&out.join("figure.png")));
    let diff = changed(&before, &after);
    assert!(diff.len() > 1000, "{} pixels changed", diff.len());
    // The vertical curve at f = 3.0 Hz (the middle of 2.6–3.4) is a white-cored line whose
    // pixels all lie in one narrow column band, the horizontal one in one row band, and the legend.
    let xs: Vec<u32> = diff.iter().map(|p| p.0).collect();
    let (xmin, xmax) = (xs.iter().min().unwrap(), xs.iter().max().unwrap());
    let mid = diff
        .iter()
        .filter(|p| after.get_pixel(p.0, p.1).0 == [255, 255, 255])
        .map(|p| p.0)
        .filter(|&x| x < 800)
        .fold(std::collections::BTreeMap::new(), |mut m, x| {
            *m.entry(x).or_insert(0) += 1;
            m
        });
    let (&col, &count) = mid.iter().max_by_key(|(_, &n)| n).unwrap();
    assert!(
        count > 100,
        "the vertical curve's core has {count} white pixels in column {col}"
    );
    assert!(*xmax < 1100 && *xmin > 50);
    // Between the axis edges at 2.6 and 3.4 Hz, 3.0 Hz is half way.
    let palette = [
        [0, 255, 255],
        [255, 0, 0],
        [255, 0, 255],
        [0, 200, 0],
        [0, 0, 255],
    ];
    let plot_cols: Vec<u32> = (0..870)
        .filter(|&x| palette.contains(&before.get_pixel(x, 400).0))
        .collect();
    let (left, right) = (plot_cols[0], *plot_cols.last().unwrap());
    let expect = (left + right) as f64 / 2.0;
    assert!(
        (col as f64 - expect).abs() <= 3.0,
        "curve at pixel {col}, expected about {expect} (plot {left}..{right})"
    );
    assert!(
        changed(
            &rgb(&map.join("lyapunov.png")),
            &rgb(&out.join("lyapunov.png"))
        )
        .len()
            > 1000
    );
    let m = meta(&out.join("overlay.json"));
    assert_eq!(m["command"], "overlay");
    assert_eq!(m["overlay"]["curves"], 2);
    let a = &m["overlay"]["agreement"]["p1_p2"];
    // The pairs are the map's own P1|P2 pairs (the count is checked against the curves'
    // positions in issue13_agreement_counts_the_boundary_pairs_near_the_curve).
    assert_eq!(
        a["pairs"].as_u64(),
        Some(boundary_pairs(map).0.len() as u64),
        "{a}"
    );
    assert_eq!(m["overlay"]["agreement"]["p1_p2"]["within_cells"], 1.5);
    // The map itself is untouched.
    assert!(meta(&map.join("meta.json")).get("overlay").is_none());
}

#[test]
fn issue13_map_overlay_draws_in_place_and_records_the_agreement() {
    let dir = tempfile::tempdir().unwrap();
    let plain = small_map(dir.path(), "plain", &[]);
    let curves = curves_file(dir.path(), 3.0);
    let drawn = small_map(
        dir.path(),
        "drawn",
        &["--overlay", curves.to_str().unwrap()],
    );
    // The same map: identical labels, figure.png with the curves on top.
    assert_eq!(
        std::fs::read(plain.join("label.npy")).unwrap(),
        std::fs::read(drawn.join("label.npy")).unwrap()
    );
    assert!(
        changed(
            &rgb(&plain.join("figure.png")),
            &rgb(&drawn.join("figure.png"))
        )
        .len()
            > 1000
    );
    let m = meta(&drawn.join("meta.json"));
    let ov = &m["overlay"];
    assert_eq!(ov["curves"], 2);
    assert_eq!(ov["figures"], json!(["figure.png"]));
    let pairs = ov["agreement"]["p1_p2"]["pairs"].as_u64().unwrap();
    assert!(pairs > 0, "the window has a P1|P2 boundary: {ov}");
}

#[test]
fn issue13_agreement_counts_the_boundary_pairs_near_the_curve() {
    // The agreement of a curve on the map's own boundary is higher than that of a curve far away
    // from it: measured on the same map with two curves files.
    let dir = tempfile::tempdir().unwrap();
    let map = shared_map();
    let share = |f: f64| {
        let out = dir.path().join(format!("o{f}"));
        magpend()
            .arg("overlay")
            .arg(map)
            .arg(curves_file(dir.path(), f))
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let m = meta(&out.join("overlay.json"));
        let a = m["overlay"]["agreement"]["p1_p2"].clone();
        (a["near"].as_u64().unwrap(), a["pairs"].as_u64().unwrap())
    };
    let (mut xs, cols) = boundary_pairs(map);
    assert!(!xs.is_empty(), "the window has a P1|P2 boundary");
    // A vertical curve through the pairs' median column explains at least the pairs within 1.5
    // cells of it; one 12 cells away explains none of those.
    xs.sort_by(f64::total_cmp);
    let median = xs[xs.len() / 2];
    let f_at = |x: f64| 2.6 + x * 0.8 / cols as f64;
    let near_median = xs.iter().filter(|&&x| (x - median).abs() <= 1.5).count() as u64;
    let (near, pairs) = share(f_at(median));
    assert_eq!(pairs, xs.len() as u64);
    assert_eq!(near, near_median);
    let far = if median > 12.0 {
        median - 12.0
    } else {
        median + 12.0
    };
    let expect_far = xs.iter().filter(|&&x| (x - far).abs() <= 1.5).count() as u64;
    assert_eq!(share(f_at(far)).0, expect_far);
}

/// The map's P1|P2 boundary pairs, from label.npy directly: for each, the column (in cells) of
/// the midpoint of the pair; and the map's number of columns.
fn boundary_pairs(map: &Path) -> (Vec<f64>, usize) {
    let (labels, shape) = read_labels(&map.join("label.npy"));
    let (rows, cols) = (shape[0], shape[1]);
    let mut xs = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let l = labels[r * cols + c];
            if c + 1 < cols
                && [l, labels[r * cols + c + 1]]
                    .iter()
                    .all(|v| [1, 2].contains(v))
                && l != labels[r * cols + c + 1]
            {
                xs.push(c as f64 + 1.0);
            }
            if r + 1 < rows
                && [l, labels[(r + 1) * cols + c]]
                    .iter()
                    .all(|v| [1, 2].contains(v))
                && l != labels[(r + 1) * cols + c]
            {
                xs.push(c as f64 + 0.5);
            }
        }
    }
    (xs, cols)
}

fn read_labels(path: &Path) -> (Vec<i8>, Vec<usize>) {
    magpend::io::npy::read::<i8>(path).unwrap()
}

#[test]
fn issue13_overlay_refuses_bad_input_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let map = shared_map();
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{"curves": [{"kind": "saddle", "period": 1, "points": []}]}"#,
    )
    .unwrap();
    let out = dir.path().join("o");
    let (m, o) = (map.to_str().unwrap(), out.to_str().unwrap());
    fails_with(
        &["overlay", m, bad.to_str().unwrap(), "--out", o],
        "kind \"saddle\" is not a curve kind",
    );
    assert!(!out.exists(), "a refused overlay leaves no folder");
    std::fs::write(&bad, r#"{"points": []}"#).unwrap();
    fails_with(
        &["overlay", m, bad.to_str().unwrap(), "--out", o],
        "has no \"curves\" list",
    );
    let missing = dir.path().join("none.json");
    fails_with(
        &["overlay", m, missing.to_str().unwrap(), "--out", o],
        "cannot read",
    );
    let curves = curves_file(dir.path(), 3.0);
    let c = curves.to_str().unwrap();
    fails_with(&["overlay", m, c, "--out", m], "is the map directory");
    fails_with(
        &["overlay", dir.path().to_str().unwrap(), c, "--out", o],
        "expected a map directory",
    );
    // map --overlay reads the curves before computing anything.
    let never = dir.path().join("never");
    fails_with(
        &[
            "map",
            "--backend",
            "cpu",
            "--f",
            "1:2:4",
            "--im",
            "0:1:4",
            "--overlay",
            bad.to_str().unwrap(),
            "--out",
            never.to_str().unwrap(),
        ],
        "has no \"curves\" list",
    );
    assert!(!never.exists());
    fails_with(
        &[
            "map",
            "--backend",
            "cpu",
            "--f",
            "1:2:4",
            "--im",
            "0:1:4",
            "--ics",
            "2",
            "--overlay",
            c,
            "--out",
            never.to_str().unwrap(),
        ],
        "--overlay draws over the figures of a whole single-IC map",
    );
}
