//! Refusals of measured records and experiment files: one line naming the file, the line to
//! blame (where there is one) and what was expected.

use std::fmt;

/// What is wrong with a record or an experiment file (the kind of [`InputError`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The file cannot be read.
    Unreadable,
    /// No header line before the data (or no data line at all).
    NoHeader,
    /// The header lacks a column the record needs (`t`, and one of `theta` / `counts`).
    MissingColumn,
    /// The header names a column the record format does not have, or one twice.
    UnknownColumn,
    /// A data line has another number of fields than the header.
    FieldCount,
    /// A field is not a number.
    NotANumber,
    /// A value is NaN or infinite.
    NotFinite,
    /// A time (or a swept I_m) not above the one before it.
    Unsorted,
    /// A time (or a swept I_m) equal to the one before it.
    Repeated,
    /// A value out of its range (a negative θm, a duty outside (0, 1), counts per revolution ≤ 0).
    OutOfRange,
    /// A `counts` record without its counts per revolution.
    NoCountsPerRev,
    /// The record is shorter, or sampled more coarsely, than the command needs.
    TooShort,
    /// The experiment file is not valid TOML or has a key of the wrong type.
    Malformed,
    /// The experiment file has a key it does not know.
    UnknownKey,
    /// A sine or square drive without its frequency `f`.
    NoFrequency,
    /// A driven record without its amplitude `im`.
    NoAmplitude,
    /// A key the record's drive or kind does not take (e.g. `duty` with a sine current), or
    /// two records of one name.
    Conflict,
    /// The experiment file lists no record.
    NoRecords,
}

/// A refused record or experiment file: `FILE line N: what is wrong: what was expected`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// The file, as its path was given.
    pub file: String,
    /// The 1-based line to blame, where one line is.
    pub line: Option<usize>,
    /// What kind of refusal.
    pub refusal: Refusal,
    /// What is wrong and what was expected (one line).
    pub message: String,
}

impl InputError {
    /// A refusal of `file` at `line`.
    pub fn new(
        file: impl Into<String>,
        line: Option<usize>,
        refusal: Refusal,
        message: impl Into<String>,
    ) -> Self {
        InputError {
            file: file.into(),
            line,
            refusal,
            message: message.into().replace('\n', "; "),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{} line {line}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for InputError {}

/// The 1-based line of byte `offset` in `text`; past the end (a parser's "at the end of the
/// input"), the last non-blank line.
pub(crate) fn line_at(text: &str, offset: usize) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    if offset >= text.len() {
        return lines
            .iter()
            .rposition(|l| !l.trim().is_empty())
            .unwrap_or(0)
            + 1;
    }
    text.as_bytes()[..offset]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}
