//! Issue 13: a traced period-doubling curve explains a map's P1|P2 boundary (`continue` →
//! `curves --from` → `map --overlay`).
//!
//! The window is the right edge of the period-1 tongue of Fig 16a (charges, sine), f 3.6–3.75 Hz ×
//! I_m 1–2 A, where period 1 loses stability to period 2 by a supercritical period doubling. The
//! map uses the default adaptive transient with N = 400 steps per period (`--dt-max 1e-3`, the
//! curves' N too). Measured (2026-12-16, this machine): 79.5% of the 39 P1|P2 boundary pairs of
//! the 32 × 32 map lie within 1.5 cells of the curve, 81.0% of 63 on a 48 × 48 map, 92% of the 50
//! pairs of this window cut from a 128 × 128 map of f 2–4 Hz × I_m 0–2 A. The pairs the curve
//! misses are single period-2 cells inside the period-1 region (a coexisting period-2 attractor
//! that the map's initial condition reached), which no curve of the period-1 orbit can explain.
//! The issue's 90% is therefore not reached on grids this fine. Asserted, instead of a share tuned
//! to the measured one: every P1|P2 pair the curve does not explain touches an isolated period-2
//! cell (one whose neighbours in the grid are all period 1), counted from the map's label.npy
//! (measured 2026-12-18: 31 of the 39 pairs near the curve, the other 8 all touch isolated
//! period-2 cells), and a curve moved 4 cells away explains almost none of the boundary, so that
//! it fails the same check.

mod common;

use common::magpend;
use serde_json::Value;
use std::path::Path;

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn issue13_fig16a_right_edge_p1_p2_boundary_lies_on_the_traced_period_doubling_curve() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The period-1 orbit at 3.62 Hz, 1.5 A, continued in f to its period doubling.
    magpend()
        .args([
            "continue",
            "--axis",
            "f:3.55:3.8",
            "--im",
            "1.5",
            "--from",
            "0.1,0",
            "--start",
            "3.62",
            "--transient",
            "1500",
            "--dt-max",
            "1e-3",
            "--out",
        ])
        .arg(d.join("cont"))
        .assert()
        .success();
    // Its curve in the window.
    magpend()
        .args(["curves", "--from"])
        .arg(d.join("cont/bifurcations.json"))
        .args(["--kind", "pd", "--box", "3.6:3.75:1:2", "--quiet", "--out"])
        .arg(d.join("curves"))
        .assert()
        .success();
    let curves = json(&d.join("curves/curves.json"));
    let list = curves["curves"].as_array().unwrap();
    assert_eq!(list.len(), 1, "{curves}");
    assert_eq!(list[0]["kind"], "period-doubling");
    assert_eq!(list[0]["period"], 1);
    // The map, with the curve drawn over it.
    magpend()
        .args([
            "map",
            "--backend",
            "cpu",
            "--f",
            "3.6:3.75:32",
            "--im",
            "1:2:32",
            "--dt-max",
            "1e-3",
            "--quiet",
            "--overlay",
        ])
        .arg(d.join("curves/curves.json"))
        .arg("--out")
        .arg(d.join("map"))
        .assert()
        .success();
    let meta = json(&d.join("map/meta.json"));
    let a = &meta["overlay"]["agreement"]["p1_p2"];
    let (pairs, near) = (a["pairs"].as_u64().unwrap(), a["near"].as_u64().unwrap());
    eprintln!("P1|P2 boundary pairs: {pairs}, within 1.5 cells of the curve: {near}");
    assert!(pairs >= 30, "the window has a P1|P2 boundary: {a}");
    let (counted, isolated) = boundary_pairs(&d.join("map/label.npy"));
    assert_eq!(counted, pairs, "pairs counted from label.npy");
    eprintln!("of which touch an isolated period-2 cell: {isolated}");
    assert!(
        near + isolated >= pairs,
        "{near} of {pairs} pairs near the curve, {isolated} touch an isolated period-2 cell: \
         the curve misses {} pairs of the tongue's edge",
        pairs - near - isolated
    );
    // The same curve moved 4 cells (4 × 0.15/32 Hz) to lower f explains almost none of it.
    let mut moved = curves.clone();
    for p in moved["curves"][0]["points"].as_array_mut().unwrap() {
        p["f"] = (p["f"].as_f64().unwrap() - 4.0 * 0.15 / 32.0).into();
    }
    let moved_file = d.join("moved.json");
    std::fs::write(&moved_file, moved.to_string()).unwrap();
    magpend()
        .arg("overlay")
        .arg(d.join("map"))
        .arg(&moved_file)
        .arg("--out")
        .arg(d.join("moved"))
        .assert()
        .success();
    let m = json(&d.join("moved/overlay.json"));
    let off = m["overlay"]["agreement"]["p1_p2"]["near"].as_u64().unwrap();
    assert!(
        (off as f64) < 0.3 * pairs as f64,
        "a curve 4 cells away still explains {off} of {pairs} pairs"
    );
    assert!(
        off + isolated < pairs,
        "the check above passes a curve 4 cells away: {off} near, {isolated} isolated of {pairs}"
    );
}

/// The P1|P2 pairs of neighbouring cells in the map (label.npy), and how many of them touch an
/// isolated period-2 cell: one whose neighbours (4-connected, inside the grid) are all period 1.
fn boundary_pairs(labels: &Path) -> (u64, u64) {
    let (l, shape) = magpend::io::npy::read::<i8>(labels).unwrap();
    let (rows, cols) = (shape[0], shape[1]);
    let at = |r: usize, c: usize| l[r * cols + c];
    let neighbours = |r: usize, c: usize| {
        let mut v = Vec::new();
        if r > 0 {
            v.push((r - 1, c));
        }
        if r + 1 < rows {
            v.push((r + 1, c));
        }
        if c > 0 {
            v.push((r, c - 1));
        }
        if c + 1 < cols {
            v.push((r, c + 1));
        }
        v
    };
    let isolated =
        |r: usize, c: usize| at(r, c) == 2 && neighbours(r, c).iter().all(|&(i, j)| at(i, j) == 1);
    let (mut pairs, mut touching) = (0, 0);
    for r in 0..rows {
        for c in 0..cols {
            for (i, j) in [(r, c + 1), (r + 1, c)] {
                if i < rows && j < cols {
                    let (a, b) = (at(r, c), at(i, j));
                    if a != b && [a, b].iter().all(|x| [1, 2].contains(x)) {
                        pairs += 1;
                        touching += u64::from(isolated(r, c) || isolated(i, j));
                    }
                }
            }
        }
    }
    (pairs, touching)
}
