//! `magpend explore` in a real browser: headless Chromium, driven through the DevTools protocol,
//! loads the page from a server on a small map, clicks a cell, asks for its basins, drags a zoom
//! box, starts and cancels a larger zoom, goes back, copies the command, and the screenshot's
//! pixels are checked (every cell of the zoomed map in its palette colour, the panels drawn).
//!
//! Skips when Chromium is not installed unless `MAGPEND_REQUIRE_BROWSER=1` (CI sets it).
//! `MAGPEND_SCREENSHOT=PATH` also writes the final screenshot there; with `MAGPEND_EXPLORE_MAP=DIR`
//! the server opens that map directory instead of computing the small map, and zooms at 32×32
//! (how the README's docs/explore.png was taken, from a 48×48 paper-plane map).

mod common;
mod explore_support;

use explore_support::*;
use magpend::explore::{Base, Limits};
use magpend::render::palette::{label_color, viridis};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::{Message, WebSocket};

/// The Chromium binary: `MAGPEND_CHROMIUM`, else `chromium` or `chromium-browser` on PATH.
fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("MAGPEND_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file())
}

/// A headless Chromium and its DevTools connection (one page, flattened session).
struct Browser {
    child: Child,
    ws: WebSocket<TcpStream>,
    next: u64,
    session: String,
    _profile: tempfile::TempDir,
}

impl Browser {
    fn launch(binary: &PathBuf) -> Self {
        let profile = tempfile::tempdir().unwrap();
        let mut child = Command::new(binary)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-dev-shm-usage",
                "--window-size=1400,1300",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("chromium starts");
        // "DevTools listening on ws://127.0.0.1:PORT/devtools/browser/ID" on stderr.
        let (tx, rx) = std::sync::mpsc::channel();
        let stderr = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if let Some(at) = line.find("ws://") {
                    let _ = tx.send(line[at..].trim().to_string());
                }
            }
        });
        let url = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("chromium printed its DevTools address");
        let host = url
            .trim_start_matches("ws://")
            .split('/')
            .next()
            .unwrap()
            .to_string();
        let stream = TcpStream::connect(&host).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap();
        let (ws, _) = tungstenite::client(url.as_str(), stream).expect("DevTools websocket");
        let mut b = Browser {
            child,
            ws,
            next: 0,
            session: String::new(),
            _profile: profile,
        };
        let target = b.call("Target.createTarget", json!({"url": "about:blank"}));
        let attached = b.call(
            "Target.attachToTarget",
            json!({"targetId": target["targetId"], "flatten": true}),
        );
        b.session = attached["sessionId"].as_str().unwrap().to_string();
        b
    }

    /// Sends a command (to the page's session once attached) and waits for its answer.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = self.next;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if !self.session.is_empty() {
            msg["sessionId"] = json!(self.session);
        }
        self.ws.send(Message::text(msg.to_string())).unwrap();
        loop {
            let m = self.ws.read().expect("a DevTools message");
            let Message::Text(text) = m else { continue };
            let v: Value = serde_json::from_str(text.as_str()).unwrap();
            if v["id"] == id {
                if !v["error"].is_null() {
                    panic!("{method}: {}", v["error"]);
                }
                return v["result"].clone();
            }
        }
    }

    /// Evaluates `expr` in the page; its value.
    fn eval(&mut self, expr: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expr, "returnByValue": true, "awaitPromise": true}),
        );
        if !r["exceptionDetails"].is_null() {
            panic!("{expr}: {}", r["exceptionDetails"]);
        }
        r["result"]["value"].clone()
    }

    fn status(&mut self) -> Value {
        self.eval("window.explore ? explore.status() : null")
    }

    /// Waits (up to `secs`) until the page's status satisfies `ok`; returns it.
    fn wait(&mut self, what: &str, secs: u64, ok: impl Fn(&Value) -> bool) -> Value {
        let deadline = Instant::now() + Duration::from_secs(secs);
        loop {
            let s = self.status();
            if !s.is_null() && ok(&s) {
                return s;
            }
            assert!(
                Instant::now() < deadline,
                "timed out waiting for {what}: {s}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn mouse(&mut self, kind: &str, x: f64, y: f64) {
        self.call(
            "Input.dispatchMouseEvent",
            json!({"type": kind, "x": x, "y": y, "button": "left", "buttons": if kind == "mouseReleased" { 0 } else { 1 }, "clickCount": 1}),
        );
    }

    fn click(&mut self, x: f64, y: f64) {
        self.call(
            "Input.dispatchMouseEvent",
            json!({"type": "mouseMoved", "x": x, "y": y}),
        );
        self.mouse("mousePressed", x, y);
        self.mouse("mouseReleased", x, y);
    }

    /// Clicks the middle of element `id`.
    fn click_element(&mut self, id: &str) {
        let r = self.eval(&format!("explore.rect('{id}')"));
        let (x, y) = (
            r["x"].as_f64().unwrap() + r["w"].as_f64().unwrap() / 2.0,
            r["y"].as_f64().unwrap() + r["h"].as_f64().unwrap() / 2.0,
        );
        self.click(x, y);
    }

    fn drag(&mut self, from: (f64, f64), to: (f64, f64)) {
        self.mouse("mousePressed", from.0, from.1);
        for k in 1..=6 {
            let u = k as f64 / 6.0;
            self.mouse(
                "mouseMoved",
                from.0 + u * (to.0 - from.0),
                from.1 + u * (to.1 - from.1),
            );
        }
        self.mouse("mouseReleased", to.0, to.1);
    }

    fn screenshot(&mut self) -> image::RgbImage {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}));
        let png = data_encoding::BASE64
            .decode(r["data"].as_str().unwrap().as_bytes())
            .unwrap();
        image::load_from_memory(&png).unwrap().to_rgb8()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Where the centre of grid cell (column c, row r) of an n×n view is drawn, in page pixels.
