//! `magpend explore` at the HTTP level: every endpoint with good and bad requests, streaming,
//! the cache, cancellation, traversal attempts, disconnecting clients, and the "copy command"
//! commands run for real.

mod explore_support;

use explore_support::*;
use magpend::explore::{Base, Limits};
use magpend::io::npy;
use magpend::render::palette;
use serde_json::Value;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::Duration;

fn magpend() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("magpend").unwrap()
}

/// Runs a copied command (its `--out` moved to `out`) and expects success.
fn run_copied(command: &str, out: &Path) {
    let words = with_out(shell_words(command), out);
    assert_eq!(words[0], "magpend", "{command}");
    <magpend::cli::Cli as clap::Parser>::try_parse_from(&words)
        .unwrap_or_else(|e| panic!("{command} does not parse: {e}"));
    let o = magpend().args(&words[1..]).output().unwrap();
    assert!(
        o.status.success(),
        "{command}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn page_assets_methods_and_hosts() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    let page = get(a, "/");
    assert_eq!(page.status, 200);
    assert!(page
        .header("content-type")
        .unwrap()
        .starts_with("text/html"));
    assert!(page.text().contains("<canvas id=\"map\""));
    let js = get(a, "/explore.js");
    assert!(js
        .header("content-type")
        .unwrap()
        .starts_with("text/javascript"));
    assert!(js.text().contains("/api/tiles?job="));
    assert_eq!(get(a, "/explore.css").status, 200);
    let missing = get(a, "/nope");
    assert_eq!(
        (missing.status, missing.text()),
        (404, "no page or endpoint '/nope'\n".into())
    );
    let wrong = post(a, "/");
    assert_eq!((wrong.status, wrong.header("allow")), (405, Some("GET")));
    let wrong = get(a, "/api/map?view=base");
    assert_eq!((wrong.status, wrong.header("allow")), (405, Some("POST")));
    assert_eq!(get(a, "/?x=1").status, 400);
    // DNS rebinding: a loopback server answers loopback host names only, whatever follows them.
    for host in [
        "evil.example:8765",
        "[::1].evil.com",
        "[::1].evil.com:8765",
        "[::1]evil",
        "127.0.0.1.evil.com",
        "localhost.evil.com:80",
    ] {
        let evil = raw(a, &format!("GET /api/info HTTP/1.1\r\nHost: {host}"));
        assert_eq!(
            (evil.status, evil.text()),
            (403, format!("Host '{host}' refused: this server answers requests for localhost only (start it with --bind to serve others)\n")),
            "{host}"
        );
    }
    for host in ["localhost:1", "[::1]:8765", "[::1]", "127.0.0.1"] {
        let r = raw(a, &format!("GET /api/job HTTP/1.1\r\nHost: {host}"));
        assert_eq!(r.status, 200, "{host}");
    }
    // Cross-origin POSTs are refused; same-origin ones are served.
    let port = a.port();
    let cross = raw(
        a,
        &format!("POST /api/cancel HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nOrigin: http://evil.example\r\nContent-Length: 0"),
    );
    assert_eq!(cross.status, 403, "{}", cross.text());
    let same = raw(
        a,
        &format!("POST /api/cancel HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nOrigin: http://127.0.0.1:{port}\r\nContent-Length: 0"),
    );
    assert_eq!(same.status, 200, "{}", same.text());
    s.shutdown();
}

#[test]
fn base_map_streams_tile_by_tile_into_the_cache() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    let info = get_json(a, "/api/info");
    assert_eq!(
        info["label_colors"]["1"],
        serde_json::json!(palette::PERIOD_1)
    );
    assert_eq!(
        info["label_colors"]["0"],
        serde_json::json!(palette::CHAOTIC)
    );
    assert_eq!(info["pending_color"], serde_json::json!(palette::PENDING));
    let base = &info["base"];
    assert_eq!(base["tiles_total"], 16);
    assert_eq!(
        base["layers"],
        serde_json::json!(["label", "periods", "mean_theta", "amplitude"])
    );
    // The server queued the base map itself (job 1); follow it with `since`.
    let mut since = 0;
    let mut tiles = Vec::new();
    let mut partial = false;
    let status = loop {
        let r = get_json(a, &format!("/api/tiles?job=1&since={since}"));
        let got = r["tiles"].as_array().unwrap();
        assert_eq!(r["next"].as_u64().unwrap() as usize, since + got.len());
        since += got.len();
        tiles.extend(got.iter().cloned());
        let st = r["status"].clone();
        assert_eq!(st["tiles_done"].as_u64().unwrap() as usize, since);
        if st["state"] == "done" {
            break st;
        }
        partial |= since > 0 && since < 16;
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(partial, "no poll saw a partly computed map");
    assert_eq!(
        (
            status["tiles_total"].as_u64(),
            status["cells_done"].as_u64()
        ),
        (Some(16), Some(256))
    );
    let labels = labels_from_tiles(&tiles, 16, 16);
    let dir = cache.path().join(base["id"].as_str().unwrap());
    let (on_disk, shape) = npy::read::<i8>(&dir.join("label.npy")).unwrap();
    assert_eq!((labels, shape), (on_disk, vec![16, 16]));
    let bad = get(a, "/api/tiles?job=1&since=17");
    assert_eq!(bad.status, 400);
    assert_eq!(
        bad.text(),
        "since = 17 is beyond the 16 tiles finished so far\n"
    );
    let unknown = get(a, "/api/tiles?job=7");
    assert_eq!(unknown.status, 404, "{}", unknown.text());
    // Reopening the base: every tile from the cache.
    let again = post_json(a, "/api/map?view=base");
    let (st, tiles2) = wait_job(a, again["job"].as_u64().unwrap());
    assert_eq!(st["resumed_tiles"], 16);
    assert_eq!(tiles2.len(), 16);
    let old = get(a, "/api/tiles?job=1");
    assert_eq!(old.status, 410);
    assert_eq!(old.text(), "job 1 is gone: job 2 replaced it\n");
    s.shutdown();
}

#[test]
fn copy_commands_reproduce_the_view_the_trajectory_and_the_basins() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    // A zoom with Lyapunov exponents: the command must carry the box, the plan and --lyapunov.
    let z = post_json(a, "/api/map?f=2.1:3.3:12&im=1.5%3A4.5%3A10&lyapunov=true");
    let view = z["view"].clone();
    assert_eq!(
        view["layers"],
        serde_json::json!(["label", "lyapunov", "periods", "mean_theta", "amplitude"])
    );
    let (st, _) = wait_job(a, z["job"].as_u64().unwrap());
    assert_eq!(st["state"], "done");
    let command = view["command"].as_str().unwrap();
    assert!(
        command.contains("--f 2.1:3.3:12 --im 1.5:4.5:10"),
        "{command}"
    );
    assert!(
        command.contains("--lyapunov") && command.contains("--transient 10 --samples 20"),
        "{command}"
    );
    let out = tempfile::tempdir().unwrap();
    let copy = out.path().join("map");
    run_copied(command, &copy);
    let ours = cache.path().join(view["id"].as_str().unwrap());
    let manifest = |d: &Path| -> Value {
        serde_json::from_str::<Value>(&std::fs::read_to_string(d.join("manifest.json")).unwrap())
            .unwrap()["identity"]
            .clone()
    };
    assert_eq!(manifest(&copy), manifest(&ours));
    for name in [
        "label.npy",
        "lyapunov.npy",
        "periods.npy",
        "mean_theta.npy",
        "amplitude.npy",
        "final_state.npy",
    ] {
        assert_eq!(
            std::fs::read(copy.join(name)).unwrap(),
            std::fs::read(ours.join(name)).unwrap(),
            "{name}"
        );
    }
    // The trajectory of a cell.
    let t = get_json(a, "/api/trajectory?f=2.5&im=3&periods=20&transient=30");
    let sim = out.path().join("sim");
    run_copied(t["command"].as_str().unwrap(), &sim);
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("meta.json")).unwrap()).unwrap();
    let set = &meta["settings"];
    assert_eq!(
        (set["f_Hz"].as_f64(), set["im_A"].as_f64()),
        (Some(2.5), Some(3.0))
    );
    assert_eq!(
        (
            set["transient_periods"].as_u64(),
            set["recorded_periods"].as_u64()
        ),
        (Some(30), Some(20))
    );
    assert_eq!(set["steps_per_period"], t["steps_per_period"]);
    let csv = std::fs::read_to_string(sim.join("poincare.csv")).unwrap();
    let points: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let api = t["poincare"].as_array().unwrap();
    assert_eq!(points.len(), api.len());
    for (p, q) in points.iter().zip(api) {
        for k in 0..3 {
            let (x, y) = (p[k], q[k].as_f64().unwrap());
            assert!((x - y).abs() <= 1e-9 * y.abs().max(1e-3), "{x} vs {y}");
        }
    }
    // The basins of a cell.
    let b = get_json(a, "/api/basins?f=2.5&im=3&theta=-0.5:0.5:6&omega=-1:1:5");
    let bas = out.path().join("basins");
    run_copied(b["command"].as_str().unwrap(), &bas);
    let (index, shape) = npy::read::<i32>(&bas.join("attractor.npy")).unwrap();
    assert_eq!(shape, vec![5, 6]);
    let api: Vec<i32> = b["attractor"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap() as i32)
        .collect();
    assert_eq!(index, api);
    s.shutdown();
}

