//! Request targets: percent-decoding, the query string as typed parameters, and one-line reasons
//! for everything refused (the body of an HTTP 400).

use crate::job::parse;
use crate::job::AxisSpec;

/// Decodes `%XX` escapes (and `+` as a space when `plus` is set); `None` for a bad escape or
/// bytes that are not UTF-8.
pub fn percent_decode(s: &str, plus: bool) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'%' => {
                let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 3;
            }
            b'+' if plus => {
                out.push(b' ');
                i += 1;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// The parameters of one request, each given at most once and all known to the endpoint.
#[derive(Debug)]
pub struct Query {
    pairs: Vec<(String, String)>,
}

impl Query {
    /// Parses `query` (the part after `?`), refusing names not in `allowed` and repeated names.
    pub fn parse(query: &str, allowed: &[&str]) -> Result<Self, String> {
        let mut pairs: Vec<(String, String)> = Vec::new();
        for part in query.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = part.split_once('=').unwrap_or((part, ""));
            let key = percent_decode(k, true).ok_or_else(|| {
                format!("parameter name '{k}' is not valid percent-encoded UTF-8")
            })?;
            let value = percent_decode(v, true)
                .ok_or_else(|| format!("{key} = '{v}' is not valid percent-encoded UTF-8"))?;
            if !allowed.contains(&key.as_str()) {
                return Err(format!(
                    "unknown parameter '{key}': expected {}",
                    if allowed.is_empty() {
                        "none".to_string()
                    } else {
                        format!("one of {}", allowed.join(", "))
                    }
                ));
            }
            if pairs.iter().any(|(k2, _)| *k2 == key) {
                return Err(format!("parameter '{key}' is given twice"));
            }
            pairs.push((key, value));
        }
        Ok(Query { pairs })
    }

    /// The value of `key`, if given.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Whether `key` is given.
    pub fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    fn typed<T>(
        &self,
        key: &str,
        what: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> Result<Option<T>, String> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => parse(v)
                .map(Some)
                .map_err(|e| format!("{key} = '{v}': {e} ({what})")),
        }
    }

    /// A required value.
    pub fn required<T>(
        &self,
        key: &str,
        what: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> Result<T, String> {
        self.typed(key, what, parse)?
            .ok_or_else(|| format!("parameter '{key}' is missing: expected {what}"))
    }

    /// An optional value.
    pub fn optional<T>(
        &self,
        key: &str,
        what: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> Result<Option<T>, String> {
        self.typed(key, what, parse)
    }
}

/// An axis `MIN:MAX:N`.
pub fn axis(s: &str) -> Result<AxisSpec, String> {
    parse::axis(s)
}

/// A finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    parse::finite(s)
}

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    parse::positive(s)
}

/// `THETA0,OMEGA0`.
pub fn ic(s: &str) -> Result<[f64; 2], String> {
    parse::ic(s)
}

/// A whole number of periods >= 0.
pub fn periods(s: &str) -> Result<u64, String> {
    parse::periods(s)
}

/// A whole number >= 1.
pub fn count(s: &str) -> Result<u64, String> {
    parse::count(s).map(u64::from)
}

/// A whole number >= 0.
pub fn index(s: &str) -> Result<u64, String> {
    s.trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a whole number >= 0"))
}

/// `true`/`false` (or `1`/`0`).
pub fn boolean(s: &str) -> Result<bool, String> {
    match s.trim() {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        _ => Err(format!("'{s}' is not true or false")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_and_refuses() {
        assert_eq!(percent_decode("0.2%3A10%3A48", true).unwrap(), "0.2:10:48");
        assert_eq!(percent_decode("a+b", true).unwrap(), "a b");
        assert_eq!(percent_decode("a+b", false).unwrap(), "a+b");
        assert!(percent_decode("%zz", true).is_none());
        assert!(percent_decode("%4", true).is_none());
        assert!(percent_decode("%ff", true).is_none());
        let q = Query::parse("f=1%3A2%3A3&im=0:1:4", &["f", "im"]).unwrap();
        assert_eq!(q.get("f"), Some("1:2:3"));
        assert!(Query::parse("f=1&f=2", &["f"])
            .unwrap_err()
            .contains("twice"));
        assert!(Query::parse("g=1", &["f"])
            .unwrap_err()
            .contains("unknown parameter 'g'"));
        let e = q.required("im", "MIN:MAX:N in A", count).unwrap_err();
        assert!(e.starts_with("im = '0:1:4'"), "{e}");
        let e = q.required("x", "a number", finite).unwrap_err();
        assert_eq!(e, "parameter 'x' is missing: expected a number");
    }
}
