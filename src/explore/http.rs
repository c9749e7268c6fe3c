//! The explorer's HTTP/1.1 layer, small enough to hold every guarantee itself:
//!
//! - one thread per connection, at most [`MAX_CONNECTIONS`] at once, one request per connection
//!   (`Connection: close`): a slow client holds only its own thread;
//! - every request and answer has a deadline: the head must arrive within [`Settings::timeout`],
//!   an answer of L bytes must be taken within the timeout + L / [`Settings::min_rate`]; a client
//!   slower than that is disconnected (a per-call socket timeout alone does not do: a client that
//!   reads nothing still lets the kernel take a few bytes now and then, which restarts it);
//! - a response body above [`DOWNLOAD_BYTES`] takes one of [`Settings::max_downloads`] download
//!   slots (over that: 503), so clients that do not read large files cannot hold more than that
//!   many threads, always far fewer than the connections allowed;
//! - the request head is read into at most [`MAX_HEAD_BYTES`], and its `Content-Length` is checked
//!   against [`MAX_BODY_BYTES`] before anything else (413, nothing allocated for the body);
//! - a panic in the handler is answered 500 and ends only that request.

use std::collections::HashMap;
use std::io::{self, Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Most bytes of a request line and its headers.
pub const MAX_HEAD_BYTES: usize = 16 * 1024;
/// Most bytes of a request body (the API takes its parameters in the query; a body is read and
/// ignored).
pub const MAX_BODY_BYTES: u64 = 1024;
/// Most connections served at once (one thread each).
pub const MAX_CONNECTIONS: usize = 64;
/// Responses with bodies larger than this take a download slot.
pub const DOWNLOAD_BYTES: u64 = 256 * 1024;

/// The request method, as far as the server cares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// GET (and HEAD, answered without its body).
    Get,
    /// POST.
    Post,
    /// Anything else.
    Other,
}

/// What the handler gets of a request.
#[derive(Clone, Debug)]
pub struct Request {
    /// The method.
    pub method: Method,
    /// The target: path and query, percent-encoded.
    pub url: String,
    /// The `Host` header.
    pub host: Option<String>,
    /// The `Origin` header.
    pub origin: Option<String>,
}

/// A response body.
#[derive(Debug)]
pub enum Body {
    /// Bytes in memory.
    Bytes(Vec<u8>),
    /// A file to send.
    File(PathBuf),
}

/// A response.
#[derive(Debug)]
pub struct Reply {
    /// HTTP status.
    pub status: u16,
    /// `Content-Type`.
    pub content_type: &'static str,
    /// The body.
    pub body: Body,
    /// `Allow`, for 405.
    pub allow: Option<&'static str>,
}

impl Reply {
    /// `body` with `status` and `content_type`.
    pub fn bytes(status: u16, content_type: &'static str, body: impl Into<Vec<u8>>) -> Self {
        Reply {
            status,
            content_type,
            body: Body::Bytes(body.into()),
            allow: None,
        }
    }

    /// A JSON document, 200.
    pub fn json(v: &serde_json::Value) -> Self {
        Self::bytes(200, "application/json", v.to_string())
    }

    /// A refusal: `status` with a one-line reason.
    pub fn refuse(status: u16, reason: impl AsRef<str>) -> Self {
        let line = reason.as_ref().replace(['\n', '\r'], " ");
        Self::bytes(status, "text/plain; charset=utf-8", line + "\n")
    }
}

/// How the connections are served.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Time a client has to send its request head, and to take an answer on top of the time
    /// its size takes at `min_rate`.
    pub timeout: Duration,
    /// Slowest rate a client may take an answer at, bytes/s.
    pub min_rate: u64,
    /// Most responses over [`DOWNLOAD_BYTES`] in flight at once.
    pub max_downloads: usize,
}

/// A point in time by which a read or write must be done.
struct Deadline(Instant);

impl Deadline {
    fn after(d: Duration) -> Self {
        Deadline(Instant::now() + d)
    }