#[test]
fn bad_requests_get_a_one_line_400() {
    let cache = tempfile::tempdir().unwrap();
    let limits = Limits {
        max_cells: 1024,
        max_steps: 100_000_000,
        max_trajectory_steps: 1_000_000,
        max_trajectory_samples: 200_000,
        max_basin_cells: 64,
        ..Limits::default()
    };
    let s = server_with(
        cache.path(),
        Base::Compute {
            spec: Box::new(quick_spec()),
            plan: quick_plan(),
        },
        limits,
    );
    let a = s.addr();
    let cases: &[(&str, &str, &str)] = &[
        ("POST", "/api/map", "parameter 'f' is missing: expected MIN:MAX:N in Hz"),
        ("POST", "/api/map?f=abc&im=0:1:4", "f = 'abc': 'abc' is not MIN:MAX:N"),
        ("POST", "/api/map?f=2:1:4&im=0:1:4", "MIN = 2 is not below MAX = 1"),
        ("POST", "/api/map?f=0:1:4&im=0:1:4", "the f axis starts at 0 Hz: expected frequencies > 0 Hz"),
        ("POST", "/api/map?f=1:2:0&im=0:1:4", "N = 0"),
        ("POST", "/api/map?f=1:2:4", "parameter 'im' is missing"),
        ("POST", "/api/map?f=1:2:4&im=0:1:4&lyapunov=maybe", "lyapunov = 'maybe': 'maybe' is not true or false"),
        ("POST", "/api/map?view=other", "view = 'other': expected base"),
        ("POST", "/api/map?view=base&f=1:2:3", "view = base takes no other parameter"),
        ("POST", "/api/map?bogus=1", "unknown parameter 'bogus': expected one of view, f, im, lyapunov"),
        ("POST", "/api/map?f=1:2:4&f=1:2:4", "parameter 'f' is given twice"),
        ("POST", "/api/map?f=%zz&im=0:1:4", "is not valid percent-encoded UTF-8"),
        ("POST", "/api/map?f=1:2:40&im=0:1:40", "a 40x40 map is 1600 cells: this server allows at most 1024 per request"),
        ("POST", "/api/map?f=0.2:1:32&im=0:1:32", "instance-steps under this plan: this server allows at most 1.00e8 per request"),
        ("GET", "/api/trajectory?im=1", "parameter 'f' is missing"),
        ("GET", "/api/trajectory?f=-1&im=1", "f = '-1': -1 is out of range"),
        ("GET", "/api/trajectory?f=2&im=x", "im = 'x': 'x' is not a number"),
        ("GET", "/api/trajectory?f=2&im=1&ic=0.1", "ic = '0.1'"),
        ("GET", "/api/trajectory?f=2&im=1&periods=0", "periods = '0': '0' is not a whole number >= 1"),
        ("GET", "/api/trajectory?f=2&im=1&transient=-3", "transient = '-3': -3 is negative"),
        ("GET", "/api/trajectory?f=2&im=1&transient=100000", "this trajectory is 200200000 steps (2000 per period): this server allows at most 1000000"),
        ("GET", "/api/trajectory?f=2&im=1&periods=150&transient=0", "recording 150 periods is 300000 samples"),
        ("GET", "/api/basins?f=2&im=1&theta=1:0:4", "theta = '1:0:4'"),
        ("GET", "/api/basins?f=2&im=1&theta=-0.5:0.5:10&omega=-1:1:10", "a 10x10 basin grid is 100 cells: this server allows at most 64"),
        ("GET", "/api/tiles", "parameter 'job' is missing"),
        ("GET", "/api/tiles?job=abc", "job = 'abc': 'abc' is not a whole number >= 0"),
        ("GET", "/api/tiles?job=1&since=x", "since = 'x'"),
        ("GET", "/api/job?x=1", "unknown parameter 'x': expected none"),
        ("POST", "/api/cancel?now=1", "unknown parameter 'now'"),
        ("GET", "/api/info?v=2", "unknown parameter 'v'"),
    ];
    for (method, target, needle) in cases {
        let r = request(a, method, target);
        let text = r.text();
        assert_eq!(r.status, 400, "{method} {target}: {text}");
        assert!(
            text.ends_with('\n') && text.lines().count() == 1,
            "{method} {target}: not one line: {text:?}"
        );
        assert!(
            text.contains(needle),
            "{method} {target}: '{needle}' not in '{text}'"
        );
    }
    // A refused zoom leaves the running job alone.
    let st = get_json(a, "/api/job");
    assert_eq!(st["job"], 1);
    s.shutdown();
}

