//! Short text for messages: long values cut, numbers written compactly.

/// `s` cut to at most `max` characters, saying how many were left out.
pub fn truncate(s: &str, max: usize) -> String {
    let count = s.chars().count();
    if count <= max {
        return s.to_string();
    }
    let head: String = s.chars().take(max).collect();
    format!("{head}... ({} more characters)", count - max)
}

/// An error line with every word longer than 200 characters cut (a huge argument is not echoed
/// back in full).
pub fn shorten_words(line: &str) -> String {
    line.split(' ')
        .map(|w| truncate(w, 200))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A number in at most a dozen or so characters: plain in [1e-4, 1e6), else in exponent form
/// (`1e308`, not 309 digits).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        let plain = format!("{v}");
        if plain.len() <= 16 {
            return plain;
        }
        return format!("{v:.6}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string();
    }
    let e = format!("{v:e}");
    match e.split_once('e') {
        Some((m, x)) if m.len() > 8 => format!("{:.5}e{x}", m.parse::<f64>().unwrap_or(v)),
        _ => e,
    }
}

/// An error and its causes on one line, `a: b: c`, leaving out a cause whose text the line
/// already ends with (an error that prints its source and also reports it as its cause).
pub fn error_chain<'a>(
    chain: impl Iterator<Item = &'a (dyn std::error::Error + 'static)>,
) -> String {
    let mut line = String::new();
    for cause in chain {
        let text = cause.to_string();
        if line.is_empty() {
            line = text;
        } else if !line.ends_with(&text) {
            line = format!("{line}: {text}");
        }
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_text_is_cut_and_numbers_are_short() {
        assert_eq!(truncate("abc", 5), "abc");
        assert_eq!(truncate("abcdefgh", 3), "abc... (5 more characters)");
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-2.5e-9), "-2.5e-9");
        assert_eq!(num(3.2), "3.2");
        assert_eq!(num(f64::INFINITY), "inf");
        assert!(num(1.0 / 3.0).len() <= 16);
        // Long decimals are cut at 6 places without a dangling point: 0.5/0.01 is 50.00000000000001.
        assert_eq!(num(0.5 / 0.01), "50");
        assert!(
            num(123_456_789.123_456_78).len() <= 14,
            "{}",
            num(123_456_789.123_456_78)
        );
    }

    /// An error that prints its source and also reports it as its cause (as `ParamError::Read`
    /// does).
    #[derive(Debug)]
    struct Read(std::io::Error);

    impl std::fmt::Display for Read {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "cannot read parameter file x: {}", self.0)
        }
    }

    impl std::error::Error for Read {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn a_cause_already_printed_is_not_repeated() {
        let read = Read(std::io::Error::from_raw_os_error(21));
        let e = anyhow::Error::new(read).context("loading");
        assert_eq!(format!("{e:#}").matches("os error 21").count(), 2);
        let line = error_chain(e.chain());
        assert_eq!(line.matches("os error 21").count(), 1, "{line}");
        assert!(
            line.starts_with("loading: cannot read parameter file x: "),
            "{line}"
        );
    }
}