    /// Time left (never zero), or `TimedOut`.
    fn left(&self) -> io::Result<Duration> {
        let left = self.0.saturating_duration_since(Instant::now());
        if left.is_zero() {
            Err(io::ErrorKind::TimedOut.into())
        } else {
            Ok(left)
        }
    }
}

/// Reads into `buf` before `deadline`.
fn read_by(stream: &mut TcpStream, buf: &mut [u8], deadline: &Deadline) -> io::Result<usize> {
    stream.set_read_timeout(Some(deadline.left()?))?;
    stream.read(buf)
}

/// Writes all of `bytes` before `deadline`.
fn write_by(stream: &mut TcpStream, mut bytes: &[u8], deadline: &Deadline) -> io::Result<()> {
    while !bytes.is_empty() {
        stream.set_write_timeout(Some(deadline.left()?))?;
        match stream.write(bytes) {
            Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
            Ok(n) => bytes = &bytes[n..],
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Serves `listener` with `handler` until `stop` is set; then closes every open connection and
/// returns once their threads have ended.
pub fn serve<H>(listener: &TcpListener, settings: Settings, stop: &AtomicBool, handler: &H)
where
    H: Fn(&Request) -> Reply + Sync,
{
    if listener.set_nonblocking(true).is_err() {
        return;
    }
    let open = Open::default();
    let downloads = AtomicUsize::new(0);
    std::thread::scope(|s| {
        while !stop.load(Ordering::SeqCst) {
            if !readable(listener, Duration::from_millis(100)) {
                continue;
            }
            let stream = match listener.accept() {
                Ok((stream, _)) => stream,
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => continue,
                // Out of descriptors or the like: wait for connections to close.
                Err(_) => {
                    std::thread::sleep(Duration::from_millis(20));
                    continue;
                }
            };
            let Some(ticket) = open.enter(&stream) else {
                busy(stream);
                continue;
            };
            let downloads = &downloads;
            // The ticket leaves the open set when the thread ends, however it ends (or when it
            // cannot be started); nothing a connection does reaches the scope as a panic.
            let _ = std::thread::Builder::new()
                .name("magpend-explore-http".into())
                .spawn_scoped(s, move || {
                    let _ticket = ticket;
                    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        connection(stream, settings, downloads, handler)
                    }));
                });
        }
        open.close_all();
    });
}

/// Whether `listener` has a connection waiting, within `timeout`.
fn readable(listener: &TcpListener, timeout: Duration) -> bool {
    use std::os::fd::AsRawFd;
    let mut fd = libc::pollfd {
        fd: listener.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ms = timeout.as_millis().min(i32::MAX as u128) as libc::c_int;
    // SAFETY: `fd` is one valid pollfd for the duration of the call.
    unsafe { libc::poll(&mut fd, 1, ms) > 0 }
}

/// The open connections (clones of their sockets, to close them all on stop).
#[derive(Default)]
struct Open {
    inner: Mutex<(u64, HashMap<u64, TcpStream>)>,
}

/// A connection's place in [`Open`], given back when dropped.
struct Ticket<'a>(&'a Open, u64);

impl Drop for Ticket<'_> {
    fn drop(&mut self) {
        let mut g = self.0.inner.lock().unwrap_or_else(|p| p.into_inner());
        g.1.remove(&self.1);
    }
}

impl Open {
    /// Registers `stream`; `None` when [`MAX_CONNECTIONS`] are open.
    fn enter(&self, stream: &TcpStream) -> Option<Ticket<'_>> {
        let mut g = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        if g.1.len() >= MAX_CONNECTIONS {
            return None;
        }
        let clone = stream.try_clone().ok()?;
        g.0 += 1;
        let ticket = g.0;
        g.1.insert(ticket, clone);
        Some(Ticket(self, ticket))
    }

    /// Shuts every open socket down, so that their threads' reads and writes end now.
    fn close_all(&self) {
        let g = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        for s in g.1.values() {
            let _ = s.shutdown(Shutdown::Both);
        }
    }
}

