//! What the `explore` tests share: a server on a small quick map, a raw HTTP client (raw, so that
//! traversal attempts reach the server unnormalised), job polling and shell-word splitting.
#![allow(dead_code)]

use magpend::engine::cpu::Precision;
use magpend::engine::select::{Backend, EngineChoice};
use magpend::explore::{self, Base, Config, Limits, Running};
use magpend::job::{AxisSpec, Plan, Transient};
use magpend::model::{CurrentKind, Params, TorqueModel};
use magpend::products::map::MapSpec;
use serde_json::Value;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::{Duration, Instant};

/// The quick plan of the tests: 10 periods of transient, 20 sampled.
pub fn quick_plan() -> Plan {
    Plan {
        transient: Transient::Fixed { periods: 10 },
        samples: 20,
        ..Plan::default()
    }
}

/// A 16×16 map over the paper's period-1/period-2 bands, f 1.2–3.6 Hz, I_m 1–5 A.
pub fn quick_spec() -> MapSpec {
    MapSpec {
        params: Params::paper(),
        model: TorqueModel::Charges,
        current: CurrentKind::Sine,
        duty: 0.5,
        f: AxisSpec {
            min: 1.2,
            max: 3.6,
            n: 16,
        },
        im: AxisSpec {
            min: 1.0,
            max: 5.0,
            n: 16,
        },
        ic: [0.1, 0.0],
        ensemble: Default::default(),
    }
}

/// The CPU f64 engine.
pub fn cpu_engine() -> EngineChoice {
    EngineChoice {
        backend: Backend::Cpu,
        precision: Precision::F64,
        threads: None,
        adapter: None,
    }
}

/// A server on 127.0.0.1 (any free port) computing `base` with the CPU f64 engine.
pub fn server_with(cache: &Path, base: Base, limits: Limits) -> Running {
    explore::start(Config {
        bind: "127.0.0.1:0".parse().unwrap(),
        cache: Some(cache.to_path_buf()),
        base,
        engine: cpu_engine(),
        limits,
    })
    .expect("server starts")
}

/// A server computing the quick 16×16 map.
pub fn quick_server(cache: &Path) -> Running {
    server_with(
        cache,
        Base::Compute {
            spec: Box::new(quick_spec()),
            plan: quick_plan(),
        },
        Limits::default(),
    )
}

/// An HTTP response.
#[derive(Debug)]
pub struct Response {
    /// Status code.
    pub status: u16,
    /// Header lines, `name: value`, names lowercased.
    pub headers: Vec<(String, String)>,
    /// The body.
    pub body: Vec<u8>,
}

impl Response {
    /// The body as text.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    /// The body as JSON.
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text()))
    }

    /// A header's value.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Sends `head` (request line and headers, without the blank line) and reads the whole answer.
pub fn raw(addr: SocketAddr, head: &str) -> Response {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    write!(s, "{head}\r\nConnection: close\r\n\r\n").unwrap();
    let mut bytes = Vec::new();
    s.read_to_end(&mut bytes).unwrap();
    let split = bytes
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a header block");
    let head = String::from_utf8_lossy(&bytes[..split]).into_owned();
    let mut lines = head.lines();
    let status = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(n, v)| (n.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect::<Vec<_>>();
    let mut body = bytes[split + 4..].to_vec();
    let chunked = headers
        .iter()
        .any(|(n, v)| n == "transfer-encoding" && v.contains("chunked"));
    if chunked {
        body = dechunk(&body);
    }
    Response {
        status,
        headers,
        body,
    }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let eol = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let size =
            usize::from_str_radix(std::str::from_utf8(&b[..eol]).unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + size]);
        b = &b[eol + 2 + size + 2..];
    }
}

/// `METHOD target` with a loopback Host header.
pub fn request(addr: SocketAddr, method: &str, target: &str) -> Response {
    raw(
        addr,
        &format!(
            "{method} {target} HTTP/1.1\r\nHost: 127.0.0.1:{}",
            addr.port()
        ),
    )
}