#[test]
fn path_traversal_is_refused() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    let (st, _) = wait_job(a, 1);
    let id = st["view"].as_str().unwrap().to_string();
    let dir = cache.path().join(&id);
    std::os::unix::fs::symlink("/etc/hostname", dir.join("link")).unwrap();
    std::os::unix::fs::symlink("/etc", dir.join("etc")).unwrap();
    let ok = get(a, &format!("/files/{id}/meta.json"));
    assert_eq!(ok.status, 200);
    assert_eq!(ok.json()["command"], "map");
    let npy_bytes = get(a, &format!("/files/{id}/label.npy"));
    assert_eq!(
        npy_bytes.body,
        std::fs::read(dir.join("label.npy")).unwrap()
    );
    assert_eq!(get(a, "/files/base/meta.json").status, 200);
    let refused = [
        format!("/files/{id}/../manifest.json"),
        format!("/files/{id}/%2e%2e"),
        format!("/files/{id}/..%2fmanifest.json"),
        format!("/files/{id}/..%2F..%2F..%2Fetc%2Fpasswd"),
        format!("/files/{id}/%2fetc%2fpasswd"),
        format!("/files/{id}/.hidden"),
        format!("/files/{id}/a%5cb"),
        format!("/files/{id}/a%00b"),
        format!("/files/{id}/link"),
        format!("/files/{id}/etc/passwd"),
        "/files/../../etc/passwd".to_string(),
        "/files/..%2f..%2fetc/passwd".to_string(),
        "/files/%2e%2e/manifest.json".to_string(),
        "/files/base/..".to_string(),
        "/files/".to_string(),
    ];
    for target in &refused {
        let r = get(a, target);
        assert_eq!(r.status, 403, "{target}: {} {}", r.status, r.text());
        assert!(r.text().contains("is refused"), "{target}: {}", r.text());
        assert!(!r.text().contains("root:"), "{target}");
    }
    for target in [
        "/files/view-0000000000000000/meta.json",
        "/files/notaview/meta.json",
        &format!("/files/{id}/nothing.png"),
    ] {
        assert_eq!(get(a, target).status, 404, "{target}");
    }
    s.shutdown();
}