fn cell_xy(plot: &Value, n: usize, c: usize, r: usize) -> (f64, f64) {
    let (x, y, w, h) = (
        plot["x"].as_f64().unwrap(),
        plot["y"].as_f64().unwrap(),
        plot["w"].as_f64().unwrap(),
        plot["h"].as_f64().unwrap(),
    );
    (
        x + (c as f64 + 0.5) / n as f64 * w,
        y + h - (r as f64 + 0.5) / n as f64 * h,
    )
}

/// Pixels of element `rect` in `img` for which `pick` holds.
fn count(img: &image::RgbImage, rect: &Value, pick: impl Fn([u8; 3]) -> bool) -> usize {
    let (x0, y0) = (
        rect["x"].as_f64().unwrap() as u32,
        rect["y"].as_f64().unwrap() as u32,
    );
    let (w, h) = (
        rect["w"].as_f64().unwrap() as u32,
        rect["h"].as_f64().unwrap() as u32,
    );
    let mut n = 0;
    for y in y0..(y0 + h).min(img.height()) {
        for x in x0..(x0 + w).min(img.width()) {
            if pick(img.get_pixel(x, y).0) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn headless_chromium_clicks_zooms_cancels_and_sees_the_palette() {
    let Some(binary) = chromium() else {
        common::skip(
            "no chromium on PATH (apt-get install chromium)",
            "MAGPEND_REQUIRE_BROWSER",
        );
        return;
    };
    let started = Instant::now();
    let cache = tempfile::tempdir().unwrap();
    let opened = std::env::var_os("MAGPEND_EXPLORE_MAP").map(PathBuf::from);
    let (server, zn, patience) = match &opened {
        Some(dir) => (
            server_with(cache.path(), Base::Open(dir.clone()), Limits::default()),
            32,
            600,
        ),
        None => (quick_server(cache.path()), 16, 60),
    };
    let addr = server.addr();
    let mut b = Browser::launch(&binary);
    b.call("Page.enable", json!({}));
    b.call("Runtime.enable", json!({}));
    b.call(
        "Emulation.setDeviceMetricsOverride",
        json!({"width": 1400, "height": 1300, "deviceScaleFactor": 1, "mobile": false}),
    );
    b.call("Page.navigate", json!({"url": server.url()}));
    let base = b.wait("the base map", patience, |s| s["state"] == "done");
    let base_id = base["view"]["id"].as_str().unwrap().to_string();
    let (bf, bim) = (base["view"]["f"].clone(), base["view"]["im"].clone());
    let n = bf["n"].as_u64().unwrap() as usize;
    assert_eq!(base["tilesSeen"], base["tilesTotal"]);
    let plot = base["plot"].clone();
    let at = |i: usize| i * n / 16;

    // Click the cell in column n/8, row n/2: its trajectory panel; then its basins.
    let (x, y) = cell_xy(&plot, n, at(2), at(8));
    b.click(x, y);
    let s = b.wait("the trajectory panel", patience, |s| {
        s["trajectory"] == true
    });
    let (fmin, fmax) = (bf["min"].as_f64().unwrap(), bf["max"].as_f64().unwrap());
    let cell_f = (fmax - fmin) / n as f64;
    let f = fmin + (at(2) as f64 + 0.5) * cell_f;
    let words = shell_words(s["trajectoryCommand"].as_str().unwrap());
    let i = words.iter().position(|w| w == "--f").unwrap();
    let clicked: f64 = words[i + 1].parse().unwrap();
    assert!(
        (clicked - f).abs() < 1e-12,
        "clicked f = {clicked}, cell centre {f}"
    );
    b.eval("document.getElementById('basins-resolution').value = '16'");
    b.click_element("basins-button");
    b.wait("the basins panel", patience, |s| s["basins"] == true);

    // Drag a zoom box over the right half (away from the clicked cell's marker).
    b.eval(&format!(
        "document.getElementById('resolution').value = '{zn}'"
    ));
    let from = cell_xy(&plot, n, at(8), at(4));
    let to = cell_xy(&plot, n, at(16) - 1, at(13));
    let half = plot["w"].as_f64().unwrap() / n as f64 / 2.0;
    b.drag(
        (from.0 - half + 1.0, from.1 + 12.0),
        (to.0 + half - 1.0, to.1 - 12.0),
    );
    let zoom = b.wait("the zoomed map", patience, |s| {
        s["state"] == "done" && s["view"]["id"] != base_id.as_str()
    });
    let zid = zoom["view"]["id"].as_str().unwrap().to_string();
    let (zf, zim) = (&zoom["view"]["f"], &zoom["view"]["im"]);
    assert_eq!(
        (zf["n"].as_u64(), zim["n"].as_u64()),
        (Some(zn as u64), Some(zn as u64))
    );
    // The box edges were dragged 1 px inside the cell edges; allow 2 px.
    let px = 2.0 * (fmax - fmin) / plot["w"].as_f64().unwrap();
    let want_f = fmin + at(8) as f64 * cell_f;
    assert!(
        (zf["min"].as_f64().unwrap() - want_f).abs() < px,
        "{zf} vs {want_f}"
    );
    assert!((zf["max"].as_f64().unwrap() - fmax).abs() < px, "{zf}");
    let (imin, imax) = (bim["min"].as_f64().unwrap(), bim["max"].as_f64().unwrap());
    assert!(
        zim["min"].as_f64().unwrap() > imin && zim["max"].as_f64().unwrap() < imax,
        "{zim}"
    );
    assert!(zoom["tilesTotal"].as_u64().unwrap() > 1);
    assert_eq!(zoom["tilesSeen"], zoom["tilesTotal"]);
    let zjob = zoom["job"].as_u64().unwrap();

    // A larger zoom, cancelled after its first tile arrives.
    b.eval("document.getElementById('resolution').value = '128'");
    let (p, q) = (cell_xy(&plot, zn, 2, 2), cell_xy(&plot, zn, zn - 4, zn - 4));
    b.drag(p, q);
    let running = b.wait("the first tile of the big zoom", patience, |s| {
        s["job"].as_u64() > Some(zjob) && s["tilesSeen"].as_u64() >= Some(1)
    });
    let big = running["job"].as_u64().unwrap();
    b.click_element("cancel");
    let cancelled = b.wait("the cancelled zoom", patience, |s| {
        s["state"] == "cancelled"
    });
    assert_eq!(cancelled["job"].as_u64(), Some(big));
    assert!(
        cancelled["tilesDone"].as_u64() < cancelled["tilesTotal"].as_u64(),
        "{cancelled}"
    );
    assert_eq!(get_json(addr, "/api/job")["state"], "cancelled");

    // Back to the first zoom: from the cache at once.
    b.click_element("back");
    let back = b.wait("the zoom again", 60, |s| {
        s["state"] == "done" && s["view"]["id"] == zid.as_str()
    });
    assert_eq!(back["hindex"], 1);
    let job = back["job"].as_u64().unwrap();
    let (st, tiles) = wait_job(addr, job);
    assert_eq!(st["resumed_tiles"], st["tiles_total"]);
    let labels = labels_from_tiles(&tiles, zn, zn);

    // The copy button gives the view's command, which parses.
    b.click_element("copy-map");
    let s = b.wait("the copied command", 10, |s| s["copied"] != "");
    let command = s["copied"].as_str().unwrap();
    assert_eq!(command, back["view"]["command"].as_str().unwrap());
    assert_eq!(command, latest_view_command(addr));
    <magpend::cli::Cli as clap::Parser>::try_parse_from(shell_words(command))
        .unwrap_or_else(|e| panic!("{command}: {e}"));

    // Screenshots: every zoomed cell in its colour, first in the mean θ layer (viridis over the
    // cells' range, which pins each cell's place), then in the label layer (the paper's palette).
    b.eval("document.getElementById('hover').textContent = ''");
    let plot = b.status()["plot"].clone();
    let layer = |b: &mut Browser, key: &str| {
        b.eval(&format!(
            "(() => {{ const s = document.getElementById('layer'); s.value = '{key}'; s.dispatchEvent(new Event('change')); return s.value; }})()"
        ))
    };
    assert_eq!(layer(&mut b, "mean_theta"), "mean_theta");
    let mean = values_from_tiles(&tiles, "mean_theta", zn);
    let (lo, hi) = mean
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let img = b.screenshot();
    let mismatched = cells_off(&img, &plot, zn, |i| viridis((mean[i] - lo) / (hi - lo)));
    assert!(
        mismatched.is_empty(),
        "mean θ cells not in their colour: {mismatched:?}"
    );
    assert_eq!(layer(&mut b, "label"), "label");
    let img = b.screenshot();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("explore.png");
    img.save(&out).unwrap();
    if let Ok(p) = std::env::var("MAGPEND_SCREENSHOT") {
        img.save(&p).unwrap();
    }
    let wrong = cells_off(&img, &plot, zn, |i| label_color(labels[i]));
    assert!(
        wrong.is_empty(),
        "cells not in their palette colour: {wrong:?} (screenshot {})",
        out.display()
    );
    let blue = |p: [u8; 3]| p[2] as i32 > p[0] as i32 + 60 && p[2] as i32 > p[1] as i32 + 60;
    let red = |p: [u8; 3]| p[0] > 150 && p[1] < 110 && p[2] < 110;
    for id in ["theta-plot", "phase-plot", "spectrum-plot"] {
        let rect = b.eval(&format!("explore.rect('{id}')"));
        let n = count(&img, &rect, blue);
        assert!(
            n > 150,
            "{id}: {n} curve pixels (screenshot {})",
            out.display()
        );
    }
    let phase = b.eval("explore.rect('phase-plot')");
    assert!(count(&img, &phase, red) > 20, "no Poincaré points drawn");
    let basins = b.eval("explore.rect('basins-plot')");
    let non_white = count(&img, &basins, |p| p != [255, 255, 255]);
    assert!(non_white > 30_000, "basins panel nearly blank: {non_white}");
    eprintln!(
        "browser test: {:.1} s, screenshot {}",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    drop(b);
    server.shutdown();
}

/// Cells (column, row, got, wanted) of an n×n view whose centre pixel is not `want(cell)`.
fn cells_off(
    img: &image::RgbImage,
    plot: &Value,
    n: usize,
    want: impl Fn(usize) -> [u8; 3],
) -> Vec<(usize, usize, [u8; 3], [u8; 3])> {
    let mut off = Vec::new();
    for r in 0..n {
        for c in 0..n {
            let (x, y) = cell_xy(plot, n, c, r);
            let got = img.get_pixel(x as u32, y as u32).0;
            let w = want(r * n + c);
            if got != w {
                off.push((c, r, got, w));
            }
        }
    }
    off
}

/// One layer's values of an n×n grid assembled from tiles (null as NaN).
fn values_from_tiles(tiles: &[Value], key: &str, n: usize) -> Vec<f64> {
    let mut out = vec![f64::NAN; n * n];
    for t in tiles {
        let g = |k: &str| t[k].as_u64().unwrap() as usize;
        let v = t[key].as_array().unwrap();
        for i in 0..g("nr") {
            for j in 0..g("nc") {
                out[(g("r0") + i) * n + g("c0") + j] =
                    v[i * g("nc") + j].as_f64().unwrap_or(f64::NAN);
            }
        }
    }
    out
}

/// The command the server gives for the latest job's view.
fn latest_view_command(addr: std::net::SocketAddr) -> String {
    get_json(addr, "/api/job")["view_info"]["command"]
        .as_str()
        .unwrap()
        .to_string()
}