/// Answers a connection over the limit with 503 (best effort: it gets no thread).
fn busy(mut stream: TcpStream) {
    let reply = Reply::refuse(
        503,
        format!("{MAX_CONNECTIONS} connections are open: retry in a moment"),
    );
    let settings = Settings {
        timeout: Duration::from_millis(100),
        min_rate: 1,
        max_downloads: 0,
    };
    let _ = stream
        .set_nonblocking(false)
        .and_then(|()| write_reply(&mut stream, reply, false, settings, None));
}

/// One connection: one request read, answered and closed.
fn connection<H>(mut stream: TcpStream, settings: Settings, downloads: &AtomicUsize, handler: &H)
where
    H: Fn(&Request) -> Reply + Sync,
{
    if stream.set_nonblocking(false).is_err() {
        return;
    }
    let _ = stream.set_nodelay(true);
    let (reply, head_only) = match read_request(&mut stream, &Deadline::after(settings.timeout)) {
        Ok((req, head_only)) => {
            let reply = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| handler(&req)))
                .unwrap_or_else(|_| {
                    Reply::refuse(500, "internal error (a bug in magpend explore)")
                });
            (reply, head_only)
        }
        Err(Unread::Refused(reply)) => (reply, false),
        Err(Unread::Gone) => return,
    };
    // An error here is the client gone or too slow: nothing to do but close.
    let _ = write_reply(&mut stream, reply, head_only, settings, Some(downloads));
    linger(stream);
}

/// Closes after the answer: stops sending, then takes (a bounded amount of) what the client still
/// sends, so that closing with unread bytes does not reset the connection before the client has
/// read the answer.
fn linger(mut stream: TcpStream) {
    let _ = stream.shutdown(Shutdown::Write);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(500)));
    let mut buf = [0u8; 4096];
    let mut left = 64 * 1024usize;
    while left > 0 {
        match stream.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => left = left.saturating_sub(n),
        }
    }
}

/// Why no request came out of a connection.
enum Unread {
    /// The client sent something this server refuses: answer this.
    Refused(Reply),
    /// The client went away or sent nothing in time: close.
    Gone,
}

impl From<Reply> for Unread {
    fn from(r: Reply) -> Self {
        Unread::Refused(r)
    }
}

/// Reads one request: the head into at most [`MAX_HEAD_BYTES`], the body length checked first,
/// then the request line and headers; the body (at most [`MAX_BODY_BYTES`]) is read and dropped.
/// Returns the request and whether it is a HEAD. All of it must arrive before `deadline`.
fn read_request(stream: &mut TcpStream, deadline: &Deadline) -> Result<(Request, bool), Unread> {
    let mut buf = Vec::with_capacity(4096);
    let mut chunk = [0u8; 4096];
    let end = loop {
        if let Some(at) = find_blank_line(&buf) {
            break at;
        }
        if buf.len() >= MAX_HEAD_BYTES {
            return Err(Reply::refuse(
                431,
                format!("the request head is over {MAX_HEAD_BYTES} bytes"),
            )
            .into());
        }
        let room = (MAX_HEAD_BYTES + 4 - buf.len()).min(chunk.len());
        match read_by(stream, &mut chunk[..room], deadline) {
            Ok(0) | Err(_) => return Err(Unread::Gone),
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
        }
    };
    let text = String::from_utf8_lossy(&buf[..end.start]);
    let head = Head::parse(&text);
    let mut body_left = head
        .body_length()?
        .saturating_sub((buf.len() - end.end) as u64);
    let (req, head_only, expects_continue) = head.request()?;
    if expects_continue && body_left > 0 {
        write_by(stream, b"HTTP/1.1 100 Continue\r\n\r\n", deadline).map_err(|_| Unread::Gone)?;
    }
    while body_left > 0 {
        let want = (body_left as usize).min(chunk.len());
        match read_by(stream, &mut chunk[..want], deadline) {
            Ok(0) | Err(_) => return Err(Unread::Gone),
            Ok(n) => body_left -= n as u64,
        }
    }
    Ok((req, head_only))
}

