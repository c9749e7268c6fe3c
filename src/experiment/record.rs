//! Measured records as CSV files: a trajectory record (`t,theta` or `t,counts`, optional `i`) and
//! an amplitude record (`im,theta_m`, a measured up-sweep at one frequency).
//!
//! The format: optional `#` comment lines (anywhere; a line `# synthetic ...` marks a record
//! that was made, not measured), a header naming the columns (any order), then one line of
//! comma-separated numbers per sample. Blank lines are skipped.
//!
//! - `t` (s) on the drive's clock: a sine current is `I_m sin(2π f t)`, a square current is on
//!   during the first `duty` of each period from t = 0 (the engine's conventions); a record may
//!   start at any t and need not be evenly sampled, but t must increase strictly.
//! - `theta` (rad), or `counts` (encoder counts; θ = 2π·counts / counts_per_rev, the counts per
//!   revolution given by the experiment file or the command line).
//! - `i` (A), optional: the measured coil current.

use super::error::{InputError, Refusal};
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::Path;

/// A measured run: θ(t), optionally the coil current, and what is known of its quantisation.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The file it was read from, as its path was given (names it in refusals and figures).
    pub source: String,
    /// Sample times, s, strictly increasing.
    pub t: Vec<f64>,
    /// θ at each sample, rad.
    pub theta: Vec<f64>,
    /// The measured coil current at each sample, A (the optional `i` column).
    pub current: Option<Vec<f64>>,
    /// The encoder's step, rad, where known (2π / counts_per_rev for a `counts` record).
    pub resolution: Option<f64>,
    /// The comment lines, without their `#`.
    pub comments: Vec<String>,
    /// The 1-based file line of each sample.
    pub lines: Vec<usize>,
}

/// A measured amplitude response: θm at each I_m of an up-sweep at one frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct AmplitudeRecord {
    /// The file it was read from.
    pub source: String,
    /// The current amplitudes, A, strictly increasing (the order the sweep ran).
    pub im: Vec<f64>,
    /// θm at each, rad (≥ 0).
    pub theta_m: Vec<f64>,
    /// The comment lines, without their `#`.
    pub comments: Vec<String>,
}

/// A CSV table as read: comments, the header's columns, rows of finite numbers with their lines.
struct Table {
    comments: Vec<String>,
    columns: Vec<String>,
    header_line: usize,
    rows: Vec<Vec<f64>>,
    lines: Vec<usize>,
}

impl Table {
    fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c == name)
    }
}

fn read_text(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| {
        InputError::new(
            path.display().to_string(),
            None,
            Refusal::Unreadable,
            format!("cannot read the record: {e}"),
        )
    })
}

/// Parses the comment lines, the header (columns among `known`) and the rows of `text`.
fn parse_table(text: &str, source: &str, known: &[&str]) -> Result<Table, InputError> {
    let err = |line: usize, refusal, message: String| {
        Err(InputError::new(source, Some(line), refusal, message))
    };
    let mut comments = Vec::new();
    let mut header: Option<(usize, Vec<String>)> = None;
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let s = raw.trim();
        if s.is_empty() {
            continue;
        }
        if let Some(c) = s.strip_prefix('#') {
            comments.push(c.trim().to_string());
            continue;
        }
        let Some((_, columns)) = &header else {
            let columns: Vec<String> = s.split(',').map(|c| c.trim().to_string()).collect();
            for (i, c) in columns.iter().enumerate() {
                if !known.contains(&c.as_str()) {
                    let shown = crate::io::text::truncate(c, 40);
                    let hint = if c.parse::<f64>().is_ok() {
                        " (a number: the header line is missing)"
                    } else {
                        ""
                    };
                    return err(
                        line,
                        Refusal::UnknownColumn,
                        format!(
                            "column '{shown}' is not one of the record's{hint}: expected a header of {}",
                            known.join(", ")
                        ),
                    );
                }
                if columns[..i].contains(c) {
                    return err(
                        line,
                        Refusal::UnknownColumn,
                        format!("column '{c}' appears twice: expected each column once"),
                    );
                }
            }
            header = Some((line, columns));
            continue;
        };
        let fields: Vec<&str> = s.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            return err(
                line,
                Refusal::FieldCount,
                format!(
                    "{} fields: expected {} ({})",
                    fields.len(),
                    columns.len(),
                    columns.join(",")
                ),
            );
        }
        let mut row = Vec::with_capacity(fields.len());
        for (field, name) in fields.iter().zip(columns) {
            let v: f64 = match field.parse() {
                Ok(v) => v,
                Err(_) => {
                    return err(
                        line,
                        Refusal::NotANumber,
                        format!(
                            "{name} = '{}' is not a number: expected a decimal number",
                            crate::io::text::truncate(field, 40)
                        ),
                    )
                }
            };
            if !v.is_finite() {
                return err(
                    line,
                    Refusal::NotFinite,
                    format!("{name} = {field}: expected a finite number"),
                );
            }
            row.push(v);
        }
        rows.push(row);
        lines.push(line);
    }
    let Some((header_line, columns)) = header else {
        return Err(InputError::new(
            source,
            None,
            Refusal::NoHeader,
            format!("no header line: expected a header of {}", known.join(", ")),
        ));
    };
    Ok(Table {
        comments,
        columns,
        header_line,
        rows,
        lines,
    })
}