#[test]
fn a_new_zoom_cancels_the_old_one_and_cancel_stops_a_job_that_resumes_later() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    wait_job(a, 1);
    let big = "/api/map?f=1.2:3.6:48&im=1:5:48";
    let first = post_json(a, big);
    let j1 = first["job"].as_u64().unwrap();
    let total = first["view"]["tiles_total"].as_u64().unwrap();
    assert_eq!(total, 16);
    // Let it finish a tile, then replace it with a small zoom.
    while get_json(a, &format!("/api/tiles?job={j1}"))["status"]["tiles_done"] == 0 {
        std::thread::sleep(Duration::from_millis(20));
    }
    let second = post_json(a, "/api/map?f=2:3:8&im=2:3:8");
    let j2 = second["job"].as_u64().unwrap();
    let (st2, _) = wait_job(a, j2);
    assert_eq!(st2["state"], "done");
    let gone = get(a, &format!("/api/tiles?job={j1}"));
    assert_eq!(gone.status, 410, "{}", gone.text());
    let dir1 = cache.path().join(first["view"]["id"].as_str().unwrap());
    let saved = std::fs::read_dir(dir1.join("tiles")).unwrap().count() as u64;
    assert!(
        saved >= 1 && saved < total,
        "{saved} tiles saved of {total}"
    );
    assert!(!dir1.join("meta.json").exists());
    // Reopen the big view, cancel it after a tile, reopen again: it resumes and finishes.
    let third = post_json(a, big);
    let j3 = third["job"].as_u64().unwrap();
    while get_json(a, &format!("/api/tiles?job={j3}"))["status"]["tiles_done"]
        .as_u64()
        .unwrap()
        <= saved
    {
        std::thread::sleep(Duration::from_millis(20));
    }
    let c = post_json(a, "/api/cancel");
    assert_eq!(c["job"], j3);
    let (st3, _) = wait_job(a, j3);
    assert_eq!(st3["state"], "cancelled");
    let done3 = st3["tiles_done"].as_u64().unwrap();
    assert!(done3 > saved && done3 < total, "{done3} of {total}");
    let fourth = post_json(a, big);
    let (st4, tiles) = wait_job(a, fourth["job"].as_u64().unwrap());
    assert_eq!(st4["state"], "done");
    assert_eq!(st4["resumed_tiles"].as_u64().unwrap(), done3);
    assert_eq!(labels_from_tiles(&tiles, 48, 48).len(), 48 * 48);
    assert!(dir1.join("meta.json").is_file());
    s.shutdown();
}