/// Where the head ends: the blank line (`\r\n\r\n`, or `\n\n`) and the first byte after it.
fn find_blank_line(buf: &[u8]) -> Option<std::ops::Range<usize>> {
    let crlf = buf
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .map(|p| p..p + 4);
    let lf = buf.windows(2).position(|w| w == b"\n\n").map(|p| p..p + 2);
    match (crlf, lf) {
        (Some(a), Some(b)) => Some(if a.start < b.start { a } else { b }),
        (a, b) => a.or(b),
    }
}

/// A request head: its first line and its header lines.
struct Head<'a> {
    line: &'a str,
    headers: Vec<&'a str>,
}

impl<'a> Head<'a> {
    fn parse(text: &'a str) -> Self {
        let mut lines = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l));
        let line = lines.next().unwrap_or("");
        Head {
            line,
            headers: lines.collect(),
        }
    }

    /// Every value of header `name` (case-insensitive), trimmed.
    fn values(&self, name: &str) -> Vec<&'a str> {
        self.headers
            .iter()
            .filter_map(|h| h.split_once(':'))
            .filter(|(n, _)| n.trim().eq_ignore_ascii_case(name))
            .map(|(_, v)| v.trim())
            .collect()
    }

    /// The one value of header `name`, if given; two different values are refused.
    fn value(&self, name: &str) -> Result<Option<&'a str>, Reply> {
        let v = self.values(name);
        match v.split_first() {
            None => Ok(None),
            Some((first, rest)) if rest.iter().all(|r| r == first) => Ok(Some(first)),
            Some(_) => Err(Reply::refuse(
                400,
                format!("{name} is given twice with different values: expected one"),
            )),
        }
    }

    /// The body's length, checked against [`MAX_BODY_BYTES`] (any number of digits: nothing is
    /// allocated for it).
    fn body_length(&self) -> Result<u64, Reply> {
        if let Some(te) = self.value("Transfer-Encoding")? {
            return Err(Reply::refuse(
                411,
                format!("Transfer-Encoding '{te}' is not accepted: send Content-Length (at most {MAX_BODY_BYTES} bytes)"),
            ));
        }
        let Some(v) = self.value("Content-Length")? else {
            return Ok(0);
        };
        if v.is_empty() || !v.bytes().all(|b| b.is_ascii_digit()) {
            return Err(Reply::refuse(
                400,
                format!(
                    "Content-Length '{}' is not a whole number of bytes",
                    shorten(v)
                ),
            ));
        }
        match v.parse::<u64>() {
            Ok(n) if n <= MAX_BODY_BYTES => Ok(n),
            _ => Err(Reply::refuse(
                413,
                format!(
                    "Content-Length {} is above this server's limit of {MAX_BODY_BYTES} bytes (its API takes no request body)",
                    shorten(v)
                ),
            )),
        }
    }

    /// The request (and whether it is a HEAD, and whether it expects `100 Continue`).
    fn request(&self) -> Result<(Request, bool, bool), Reply> {
        let mut parts = self.line.split(' ');
        let (Some(method), Some(target), Some(version), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(Reply::refuse(
                400,
                format!(
                    "request line '{}' is not METHOD TARGET HTTP/1.x",
                    shorten(self.line)
                ),
            ));
        };
        if !version.starts_with("HTTP/1.") || target.is_empty() {
            return Err(Reply::refuse(
                400,
                format!(
                    "request line '{}' is not METHOD TARGET HTTP/1.x",
                    shorten(self.line)
                ),
            ));
        }
        if let Some(bad) = self.headers.iter().find(|h| !h.contains(':')) {
            return Err(Reply::refuse(
                400,
                format!("header line '{}' has no ':'", shorten(bad)),
            ));
        }
        let expects_continue = match self.value("Expect")? {
            None => false,
            Some(v) if v.eq_ignore_ascii_case("100-continue") => true,
            Some(v) => {
                return Err(Reply::refuse(
                    417,
                    format!("Expect '{}' is not supported", shorten(v)),
                ))
            }
        };
        let req = Request {
            method: match method {
                "GET" | "HEAD" => Method::Get,
                "POST" => Method::Post,
                _ => Method::Other,
            },
            url: target.to_string(),
            host: self.value("Host")?.map(str::to_string),
            origin: self.value("Origin")?.map(str::to_string),
        };
        Ok((req, method == "HEAD", expects_continue))
    }
}

