//! Attractor identity (phase and order invariance, linear memory) and the Fig 20b basins.

mod common;

use magpend::classify::attractor::{cluster, AttractorKind, Clustering, Cycles, IdentityTolerance};
use magpend::engine::cpu::{CpuEngine, Precision};
use magpend::engine::Counter;
use magpend::job::{AxisSpec, Plan, Record};
use magpend::model::{CurrentKind, Params, TorqueModel};
use magpend::products::basins::{compute, BasinGrid};
use std::time::Instant;

/// A small deterministic generator (xorshift64*), uniform in [−1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (v >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Synthetic cycles: two symmetric 1-cycles, a 2-cycle, and a 3-cycle whose two lowest-θ points
/// have θ 2e-5 apart (so the canonical point flips between them under noise).
fn cycles() -> Vec<Vec<[f64; 2]>> {
    vec![
        vec![[-0.196, 2.34]],
        vec![[0.196, -2.34]],
        vec![[-0.3, 1.0], [0.3, -1.0]],
        vec![[0.10, 0.5], [0.10002, -0.7], [0.4, 0.1]],
    ]
}

/// A record of cycle `c`, sampled at phase `phase`, with noise of size `noise` on every point.
fn record(cs: &[Vec<[f64; 2]>], c: usize, phase: usize, noise: f64, rng: &mut Rng) -> Record {
    let cyc = &cs[c];
    let p = cyc.len();
    let pts: Vec<[f64; 2]> = (0..p)
        .map(|k| {
            let q = cyc[(k + phase) % p];
            [q[0] + noise * rng.next(), q[1] + 10.0 * noise * rng.next()]
        })
        .collect();
    let canonical = *pts.iter().min_by(|a, b| a[0].total_cmp(&b[0])).unwrap();
    let mean = cyc.iter().map(|q| q[0]).sum::<f64>() / p as f64;
    Record {
        label: p as i8,
        mean_theta: mean,
        amplitude: 0.1,
        lyapunov: f64::NAN,
        periods: 100,
        // The final state is a stroboscopic point of the cycle at the sampled phase.
        final_state: pts[p - 1],
        poincare: canonical,
    }
}

/// The synthetic cycle of a record: the true cycle closest to its final state, from that phase.
fn synthetic_cycle(cs: &[Vec<[f64; 2]>], r: &Record) -> Vec<[f64; 2]> {
    let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() + 0.1 * (a[1] - b[1]).abs();
    let (c, k) = cs
        .iter()
        .enumerate()
        .flat_map(|(c, cyc)| (0..cyc.len()).map(move |k| (c, k)))
        .min_by(|&(c1, k1), &(c2, k2)| {
            d(cs[c1][k1], r.final_state).total_cmp(&d(cs[c2][k2], r.final_state))
        })
        .unwrap();
    let p = cs[c].len();
    (0..p).map(|j| cs[c][(k + j) % p]).collect()
}

fn chaotic(mean: f64) -> Record {
    Record {
        label: 0,
        mean_theta: mean,
        amplitude: 0.3,
        lyapunov: f64::NAN,
        periods: 3000,
        final_state: [0.0; 2],
        poincare: [0.0; 2],
    }
}

fn synthetic(n: usize, seed: u64) -> Vec<Record> {
    let cs = cycles();
    let mut rng = Rng(seed);
    (0..n)
        .map(|i| match i % 7 {
            5 => chaotic(if i % 2 == 0 { 0.2 } else { -0.01 }),
            6 if i % 3 == 0 => Record {
                label: -1,
                mean_theta: f64::NAN,
                amplitude: f64::NAN,
                lyapunov: f64::NAN,
                periods: 5,
                final_state: [f64::NAN; 2],
                poincare: [f64::NAN; 2],
            },
            k => {
                let c = k % cs.len();
                record(&cs, c, i / 7 % cs[c].len(), 5e-4, &mut rng)
            }
        })
        .collect()
}