#[test]
fn the_server_survives_clients_that_go_away() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    wait_job(a, 1);
    // Connect and leave; half a request line; a request whose answer is never read.
    drop(TcpStream::connect(a).unwrap());
    let mut half = TcpStream::connect(a).unwrap();
    half.write_all(b"GET /api/ti").unwrap();
    let port = a.port();
    for target in [
        "/api/tiles?job=1",
        "/api/trajectory?f=0.5&im=2&periods=50",
        "/files/base/figure.png",
    ] {
        let mut c = TcpStream::connect(a).unwrap();
        write!(c, "GET {target} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n").unwrap();
        drop(c);
    }
    // A client that reads a few bytes of a long answer and leaves.
    let mut c = TcpStream::connect(a).unwrap();
    write!(
        c,
        "GET /api/tiles?job=1 HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n"
    )
    .unwrap();
    let mut some = [0u8; 16];
    c.read_exact(&mut some).unwrap();
    drop(c);
    for _ in 0..20 {
        drop(TcpStream::connect(a).unwrap());
    }
    // A zoom whose page went away mid-stream still computes; others are served meanwhile.
    let z = post_json(a, "/api/map?f=1.5:2.5:8&im=2:4:8");
    assert_eq!(get(a, "/api/info").status, 200);
    let (st, _) = wait_job(a, z["job"].as_u64().unwrap());
    assert_eq!(st["state"], "done");
    drop(half);
    assert_eq!(get_json(a, "/api/job")["state"], "done");
    s.shutdown();
}

#[test]
fn trajectory_and_basins_of_a_clicked_cell() {
    let cache = tempfile::tempdir().unwrap();
    let s = quick_server(cache.path());
    let a = s.addr();
    // Fig 6a's point: f = 3.2 Hz, I_m = 0.2 A has its dominant peak at f/2 = 1.6 Hz.
    let t = get_json(a, "/api/trajectory?f=3.2&im=0.2");
    assert_eq!(t["transient"], 320);
    assert_eq!(t["periods"], 100);
    assert_eq!(t["steps_per_period"], 1250);
    assert_eq!(t["poincare"].as_array().unwrap().len(), 101);
    let n = t["t"].as_array().unwrap().len();
    assert!(
        n <= 6000
            && n == t["theta"].as_array().unwrap().len()
            && n == t["omega"].as_array().unwrap().len()
    );
    let peak = t["peaks"][0]["freq"].as_f64().unwrap();
    assert!((peak - 1.6).abs() < 0.01, "{peak}");
    assert!(t["command"]
        .as_str()
        .unwrap()
        .starts_with("magpend simulate --f 3.2 --im 0.2 --ic 0.1,0"));
    let b = get_json(a, "/api/basins?f=3.2&im=0.17&theta=-0.5:0.5:8&omega=-1:1:8");
    let index = b["attractor"].as_array().unwrap();
    let attractors = b["attractors"].as_array().unwrap();
    assert_eq!(index.len(), 64);
    assert!(!attractors.is_empty());
    assert!(index
        .iter()
        .all(|k| (k.as_u64().unwrap() as usize) < attractors.len()));
    let share: f64 = attractors
        .iter()
        .map(|x| x["share"].as_f64().unwrap())
        .sum();
    assert!((share - 1.0).abs() < 1e-9, "{share}");
    s.shutdown();
}

#[test]
fn cli_opens_a_map_directory_and_prints_its_url() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m");
    magpend()
        .args([
            "map",
            "--f",
            "1.2:3.6:6",
            "--im",
            "1:5:4",
            "--transient",
            "10",
            "--samples",
            "20",
            "--quiet",
            "--out",
        ])
        .arg(&map)
        .assert()
        .success();
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("magpend"))
        .args(["explore", "--port", "0", "--cache"])
        .arg(dir.path().join("cache"))
        .arg(&map)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut url = None;
    for _ in 0..4 {
        let mut line = String::new();
        std::io::BufRead::read_line(&mut out, &mut line).unwrap();
        if let Some(u) = line.trim().strip_prefix("open ") {
            url = Some(u.to_string());
            break;
        }
    }
    let url = url.expect("the URL on stdout");
    let addr: std::net::SocketAddr = url
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .parse()
        .unwrap();
    assert_eq!(get(addr, "/").status, 200);
    let info = get_json(addr, "/api/info");
    assert_eq!(info["base"]["id"], "base");
    assert_eq!(info["base"]["source"], "map directory");
    let (st, tiles) = wait_job(addr, 1);
    assert_eq!(st["state"], "done");
    let (labels, _) = npy::read::<i8>(&map.join("label.npy")).unwrap();
    assert_eq!(labels_from_tiles(&tiles, 4, 6), labels);
    // The opened map's command reproduces it, tiling included.
    let copy = dir.path().join("again");
    run_copied(info["base"]["command"].as_str().unwrap(), &copy);
    assert_eq!(
        std::fs::read(copy.join("label.npy")).unwrap(),
        std::fs::read(map.join("label.npy")).unwrap()
    );
    assert_eq!(
        std::fs::read(copy.join("manifest.json")).unwrap(),
        std::fs::read(map.join("manifest.json")).unwrap()
    );
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    // A directory that is not a map: one line, non-zero exit.
    let o = magpend()
        .args(["explore", "--port", "0", "--cache"])
        .arg(dir.path().join("c2"))
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("meta.json") && err.contains("expected a map directory"),
        "{err}"
    );
}