/// Refuses a column `x` that does not increase strictly (`what` names it).
fn check_increasing(
    x: &[f64],
    lines: &[usize],
    source: &str,
    what: &str,
) -> Result<(), InputError> {
    for k in 1..x.len() {
        let (a, b) = (x[k - 1], x[k]);
        if b <= a {
            let (refusal, how) = if b == a {
                (Refusal::Repeated, "repeats the line before")
            } else {
                (Refusal::Unsorted, "is below the line before's")
            };
            return Err(InputError::new(
                source,
                Some(lines[k]),
                refusal,
                format!(
                    "{what} = {} {how} ({}): expected {what} to increase strictly",
                    crate::io::text::num(b),
                    crate::io::text::num(a)
                ),
            ));
        }
    }
    Ok(())
}

impl Record {
    /// Reads a trajectory record; `counts_per_rev` converts a `counts` column (and is refused
    /// as missing for one).
    pub fn read(path: &Path, counts_per_rev: Option<f64>) -> Result<Record, InputError> {
        Self::parse(
            &read_text(path)?,
            &path.display().to_string(),
            counts_per_rev,
        )
    }

    /// Parses a trajectory record from `text`; `source` names it in refusals.
    pub fn parse(
        text: &str,
        source: &str,
        counts_per_rev: Option<f64>,
    ) -> Result<Record, InputError> {
        let table = parse_table(text, source, &["t", "theta", "counts", "i"])?;
        let at_header = |refusal, message: String| {
            Err(InputError::new(
                source,
                Some(table.header_line),
                refusal,
                message,
            ))
        };
        let header = table.columns.join(",");
        if !table.has("t") {
            return at_header(
                Refusal::MissingColumn,
                format!("header '{header}' has no column t: expected t,theta or t,counts (and optionally i)"),
            );
        }
        let (theta, resolution) = match (table.has("theta"), table.has("counts")) {
            (true, true) => {
                return at_header(
                    Refusal::UnknownColumn,
                    format!("header '{header}' has both theta and counts: expected one of them"),
                )
            }
            (false, false) => {
                return at_header(
                    Refusal::MissingColumn,
                    format!("header '{header}' has neither theta nor counts: expected t,theta or t,counts (and optionally i)"),
                )
            }
            (true, false) => (table.column("theta").unwrap_or_default(), None),
            (false, true) => {
                let Some(cpr) = counts_per_rev else {
                    return at_header(
                        Refusal::NoCountsPerRev,
                        "column counts needs the encoder's counts per revolution: expected counts_per_rev in the record's [[record]] entry (or --counts-per-rev)".into(),
                    );
                };
                check_counts_per_rev(cpr).map_err(|m| {
                    InputError::new(source, Some(table.header_line), Refusal::OutOfRange, m)
                })?;
                let step = TAU / cpr;
                let counts = table.column("counts").unwrap_or_default();
                (counts.iter().map(|c| c * step).collect(), Some(step))
            }
        };
        let t = table.column("t").unwrap_or_default();
        if t.len() < 2 {
            return Err(InputError::new(
                source,
                Some(table.lines.last().copied().unwrap_or(table.header_line)),
                Refusal::TooShort,
                format!(
                    "{} sample(s) after the header: expected at least 2",
                    t.len()
                ),
            ));
        }
        check_increasing(&t, &table.lines, source, "t")?;
        Ok(Record {
            source: source.to_string(),
            current: table.column("i"),
            t,
            theta,
            resolution,
            comments: table.comments,
            lines: table.lines,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the record has no samples (a parsed record has at least 2).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Time from the first sample to the last, s.
    pub fn span(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The median interval between samples, s.
    pub fn median_interval(&self) -> f64 {
        let mut d: Vec<f64> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        if d.is_empty() {
            return f64::NAN;
        }
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    }

    /// Whether a comment line declares the record synthetic (`# synthetic ...`): made by a
    /// simulation, not measured.
    pub fn is_synthetic(&self) -> bool {
        is_synthetic(&self.comments)
    }

    /// Refuses a record spanning less than `seconds` or holding fewer than `samples` samples
    /// for `what` (e.g. "classify at f = 3.2 Hz (21 strobe points)"), naming its last line.
    pub fn require(&self, seconds: f64, samples: usize, what: &str) -> Result<(), InputError> {
        if self.span() >= seconds && self.len() >= samples {
            return Ok(());
        }
        Err(InputError::new(
            self.source.clone(),
            self.lines.last().copied(),
            Refusal::TooShort,
            format!(
                "the record ends here after {} s and {} samples (t = {} to {} s): {what} needs at least {} s and {samples} samples",
                crate::io::text::num(self.span()),
                self.len(),
                crate::io::text::num(self.t.first().copied().unwrap_or(f64::NAN)),
                crate::io::text::num(self.t.last().copied().unwrap_or(f64::NAN)),
                crate::io::text::num(seconds),
            ),
        ))
    }

    /// The record as CSV text: its comment lines, then `t,counts` (θ rounded to the nearest
    /// count) when `counts_per_rev` is given, else `t,theta`; the `i` column if it has one.
    pub fn to_csv(&self, counts_per_rev: Option<f64>) -> String {
        let mut out = String::new();
        for c in &self.comments {
            let _ = writeln!(out, "# {c}");
        }
        let value = if counts_per_rev.is_some() {
            "counts"
        } else {
            "theta"
        };
        let i_col = if self.current.is_some() { ",i" } else { "" };
        let _ = writeln!(out, "t,{value}{i_col}");
        for k in 0..self.len() {
            let _ = match counts_per_rev {
                Some(cpr) => write!(
                    out,
                    "{:.6},{}",
                    self.t[k],
                    (self.theta[k] * cpr / TAU).round()
                ),
                None => write!(out, "{:.6},{:.7e}", self.t[k], self.theta[k]),
            };
            if let Some(i) = &self.current {
                let _ = write!(out, ",{:.6e}", i[k]);
            }
            out.push('\n');
        }
        out
    }
}

/// Refuses counts per revolution that are not a finite number > 0.
pub(crate) fn check_counts_per_rev(cpr: f64) -> Result<(), String> {
    if cpr.is_finite() && cpr > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "counts_per_rev = {}: expected a finite number > 0 (the encoder's counts per revolution)",
            crate::io::text::num(cpr)
        ))
    }
}

fn is_synthetic(comments: &[String]) -> bool {
    comments
        .iter()
        .any(|c| c.to_ascii_lowercase().starts_with("synthetic"))
}

impl AmplitudeRecord {
    /// Reads an amplitude record (`im,theta_m`).
    pub fn read(path: &Path) -> Result<AmplitudeRecord, InputError> {
        Self::parse(&read_text(path)?, &path.display().to_string())
    }