fn run(records: &[Record]) -> Clustering {
    let cs = cycles();
    cluster(records, &IdentityTolerance::default(), Cycles::All, &|i| {
        synthetic_cycle(&cs, &records[i])
    })
}

#[test]
fn identity_is_invariant_to_cycle_phase() {
    let cs = cycles();
    let mut rng = Rng(7);
    // Every phase of every cycle, many times, with noise that flips the 3-cycle's canonical point.
    let records: Vec<Record> = (0..400)
        .map(|i| record(&cs, i % 4, i / 4 % 3, 5e-4, &mut rng))
        .collect();
    let flips = records
        .iter()
        .filter(|r| r.label == 3)
        .map(|r| (r.poincare[1] > 0.0) as u8)
        .collect::<std::collections::BTreeSet<_>>();
    assert_eq!(
        flips.len(),
        2,
        "the test must exercise both canonical points of the 3-cycle"
    );
    let c = run(&records);
    let kinds: Vec<AttractorKind> = c.attractors.iter().map(|a| a.kind).collect();
    assert_eq!(
        kinds,
        [1, 1, 2, 3].map(|period| AttractorKind::Periodic { period }),
        "{:?}",
        c.attractors
    );
    for i in 0..records.len() {
        assert_eq!(c.index[i] as usize, i % 4, "record {i}");
    }
    assert_eq!(c.attractors[3].cycle.len(), 3);
    assert!(
        (c.attractors[3].cycle[0][0] - 0.10).abs() < 1e-12,
        "cycle starts at its smallest-θ point"
    );
}

#[test]
fn identity_is_invariant_to_instance_order() {
    let records = synthetic(20_000, 11);
    let a = run(&records);
    // A deterministic shuffle.
    let mut perm: Vec<usize> = (0..records.len()).collect();
    let mut rng = Rng(99);
    for i in (1..perm.len()).rev() {
        let j = ((rng.next() + 1.0) * 0.5 * (i + 1) as f64) as usize % (i + 1);
        perm.swap(i, j);
    }
    let shuffled: Vec<Record> = perm.iter().map(|&i| records[i]).collect();
    let b = run(&shuffled);
    assert_eq!(a.attractors.len(), b.attractors.len());
    for (x, y) in a.attractors.iter().zip(&b.attractors) {
        assert_eq!((x.kind, x.count), (y.kind, y.count));
        assert!(
            (x.mean_theta - y.mean_theta).abs() < 1e-9
                || (x.mean_theta.is_nan() && y.mean_theta.is_nan())
        );
    }
    for (k, &i) in perm.iter().enumerate() {
        assert_eq!(
            b.index[k], a.index[i],
            "record {i} changed attractor when shuffled"
        );
    }
}

#[test]
fn clustering_a_million_records_is_linear_in_memory() {
    let records = synthetic(1_000_000, 3);
    let started = Instant::now();
    let c = run(&records);
    let secs = started.elapsed().as_secs_f64();
    // 4 periodic attractors, chaotic both-sided and right, diverged.
    assert_eq!(
        c.attractors.len(),
        7,
        "{:?}",
        c.attractors
            .iter()
            .map(|a| a.kind.name())
            .collect::<Vec<_>>()
    );
    assert_eq!(c.index.len(), records.len());
    assert_eq!(
        c.attractors.iter().map(|a| a.count).sum::<usize>(),
        records.len()
    );
    // Memory: the hash holds a few bins per attractor point, not one entry per record.
    assert!(c.bins <= 4 * 7, "{} bins for 4 periodic attractors", c.bins);
    assert!(secs < 10.0, "clustering 1e6 records took {secs:.1} s");
    eprintln!("clustered 1e6 records in {secs:.2} s, {} bins", c.bins);
}