/// A small map directory written by `magpend map` into `dir`.
fn small_map(dir: &Path) {
    magpend()
        .args([
            "map",
            "--f",
            "1.2:3.6:6",
            "--im",
            "1:5:4",
            "--transient",
            "10",
            "--samples",
            "20",
            "--quiet",
            "--out",
        ])
        .arg(dir)
        .assert()
        .success();
}

/// `magpend explore` started by `cmd` (stdout piped): the child, the address it serves and the
/// line before the URL (`magpend explore: BASE on ENGINE, cache DIR`).
fn spawn_explore(mut cmd: std::process::Command) -> (std::process::Child, SocketAddr, String) {
    let mut child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    std::io::BufRead::read_line(&mut out, &mut first).unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(&mut out, &mut line).unwrap();
    let url = line
        .trim()
        .strip_prefix("open ")
        .unwrap_or_else(|| panic!("no URL: {first}{line}"));
    let addr = url
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .parse()
        .unwrap();
    (child, addr, first.trim().to_string())
}

/// Stops a spawned `magpend explore` with Ctrl-C and expects a clean exit.
fn interrupt(mut child: std::process::Child) {
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
}

/// The names in `dir`, sorted (empty when it does not exist).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn oversized_request_bodies_get_413_first_and_nothing_is_allocated_for_them() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let mut cmd = std::process::Command::new(assert_cmd::cargo::cargo_bin("magpend"));
    cmd.args([
        "explore",
        "--port",
        "0",
        "--quiet",
        "--f",
        "1.2:3.6:2",
        "--im",
        "1:5:2",
        "--transient",
        "10",
        "--samples",
        "20",
        "--cache",
    ])
    .arg(&cache);
    // An address-space limit far below the lengths sent: a buffer of that size cannot be had.
    unsafe {
        std::os::unix::process::CommandExt::pre_exec(&mut cmd, || {
            let limit = libc::rlimit {
                rlim_cur: 8 << 30,
                rlim_max: 8 << 30,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        })
    };
    let (mut child, a, _) = spawn_explore(cmd);
    let port = a.port();
    wait_job(a, 1);
    let before = names(&cache);
    // The length is checked before the host, the method, the path and the request line.
    for round in 0..3 {
        for (length, rest) in [
            (
                "99999999999999",
                format!("POST /api/cancel HTTP/1.1\r\nHost: 127.0.0.1:{port}"),
            ),
            (
                "18446744073709551615",
                format!("GET /api/info HTTP/1.1\r\nHost: 127.0.0.1:{port}"),
            ),
            (
                "18446744073709551616",
                "POST /api/map?f=1:2:3&im=0:1:2 HTTP/1.1\r\nHost: evil.example".into(),
            ),
            ("1025", "PUT /nowhere HTTP/1.1".into()),
            (
                "99999999999999999999999999999999999999",
                "BREW /coffee HTCPCP/1.0".into(),
            ),
        ] {
            let r = raw(a, &format!("{rest}\r\nContent-Length: {length}"));
            assert_eq!(
                (r.status, r.text()),
                (413, format!("Content-Length {length} is above this server's limit of 1024 bytes (its API takes no request body)\n")),
                "round {round}: {rest}"
            );
        }
        let bad = raw(
            a,
            &format!("POST /api/cancel HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Length: -1"),
        );
        assert_eq!(
            (bad.status, bad.text()),
            (
                400,
                "Content-Length '-1' is not a whole number of bytes\n".into()
            )
        );
    }
    assert!(child.try_wait().unwrap().is_none(), "the server died");
    assert_eq!(get_json(a, "/api/info")["base"]["cells_total"], 4);
    // A body within the limit is read and ignored.
    let small = raw(
        a,
        &format!(
            "POST /api/cancel HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Length: 2\r\n\r\n{{}}"
        ),
    );
    assert_eq!(small.status, 200, "{}", small.text());
    // Nothing was written for the refused requests: no job was started, the cache is as it was.
    assert_eq!(get_json(a, "/api/job")["job"], 1);
    assert_eq!(names(&cache), before);
    interrupt(child);
}

