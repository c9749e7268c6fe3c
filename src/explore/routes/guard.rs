//! Which requests are served at all: bound to a loopback address, only those for a loopback host
//! name (so that a web page elsewhere cannot reach the server through DNS rebinding), and POSTs
//! only from the server's own pages.

use super::Refusal;
use crate::explore::http::Request;
use crate::explore::server::State;
use std::net::IpAddr;

/// Refuses a `Host` that is not a loopback name when the server listens on loopback.
pub fn check_host(state: &State, req: &Request) -> Result<(), Refusal> {
    match req.host.as_deref() {
        Some(host) if state.loopback && !is_loopback_host(host) => Err(Refusal(
            403,
            format!("Host '{host}' refused: this server answers requests for localhost only (start it with --bind to serve others)"),
        )),
        _ => Ok(()),
    }
}

/// Whether a `Host` value (`name`, `name:port`, `[v6]` or `[v6]:port`) names this machine's
/// loopback: `localhost`, `127.x.x.x` or `::1`. Anything after the name other than a port,
/// such as `[::1].evil.com` or `127.0.0.1.evil.com`, is not.
pub fn is_loopback_host(host: &str) -> bool {
    let (name, port) = match host.strip_prefix('[') {
        Some(rest) => match rest.split_once(']') {
            Some((v6, after)) => match after.strip_prefix(':') {
                Some(port) => (v6, port),
                None if after.is_empty() => (v6, ""),
                None => return false,
            },
            None => return false,
        },
        None => match host.split_once(':') {
            Some((name, port)) => (name, port),
            None => (host, ""),
        },
    };
    if !port.bytes().all(|b| b.is_ascii_digit()) {
        return false;
    }
    if host.starts_with('[') {
        // Only an IPv6 address goes in brackets.
        return name
            .parse::<std::net::Ipv6Addr>()
            .is_ok_and(|ip| ip.is_loopback());
    }
    name.eq_ignore_ascii_case("localhost")
        || name
            .parse::<std::net::Ipv4Addr>()
            .is_ok_and(|ip| IpAddr::V4(ip).is_loopback())
}

/// A POST from a page must come from the server's own pages.
pub fn check_origin(req: &Request) -> Result<(), Refusal> {
    match (&req.origin, &req.host) {
        (None, _) => Ok(()),
        (Some(o), Some(h)) if *o == format!("http://{h}") => Ok(()),
        (Some(o), _) => Err(Refusal(
            403,
            format!("cross-origin request from '{o}' refused"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::is_loopback_host;

    #[test]
    fn loopback_hosts_are_told_from_others() {
        for ok in [
            "localhost",
            "LocalHost:8765",
            "localhost:",
            "127.0.0.1",
            "127.0.0.1:8765",
            "127.1.2.3:80",
            "[::1]",
            "[::1]:8765",
            "[0:0:0:0:0:0:0:1]:1",
        ] {
            assert!(is_loopback_host(ok), "{ok}");
        }
        for refused in [
            "[::1].evil.com",
            "[::1].evil.com:8765",
            "[::1]evil",
            "[::1]:80x",
            "[::1]:80:81",
            "[::1",
            "::1",
            "::1:8765",
            "[127.0.0.1]",
            "[::2]",
            "[::ffff:127.0.0.1]",
            "localhost.evil.com",
            "127.0.0.1.evil.com",
            "127.0.0.1:8765:80",
            "127.0.0.1:abc",
            "127.1",
            "evil.example:8765",
            "10.0.0.1",
            "",
        ] {
            assert!(!is_loopback_host(refused), "{refused}");
        }
    }
}