/// Fig 20b: charges, square current, f = 3.2 Hz, I_m = 0.17 A.
fn fig20b(n: usize, precision: Precision) -> magpend::products::basins::BasinResult {
    let grid = BasinGrid {
        theta: AxisSpec {
            min: -0.5,
            max: 0.5,
            n,
        },
        omega: AxisSpec {
            min: -1.0,
            max: 1.0,
            n,
        },
        f: 3.2,
        im: 0.17,
        probes: vec![[-0.3, 0.5], [0.3, -0.5]],
    };
    let job = grid.job(
        Params::paper(),
        TorqueModel::Charges,
        CurrentKind::Square,
        0.5,
    );
    let engine = CpuEngine::new(precision, None).unwrap();
    compute(
        &engine,
        &job,
        &Plan::default(),
        grid,
        IdentityTolerance::default(),
        &Counter::default(),
    )
    .unwrap()
}

#[test]
fn fig20b_has_two_one_sided_basins() {
    let started = Instant::now();
    let res = fig20b(12, Precision::F64);
    assert_eq!(
        res.clustering.attractors.len(),
        2,
        "{:?}",
        res.clustering.attractors
    );
    // The probes start exactly at (-0.3, 0.5) and (0.3, -0.5) (cell edges of any grid over this box).
    let (a, b) = (res.probe_attractor[0], res.probe_attractor[1]);
    assert_ne!(
        a, b,
        "(-0.3, 0.5) and (0.3, -0.5) must fall in different basins"
    );
    let (ma, mb) = (
        res.clustering.attractors[a].mean_theta,
        res.clustering.attractors[b].mean_theta,
    );
    assert!(
        ma < -0.1 && mb > 0.1,
        "one-sided means expected, got {ma} and {mb}"
    );
    assert!(
        (ma + mb).abs() < 1e-3,
        "means {ma} and {mb} are not opposite within 1e-3 rad"
    );
    assert!(res.share(a) > 0.2 && res.share(b) > 0.2);
    let (pa, pb) = (
        res.probe_records[0].mean_theta,
        res.probe_records[1].mean_theta,
    );
    assert!(
        (pa + pb).abs() < 1e-3 && pa < -0.1,
        "probe means {pa} and {pb}"
    );
    assert_eq!(res.records.len(), 144);
    assert_eq!(
        res.clustering
            .attractors
            .iter()
            .map(|a| a.count)
            .sum::<usize>(),
        144
    );
    eprintln!(
        "fig 20b 12x12 in {:.1} s: {:?}",
        started.elapsed().as_secs_f64(),
        res.clustering
            .attractors
            .iter()
            .enumerate()
            .map(|(k, x)| (x.kind.name(), x.mean_theta, res.share(k)))
            .collect::<Vec<_>>()
    );
}