/// Fixes the receive buffer of `s` at 64 KiB (no autotuning: loopback buffers can grow to hold a
/// whole 20 MB answer, and then a client that does not read would not stall the server).
fn small_receive_buffer(s: &TcpStream) {
    use std::os::fd::AsRawFd;
    let size: libc::c_int = 64 * 1024;
    // SAFETY: a valid socket and an int option of the right length.
    let r = unsafe {
        libc::setsockopt(
            s.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            std::ptr::addr_of!(size).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    assert_eq!(r, 0, "{}", std::io::Error::last_os_error());
}

#[test]
fn clients_that_do_not_read_large_files_hold_a_download_slot_each_until_their_deadline() {
    let cache = tempfile::tempdir().unwrap();
    let limits = Limits {
        io_timeout: Duration::from_secs(4),
        min_download_rate: 20 << 20,
        max_downloads: 4,
        ..Limits::default()
    };
    let s = server_with(
        cache.path(),
        Base::Compute {
            spec: Box::new(quick_spec()),
            plan: quick_plan(),
        },
        limits,
    );
    let a = s.addr();
    let (st, _) = wait_job(a, 1);
    let id = st["view"].as_str().unwrap().to_string();
    let size = 20 << 20;
    std::fs::write(cache.path().join(&id).join("big.bin"), vec![7u8; size]).unwrap();
    let target = format!("/files/{id}/big.bin");
    let port = a.port();
    // Three clients read nothing after the answer has begun (its slot is taken), a fourth reads
    // it at about 1 MB/s, slower than the 20 MB/s asked for.
    let begin = || {
        let mut c = TcpStream::connect(a).unwrap();
        small_receive_buffer(&c);
        c.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
        write!(c, "GET {target} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n").unwrap();
        let mut status = [0u8; 12];
        c.read_exact(&mut status).unwrap();
        assert_eq!(&status, b"HTTP/1.1 200");
        c
    };
    let stalled: Vec<TcpStream> = (0..3).map(|_| begin()).collect();
    let mut slow = begin();
    let slow = std::thread::spawn(move || {
        let mut buf = vec![0u8; 64 << 10];
        let mut got = 12;
        while let Ok(n @ 1..) = slow.read(&mut buf) {
            got += n;
            std::thread::sleep(Duration::from_millis(50));
        }
        got
    });
    let started = std::time::Instant::now();
    // Every slot is taken: a fifth download is refused.
    let fifth = || {
        let r = get(a, &target);
        match r.status {
            200 => (200, format!("{} bytes", r.body.len()), None),
            s => (s, r.text(), r.header("retry-after").map(str::to_string)),
        }
    };
    let refused = (503, "4 downloads are in progress, the most this server sends at once: retry when one has finished\n".to_string(), Some("1".to_string()));
    assert_eq!(fifth(), refused);
    // The page's own requests are answered while the four still hold their slots.
    assert_eq!(get(a, "/api/info").status, 200);
    assert_eq!(get(a, "/api/job").status, 200);
    assert_eq!(
        fifth(),
        refused,
        "a stalled download was dropped before its deadline"
    );
    // The four are dropped once their 5 s (4 s, and 1 s for 20 MB at 20 MB/s) are over, each
    // with part of the file only: what it had read and what the sockets' buffers held then. The
    // stalled ones start reading 4 s after that, time enough for the server to have dropped them.
    std::thread::sleep(Duration::from_secs(9).saturating_sub(started.elapsed()));
    for mut c in stalled {
        let mut got = Vec::new();
        let _ = c.read_to_end(&mut got);
        assert!(
            got.len() < size,
            "a stalled client got {} bytes of {size}",
            got.len()
        );
    }
    let got = slow.join().unwrap();
    assert!(got < size, "the slow client got {got} bytes of {size}");
    let whole = get(a, &target);
    assert_eq!((whole.status, whole.body.len()), (200, size));
    s.shutdown();
}

#[test]
fn flags_a_map_directory_decides_are_refused_with_it_and_leave_nothing_on_disk() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m");
    small_map(&map);
    let work = dir.path().join("work");
    let xdg = dir.path().join("xdg");
    std::fs::create_dir(&work).unwrap();
    let map_files = names(&map);
    for (flags, named) in [
        (&["--model", "fitted"][..], "--model <MODEL>"),
        (&["--lyapunov"], "--lyapunov"),
        (&["--transient", "5"], "--transient <PERIODS>"),
        (&["--params", "p.toml"], "--params <FILE>"),
        (&["--current", "square"], "--current <CURRENT>"),
        (&["--samples", "40"], "--samples <S>"),
        (&["--f", "1:2:3"], "--f <MIN:MAX:N>"),
    ] {
        let o = magpend()
            .timeout(Duration::from_secs(60))
            .current_dir(&work)
            .env("XDG_CACHE_HOME", &xdg)
            .args(["explore", "--port", "0"])
            .arg(&map)
            .args(flags)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("cannot be used with") && err.contains(named) && err.contains("MAPDIR"),
            "{flags:?}: {err}"
        );
    }
    assert!(names(&work).is_empty() && !xdg.exists());
    assert_eq!(names(&map), map_files);
}