    /// Parses an amplitude record from `text`; `source` names it in refusals.
    pub fn parse(text: &str, source: &str) -> Result<AmplitudeRecord, InputError> {
        let table = parse_table(text, source, &["im", "theta_m"])?;
        for name in ["im", "theta_m"] {
            if !table.has(name) {
                return Err(InputError::new(
                    source,
                    Some(table.header_line),
                    Refusal::MissingColumn,
                    format!(
                        "header '{}' has no column {name}: expected im,theta_m (A, rad)",
                        table.columns.join(",")
                    ),
                ));
            }
        }
        let im = table.column("im").unwrap_or_default();
        let theta_m = table.column("theta_m").unwrap_or_default();
        if im.is_empty() {
            return Err(InputError::new(
                source,
                Some(table.header_line),
                Refusal::TooShort,
                "no point after the header: expected lines of im,theta_m",
            ));
        }
        check_increasing(&im, &table.lines, source, "im")?;
        if let Some(k) = theta_m.iter().position(|&v| v < 0.0) {
            return Err(InputError::new(
                source,
                Some(table.lines[k]),
                Refusal::OutOfRange,
                format!(
                    "theta_m = {} is negative: expected an amplitude >= 0 rad",
                    crate::io::text::num(theta_m[k])
                ),
            ));
        }
        Ok(AmplitudeRecord {
            source: source.to_string(),
            im,
            theta_m,
            comments: table.comments,
        })
    }

    /// Whether a comment line declares the record synthetic.
    pub fn is_synthetic(&self) -> bool {
        is_synthetic(&self.comments)
    }

    /// The record as CSV text (comments, `im,theta_m`, one line per point).
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for c in &self.comments {
            let _ = writeln!(out, "# {c}");
        }
        out.push_str("im,theta_m\n");
        for (i, a) in self.im.iter().zip(&self.theta_m) {
            let _ = writeln!(out, "{i:.6},{a:.6e}");
        }
        out
    }
}