#[test]
fn basins_command_writes_outputs_and_rejects_bad_axes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    common::magpend()
        .args([
            "basins",
            "--current",
            "square",
            "--f",
            "3.2",
            "--im",
            "0.17",
            "--theta=-0.5:0.5:3",
            "--omega=-1:1:2",
            "--probe=0.3,-0.5",
        ])
        .args(["--transient", "30", "--samples", "20", "--quiet", "--out"])
        .arg(&out)
        .assert()
        .success();
    for f in [
        "basins.png",
        "basins_figure.png",
        "attractor.npy",
        "label.npy",
        "attractors.json",
        "meta.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let npy = std::fs::read(out.join("attractor.npy")).unwrap();
    let header = String::from_utf8_lossy(&npy[10..80]);
    assert!(
        header.contains("'<i4'") && header.contains("(2, 3)"),
        "{header}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("attractors.json")).unwrap()).unwrap();
    // Each attractor's share and cell count are those of its index in attractor.npy.
    let index: Vec<i32> = npy[10 + u16::from_le_bytes([npy[8], npy[9]]) as usize..]
        .chunks(4)
        .map(|c| i32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(index.len(), 6);
    let list = json["attractors"].as_array().unwrap();
    assert!(!list.is_empty());
    for a in list {
        let k = a["index"].as_i64().unwrap() as i32;
        let cells = index.iter().filter(|&&i| i == k).count();
        assert_eq!(a["cells"].as_u64().unwrap() as usize, cells, "{a}");
        assert_eq!(a["share"].as_f64().unwrap(), cells as f64 / 6.0, "{a}");
    }
    assert!(
        index.iter().all(|&i| (i as usize) < list.len()),
        "{index:?}"
    );
    assert_eq!(json["probes"][0]["ic"], serde_json::json!([0.3, -0.5]));
    let img = image::open(out.join("basins.png")).unwrap();
    assert_eq!((img.width(), img.height()), (3, 2));
    let m = &json["metrics"];
    // A 3 × 2 grid holds no whole box of the default 5 × 5 cells: no boxes, and S_b = S_bb = 0
    // (not NaN from 0/0).
    assert_eq!(m["box_side"], 5, "{m}");
    assert_eq!(m["boxes"], 0, "{m}");
    assert_eq!(m["basin_entropy"].as_f64(), Some(0.0), "{m}");
    assert_eq!(m["boundary_basin_entropy"].as_f64(), Some(0.0), "{m}");
    assert_eq!(
        m["uncertainty"]["epsilon_cells"].as_array().unwrap().len(),
        5
    );

    let only = dir.path().join("m");
    common::magpend()
        .args([
            "basins",
            "--current",
            "square",
            "--f",
            "3.2",
            "--im",
            "0.17",
        ])
        .args([
            "--theta=-0.5:0.5:4",
            "--omega=-1:1:4",
            "--alpha-samples",
            "3",
            "--box",
            "2",
        ])
        .args([
            "--transient",
            "30",
            "--samples",
            "20",
            "--metrics-only",
            "--out",
        ])
        .arg(&only)
        .assert()
        .success()
        .stdout(predicates::str::contains("boundary basin entropy S_bb"));
    assert!(!only.join("basins.png").exists() && only.join("attractors.json").is_file());

    let bad = common::magpend()
        .args(["basins", "--theta", "1:0:4"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("MIN = 1 is not below MAX = 0"), "{err}");
}

#[test]
fn multistability_counts_coexisting_attractors_per_cell() {
    use magpend::products::multistability::{self, default_ics, DEFAULT_BOX};
    let engine = CpuEngine::new(Precision::F64, None).unwrap();
    let tol = IdentityTolerance::default();
    let plan = Plan::default();
    // One cell at Fig 20b (square, 3.2 Hz, 0.17 A): the two one-sided orbits coexist.
    let one = |lo: f64, hi: f64| AxisSpec {
        min: lo,
        max: hi,
        n: 1,
    };
    let square = magpend::products::map::MapSpec::builder()
        .params(Params::paper())
        .model(TorqueModel::Charges)
        .current(CurrentKind::Square)
        .duty(0.5)
        .f_axis(one(3.1, 3.3))
        .im_axis(one(0.16, 0.18))
        .ic([-0.3, 0.5])
        .build()
        .expect("a map")
        .job();
    let ics = [[-0.3, 0.5], [0.3, -0.5], [0.1, 0.0], [-0.1, 0.0]];
    let res =
        multistability::compute(&engine, &square, &plan, &ics, tol, &Counter::default()).unwrap();
    assert_eq!(res.n_attractors, vec![2]);
    let (first, own) = (res.first_records()[0], res.records[0]);
    assert_eq!(
        (first.label, first.final_state, first.mean_theta),
        (own.label, own.final_state, own.mean_theta),
        "the label map keeps the first IC"
    );
    let dir = tempfile::tempdir().unwrap();
    multistability::write_outputs(
        dir.path(),
        &square,
        &res,
        &tol,
        one(3.1, 3.3),
        one(0.16, 0.18),
    )
    .unwrap();
    for f in [
        "n_attractors.npy",
        "multistability.png",
        "multistability_figure.png",
        "multistability.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    // Two cells of the sine current at 3.2 Hz, 0.04 and 0.06 A: monostable (see tests/sweep.rs).
    let sine = magpend::products::map::MapSpec::builder()
        .params(Params::paper())
        .model(TorqueModel::Charges)
        .current(CurrentKind::Sine)
        .duty(0.5)
        .f_axis(one(3.1, 3.3))
        .im_axis(AxisSpec {
            min: 0.03,
            max: 0.07,
            n: 2,
        })
        .ic([0.1, 0.0])
        .build()
        .expect("a map")
        .job();
    let ics = default_ics([0.1, 0.0], 4, &DEFAULT_BOX);
    assert_eq!(ics[0], [0.1, 0.0]);
    assert_eq!(ics[1], [0.0, -1.0 + 2.0 / 3.0]);
    let res =
        multistability::compute(&engine, &sine, &plan, &ics, tol, &Counter::default()).unwrap();
    assert_eq!(res.n_attractors, vec![1, 1]);
    assert_eq!(res.first_records().len(), 2);
}

/// The CPU f32 engine is the GPU shaders' twin: on the 6 × 6 Fig 20b grid it finds the same two
/// attractors with the same means (to 1e-3 rad) and sends the cells to the same basins. Measured
/// (this machine, 2026-12-18, twice): 36 of 36 cells in the same basin in f32 and f64. Asserted:
/// at least [`MIN_SAME_BASIN`] = 32, leaving room for 4 cells on the basin boundary, where f32
/// round-off may tip the transient; an f32 engine that sent every cell to one basin scores 18
/// (the basins split the grid in half) and is checked to fail.
#[test]
fn fig20b_basins_agree_in_f32() {
    let (a, b) = (fig20b(6, Precision::F64), fig20b(6, Precision::F32));
    assert_eq!(
        b.clustering.attractors.len(),
        2,
        "{:?}",
        b.clustering.attractors
    );
    for (x, y) in a.clustering.attractors.iter().zip(&b.clustering.attractors) {
        assert_eq!(x.kind, y.kind);
        assert!(
            (x.mean_theta - y.mean_theta).abs() < 1e-3,
            "{} vs {}",
            x.mean_theta,
            y.mean_theta
        );
    }
    assert_ne!(b.probe_attractor[0], b.probe_attractor[1]);
    let same = a
        .clustering
        .index
        .iter()
        .zip(&b.clustering.index)
        .filter(|(x, y)| x == y)
        .count();
    eprintln!("f32 and f64 agree on {same} of 36 cells");
    assert!(
        same >= MIN_SAME_BASIN,
        "f32 and f64 agree on {same} of 36 cells"
    );
    // The wrong answer this catches: every cell in the basin of the first attractor.
    let one_basin = a.clustering.index.iter().filter(|&&x| x == 0).count();
    assert!(
        one_basin < MIN_SAME_BASIN,
        "an f32 engine with one basin would agree on {one_basin} cells"
    );
}

/// Cells of the 6 × 6 Fig 20b grid that must be in the same basin in f32 and f64.
const MIN_SAME_BASIN: usize = 32;

#[test]
fn metrics_a_grid_cannot_give_are_reported_as_not_computed_never_as_numbers() {
    // A 4×4 picture holds no 5×5 box and, with one attractor, no boundary: S_b and α do not exist.
    let dir = tempfile::tempdir().unwrap();
    let out = common::magpend()
        .args([
            "basins",
            "--backend",
            "cpu",
            "--quiet",
            "--f",
            "3.2",
            "--im",
            "1e-3",
        ])
        .args(["--theta=-0.5:0.5:4", "--omega=-1:1:4", "--transient", "10"])
        .args(["--samples", "16", "--out"])
        .arg(dir.path().join("b"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("basin entropy: not computed"), "{text}");
    assert!(
        text.contains("uncertainty exponent: not computed"),
        "{text}"
    );
    assert!(
        !text.to_lowercase().contains("nan") && !text.contains("S_b ="),
        "{text}"
    );
}