/// `s`, cut to 100 characters for a message.
fn shorten(s: &str) -> String {
    match s.char_indices().nth(100) {
        Some((at, _)) => format!("{}...", &s[..at]),
        None => s.to_string(),
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        100 => "Continue",
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        410 => "Gone",
        411 => "Length Required",
        413 => "Content Too Large",
        417 => "Expectation Failed",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "Status",
    }
}

/// A download slot, given back when dropped.
struct Slot<'a>(&'a AtomicUsize);

impl<'a> Slot<'a> {
    fn take(count: &'a AtomicUsize, max: usize) -> Option<Self> {
        count
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                (n < max).then_some(n + 1)
            })
            .ok()
            .map(|_| Slot(count))
    }
}

impl Drop for Slot<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Writes `reply` (its body unless `head_only`) within the time [`Settings`] allow for its size;
/// a body over [`DOWNLOAD_BYTES`] first takes a download slot of `downloads` (none free: 503
/// instead).
fn write_reply(
    stream: &mut TcpStream,
    reply: Reply,
    head_only: bool,
    settings: Settings,
    downloads: Option<&AtomicUsize>,
) -> io::Result<()> {
    let (status, content_type, allow) = (reply.status, reply.content_type, reply.allow);
    let (len, body): (u64, Box<dyn Read>) = match reply.body {
        Body::Bytes(b) => (b.len() as u64, Box::new(io::Cursor::new(b))),
        Body::File(path) => match std::fs::File::open(&path).and_then(|f| Ok((f.metadata()?, f))) {
            Ok((meta, file)) => (meta.len(), Box::new(file)),
            Err(e) => {
                let r = Reply::refuse(500, format!("cannot read {}: {e}", path.display()));
                return write_reply(stream, r, head_only, settings, None);
            }
        },
    };
    let sent = if head_only { 0 } else { len };
    let _slot = match downloads {
        Some(count) if sent > DOWNLOAD_BYTES => match Slot::take(count, settings.max_downloads) {
            Some(slot) => Some(slot),
            None => {
                let r = Reply::refuse(
                    503,
                    format!(
                        "{} downloads are in progress, the most this server sends at once: retry when one has finished",
                        settings.max_downloads
                    ),
                );
                return write_reply(stream, r, head_only, settings, None);
            }
        },
        _ => None,
    };
    let deadline = Deadline::after(
        settings
            .timeout
            .saturating_add(Duration::from_secs(sent / settings.min_rate.max(1))),
    );
    let mut head = format!(
        "HTTP/1.1 {status} {}\r\nContent-Type: {content_type}\r\nContent-Length: {len}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n",
        reason(status)
    );
    if let Some(a) = allow {
        head.push_str(&format!("Allow: {a}\r\n"));
    }
    if status == 503 {
        head.push_str("Retry-After: 1\r\n");
    }
    head.push_str("\r\n");
    write_by(stream, head.as_bytes(), &deadline)?;
    let mut body = body.take(sent);
    let mut chunk = vec![0u8; 64 * 1024];
    loop {
        match body.read(&mut chunk) {
            Ok(0) => return Ok(()),
            Ok(n) => write_by(stream, &chunk[..n], &deadline)?,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::SocketAddr;

    /// Sends `head` and the blank line; returns the status and body of the answer.
    fn ask(addr: SocketAddr, head: &str) -> (u16, String) {
        let mut s = TcpStream::connect(addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        // A connection closed without an answer reads as status 0.
        write!(s, "{head}\r\n\r\n").unwrap();
        let mut text = String::new();
        let _ = s.read_to_string(&mut text);
        let status = text
            .split(' ')
            .nth(1)
            .and_then(|c| c.parse().ok())
            .unwrap_or(0);
        let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b);
        (status, body.to_string())
    }

    /// A server on a free loopback port answering with `handler` while `test` runs.
    fn with_server(handler: impl Fn(&Request) -> Reply + Sync, test: impl FnOnce(SocketAddr)) {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let stop = AtomicBool::new(false);
        let settings = Settings {
            timeout: Duration::from_secs(5),
            min_rate: 1 << 20,
            max_downloads: 2,
        };
        std::thread::scope(|s| {
            s.spawn(|| serve(&listener, settings, &stop, &handler));
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| test(addr)));
            stop.store(true, Ordering::SeqCst);
            if let Err(p) = outcome {
                std::panic::resume_unwind(p);
            }
        });
    }

    #[test]
    fn a_panicking_handler_is_answered_500_and_the_server_goes_on() {
        let handler = |r: &Request| {
            if r.url == "/panic" {
                panic!("a handler bug");
            }
            Reply::bytes(200, "text/plain", "ok")
        };
        with_server(handler, |addr| {
            // More panics than any pool of workers would have, each answered, then normal service.
            for _ in 0..2 * MAX_CONNECTIONS {
                let (status, body) = ask(addr, "GET /panic HTTP/1.1\r\nHost: x");
                assert_eq!(status, 500);
                assert_eq!(body, "internal error (a bug in magpend explore)\n");
            }
            assert_eq!(ask(addr, "GET / HTTP/1.1\r\nHost: x"), (200, "ok".into()));
        });
    }

    #[test]
    fn heads_are_parsed_with_their_limits() {
        with_server(
            |r| Reply::bytes(200, "text/plain", format!("{:?} {}", r.method, r.url)),
            |addr| {
                assert_eq!(ask(addr, "HEAD /a HTTP/1.1").0, 200);
                assert_eq!(ask(addr, "HEAD /a HTTP/1.1").1, "");
                assert_eq!(ask(addr, "GET /a?b=c HTTP/1.0").1, "Get /a?b=c");
                assert_eq!(ask(addr, "DELETE /a HTTP/1.1").1, "Other /a");
                let (s, b) = ask(addr, "GET /a");
                assert_eq!(
                    (s, b.as_str()),
                    (400, "request line 'GET /a' is not METHOD TARGET HTTP/1.x\n")
                );
                let (s, b) = ask(addr, "GET /a HTTP/1.1\r\nno colon");
                assert_eq!(
                    (s, b.as_str()),
                    (400, "header line 'no colon' has no ':'\n")
                );
                let (s, _) = ask(addr, "GET /a HTTP/1.1\r\nHost: a\r\nHost: b");
                assert_eq!(s, 400);
                let (s, b) = ask(addr, "POST /a HTTP/1.1\r\nContent-Length: 1025");
                assert_eq!(s, 413, "{b}");
                let (s, b) = ask(addr, "POST /a HTTP/1.1\r\nContent-Length: 12ab");
                assert_eq!(
                    (s, b.as_str()),
                    (
                        400,
                        "Content-Length '12ab' is not a whole number of bytes\n"
                    )
                );
                let (s, _) = ask(addr, "POST /a HTTP/1.1\r\nTransfer-Encoding: chunked");
                assert_eq!(s, 411);
                let (s, _) = ask(addr, "POST /a HTTP/1.1\r\nExpect: magic");
                assert_eq!(s, 417);
                let long = format!("GET /{} HTTP/1.1", "a".repeat(MAX_HEAD_BYTES));
                assert_eq!(ask(addr, &long).0, 431);
                // A small body is read and ignored.
                let (s, b) = ask(addr, "POST /p HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc");
                assert_eq!((s, b.as_str()), (200, "Post /p"));
            },
        );
    }
}