#[test]
fn a_map_over_the_limits_is_refused_at_start_before_anything_is_created() {
    let dir = tempfile::tempdir().unwrap();
    let xdg = dir.path().join("xdg");
    for (flags, message) in [
        (
            &["--f", "0.2:10:600", "--im", "0:5:600"][..],
            "Error: a 600x600 map is 360000 cells: this server allows at most 262144 per request (magpend explore --max-cells)",
        ),
        (
            &["--f", "0.2:10:8", "--im", "0:5:8", "--max-request-steps", "1000"],
            "instance-steps under this plan: this server allows at most 1.00e3 per request (--max-request-steps); lower the resolution",
        ),
    ] {
        let o = magpend()
            .timeout(Duration::from_secs(60))
            .current_dir(dir.path())
            .env("XDG_CACHE_HOME", &xdg)
            .args(["explore", "--port", "0"])
            .args(flags)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{flags:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(message), "{flags:?}: {err}");
        assert!(o.stdout.is_empty());
    }
    assert_eq!(names(dir.path()), Vec::<String>::new());
    // The same refusal from the library, for every caller.
    let cache = dir.path().join("cache");
    let mut spec = quick_spec();
    spec.f.n = 1000;
    let e = magpend::explore::start(magpend::explore::Config {
        bind: "127.0.0.1:0".parse().unwrap(),
        cache: Some(cache.clone()),
        base: Base::Compute {
            spec: Box::new(spec),
            plan: quick_plan(),
        },
        engine: cpu_engine(),
        limits: Limits {
            max_cells: 4096,
            ..Limits::default()
        },
    })
    .err()
    .expect("refused");
    assert_eq!(
        e.to_string(),
        "a 1000x16 map is 16000 cells: this server allows at most 4096 per request (magpend explore --max-cells)"
    );
    assert!(!cache.exists());
}

#[test]
fn the_cache_is_the_users_not_the_working_directory_or_the_map_folder() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("m");
    small_map(&map);
    let map_files = names(&map);
    let work = dir.path().join("work");
    let home = dir.path().join("home");
    let xdg = dir.path().join("xdg");
    std::fs::create_dir(&work).unwrap();
    std::fs::create_dir(&home).unwrap();
    std::fs::set_permissions(&map, std::os::unix::fs::PermissionsExt::from_mode(0o555)).unwrap();
    let explore = |envs: &[(&str, &Path)]| {
        let mut cmd = std::process::Command::new(assert_cmd::cargo::cargo_bin("magpend"));
        cmd.current_dir(&work)
            .env_remove("XDG_CACHE_HOME")
            .env_remove("HOME")
            .args(["explore", "--port", "0", "--quiet"])
            .arg(&map);
        for (k, v) in envs {
            cmd.env(k, v);
        }
        cmd
    };
    for (envs, expected) in [
        (
            vec![("XDG_CACHE_HOME", xdg.as_path()), ("HOME", home.as_path())],
            xdg.join("magpend/explore"),
        ),
        (
            vec![("HOME", home.as_path())],
            home.join(".cache/magpend/explore"),
        ),
    ] {
        let (child, a, first) = spawn_explore(explore(&envs));
        let expected = expected.canonicalize().unwrap();
        assert!(
            first.ends_with(&format!(", cache {}", expected.display())),
            "{first}"
        );
        let (st, _) = wait_job(a, 1);
        assert_eq!(st["state"], "done");
        let z = post_json(a, "/api/map?f=1.5:2.5:3&im=2:4:2");
        let (st, _) = wait_job(a, z["job"].as_u64().unwrap());
        assert!(expected
            .join(st["view"].as_str().unwrap())
            .join("meta.json")
            .is_file());
        interrupt(child);
    }
    // Neither variable: refused, naming --cache.
    let o = assert_cmd::Command::from_std(explore(&[]))
        .timeout(Duration::from_secs(60))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(
        err.trim(),
        "Error: no cache directory for computed views: neither XDG_CACHE_HOME nor HOME is an absolute path; give --cache DIR"
    );
    std::fs::set_permissions(&map, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    assert!(names(&work).is_empty(), "{:?}", names(&work));
    assert_eq!(names(&map), map_files);
}
