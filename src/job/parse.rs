//! Value parsers shared by the command line, the explorer's queries and the Python bindings: each
//! turns text into a value or rejects it with a message naming the value and what is accepted
//! (no clap here; the CLI wraps these in its value parsers).

pub use crate::job::{AxisSpec, PointRange};
use crate::text::num;

/// A finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{s} is not finite: expected a finite number"))
    }
}

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} is out of range: expected a finite number > 0"))
    }
}

/// A duty cycle in the open interval (0, 1).
pub fn duty(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(format!(
            "duty {s} is out of range: expected a fraction in (0, 1)"
        ))
    }
}

/// A whole number of periods >= 0.
pub fn periods(s: &str) -> Result<u64, String> {
    let t = s.trim();
    if t.starts_with('-') {
        return Err(format!(
            "{s} is negative: expected a whole number of periods >= 0"
        ));
    }
    t.parse()
        .map_err(|_| format!("'{s}' is not a whole number of periods >= 0"))
}

/// A count >= 1.
pub fn count(s: &str) -> Result<u32, String> {
    let t = s.trim();
    match t.parse::<u32>() {
        Ok(v) if v >= 1 => Ok(v),
        Ok(_) => Err(format!("'{s}' is not a whole number >= 1")),
        _ if t.parse::<u64>().is_ok() || t.parse::<u128>().is_ok() => Err(format!(
            "{s} is too large: expected a whole number from 1 to {}",
            u32::MAX
        )),
        _ => Err(format!("'{s}' is not a whole number >= 1")),
    }
}

/// A whole number >= 1 that may be written as a float (`1e13`), up to 2^64 - 1.
pub fn big_count(s: &str) -> Result<u64, String> {
    let t = s.trim();
    if let Ok(v) = t.parse::<u64>() {
        if v >= 1 {
            return Ok(v);
        }
    }
    match t.parse::<f64>() {
        Ok(v) if v >= 1.0 && v.fract() == 0.0 && v < 1.8446744073709552e19 => Ok(v as u64),
        _ => Err(format!(
            "'{}' is not a whole number from 1 to {}",
            crate::text::truncate(s, 40),
            u64::MAX
        )),
    }
}

/// A comma-separated list `V1,V2,...`, each value read by `value` (e.g. [`positive`]).
pub fn list(s: &str, value: impl Fn(&str) -> Result<f64, String>) -> Result<Vec<f64>, String> {
    s.split(',').map(value).collect()
}

/// An initial condition `THETA0,OMEGA0` (rad, rad/s).
pub fn ic(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 2 {
        return Err(format!(
            "'{s}' is not THETA0,OMEGA0 (two numbers, rad and rad/s, e.g. -0.3,0.5)"
        ));
    }
    let part = |p: &str| finite(p).map_err(|e| format!("{e} in '{s}'"));
    Ok([part(parts[0])?, part(parts[1])?])
}

/// Parses `MIN:MAX:N` with MIN < MAX and N >= 1.
pub fn axis(s: &str) -> Result<AxisSpec, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("'{s}' is not MIN:MAX:N (e.g. 0.2:10:256)"));
    }
    let part = |p: &str| finite(p).map_err(|e| format!("{e} in '{s}'"));
    let (min, max) = (part(parts[0])?, part(parts[1])?);
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| format!("N = '{}' in '{s}' is not a whole number >= 1", parts[2]))?;
    if n == 0 {
        return Err(format!("N = 0 in '{s}': expected at least 1 cell"));
    }
    if min >= max {
        return Err(format!(
            "MIN = {} is not below MAX = {} in '{s}'",
            num(min),
            num(max)
        ));
    }
    span(min, max, s)?;
    Ok(AxisSpec { min, max, n })
}

/// Most points of a `MIN:MAX:N` range (their values are held in memory before any cost check).
pub const MAX_POINTS: usize = 1_000_000;

/// Parses `MIN:MAX:N` with MIN < MAX and N >= 2 points, ends included.
pub fn point_range(s: &str) -> Result<PointRange, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!(
            "'{s}' is not MIN:MAX:N (N points, ends included, e.g. -1:2:301)"
        ));
    }
    let part = |p: &str| finite(p).map_err(|e| format!("{e} in '{s}'"));
    let (min, max) = (part(parts[0])?, part(parts[1])?);
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| format!("N = '{}' in '{s}' is not a whole number >= 2", parts[2]))?;
    if n < 2 {
        return Err(format!("N = {n} in '{s}': expected at least 2 points"));
    }
    if n > MAX_POINTS {
        return Err(format!(
            "N = {n} in '{s}' is too many points: expected at most {MAX_POINTS}"
        ));
    }
    if min >= max {
        return Err(format!(
            "MIN = {} is not below MAX = {} in '{s}'",
            num(min),
            num(max)
        ));
    }
    span(min, max, s)?;
    Ok(PointRange { min, max, n })
}

/// A list of parameter keys `beta,Mc,sigma` (the parameter file's names, any case), each once.
pub fn keys(s: &str) -> Result<Vec<crate::model::Key>, String> {
    use crate::model::Key;
    let mut out: Vec<Key> = vec![];
    for part in s.split(',') {
        let k = Key::from_name(part).ok_or_else(|| {
            format!(
                "'{}' is not a parameter key: expected some of {}",
                crate::text::truncate(part.trim(), 40),
                Key::ALL.map(Key::name).join(", ")
            )
        })?;
        if out.contains(&k) {
            return Err(format!(
                "'{s}' names {} twice: expected each key once",
                k.name()
            ));
        }
        out.push(k);
    }
    Ok(out)
}

/// Refuses a range whose ends or span MAX − MIN are too large to compute with (their padded
/// figure axes would overflow).
fn span(min: f64, max: f64, s: &str) -> Result<(), String> {
    if (max - min).abs() < 1e300 && min.abs() < 1e300 && max.abs() < 1e300 {
        Ok(())
    } else {
        Err(format!(
            "the range '{s}' is too wide: expected MIN, MAX and MAX − MIN within ±1e300"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers_accept_and_reject() {
        assert_eq!(ic("-0.3,0.5").unwrap(), [-0.3, 0.5]);
        assert!(ic("0.1").is_err());
        assert!(positive("0").is_err());
        assert!(positive("nan").is_err());
        assert!(positive("inf").is_err());
        assert!(duty("1").is_err());
        assert!(periods("-3").unwrap_err().contains("negative"));
        let a = axis("0:1:4").unwrap();
        assert_eq!(a.centre(0), 0.125);
        assert!(axis("1:1:4").is_err());
        assert!(axis("0:1:0").is_err());
        let r = point_range("-1:2:301").unwrap().points();
        assert_eq!((r.len(), r[0], r[300], r[100]), (301, -1.0, 2.0, 0.0));
        assert!(point_range("0:1:1").is_err());
        assert_eq!(keys("beta, mc").unwrap().len(), 2);
        assert!(keys("beta,gain").unwrap_err().contains("'gain'"));
        assert!(keys("beta,beta").unwrap_err().contains("twice"));
    }
}