/// GET `target`.
pub fn get(addr: SocketAddr, target: &str) -> Response {
    request(addr, "GET", target)
}

/// POST `target` (no body).
pub fn post(addr: SocketAddr, target: &str) -> Response {
    raw(
        addr,
        &format!(
            "POST {target} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Length: 0",
            addr.port()
        ),
    )
}

/// GET `target`, expecting 200 and JSON.
pub fn get_json(addr: SocketAddr, target: &str) -> Value {
    let r = get(addr, target);
    assert_eq!(r.status, 200, "GET {target}: {}", r.text());
    r.json()
}

/// POST `target`, expecting 200 and JSON.
pub fn post_json(addr: SocketAddr, target: &str) -> Value {
    let r = post(addr, target);
    assert_eq!(r.status, 200, "POST {target}: {}", r.text());
    r.json()
}

/// Polls `/api/tiles` of job `job` until it is final; returns its final status and every tile.
pub fn wait_job(addr: SocketAddr, job: u64) -> (Value, Vec<Value>) {
    let deadline = Instant::now() + Duration::from_secs(240);
    let mut tiles = Vec::new();
    loop {
        let r = get_json(addr, &format!("/api/tiles?job={job}&since={}", tiles.len()));
        tiles.extend(r["tiles"].as_array().unwrap().iter().cloned());
        let state = r["status"]["state"].as_str().unwrap().to_string();
        if ["done", "cancelled", "failed"].contains(&state.as_str()) {
            assert_ne!(state, "failed", "job {job} failed: {}", r["status"]);
            return (r["status"].clone(), tiles);
        }
        assert!(
            Instant::now() < deadline,
            "job {job} did not finish: {}",
            r["status"]
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The grid's labels assembled from tiles (row-major, `rows × cols`), every cell exactly once.
pub fn labels_from_tiles(tiles: &[Value], rows: usize, cols: usize) -> Vec<i8> {
    let mut out = vec![None; rows * cols];
    for t in tiles {
        let (r0, c0, nr, nc) = (
            t["r0"].as_u64().unwrap() as usize,
            t["c0"].as_u64().unwrap() as usize,
            t["nr"].as_u64().unwrap() as usize,
            t["nc"].as_u64().unwrap() as usize,
        );
        let label = t["label"].as_array().unwrap();
        assert_eq!(label.len(), nr * nc);
        for i in 0..nr {
            for j in 0..nc {
                let cell = &mut out[(r0 + i) * cols + c0 + j];
                assert!(cell.is_none(), "cell ({}, {}) sent twice", r0 + i, c0 + j);
                *cell = Some(label[i * nc + j].as_i64().unwrap() as i8);
            }
        }
    }
    out.into_iter()
        .map(|l| l.expect("every cell sent"))
        .collect()
}

/// Splits a command line into words (unquoted words and single-quoted strings, as
/// `magpend::explore::command::quote` writes them).
pub fn shell_words(line: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut cur = String::new();
    let mut in_word = false;
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                in_word = true;
                for q in chars.by_ref() {
                    if q == '\'' {
                        break;
                    }
                    cur.push(q);
                }
            }
            '\\' => {
                in_word = true;
                if let Some(n) = chars.next() {
                    cur.push(n);
                }
            }
            ' ' => {
                if in_word {
                    words.push(std::mem::take(&mut cur));
                    in_word = false;
                }
            }
            c => {
                in_word = true;
                cur.push(c);
            }
        }
    }
    if in_word {
        words.push(cur);
    }
    words
}

/// `words` with the value after `--out` replaced by `out`.
pub fn with_out(mut words: Vec<String>, out: &Path) -> Vec<String> {
    let i = words
        .iter()
        .position(|w| w == "--out")
        .expect("--out in the command");
    words[i + 1] = out.display().to_string();
    words
}
