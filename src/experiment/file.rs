//! The experiment file (TOML): the model and parameter set to start from, and the records with
//! the drive each was measured under.
//!
//! ```toml
//! model = "charges"            # optional: the model for compare/fit (the command line overrides)
//! params = "my-rig.toml"       # optional: the starting parameter set (default Table 1)
//! [[record]]
//! file = "decay.csv"           # relative to the experiment file
//! current = "off"              # off | sine | square | dc
//! [[record]]
//! file = "forced.csv"
//! current = "sine"
//! f = 3.2                      # Hz (sine and square; optional for dc)
//! im = 0.4                     # A (sine, square, dc)
//! # duty = 0.5                 # square only, in (0, 1)
//! [[record]]
//! file = "upsweep.csv"         # an amplitude record: columns im,theta_m
//! kind = "amplitude"
//! current = "sine"
//! f = 1.1
//! ```
//!
//! Per record also: `name` (figures and output files; default the file's stem),
//! `counts_per_rev` (a `t,counts` record's encoder), `resolution` (a `t,theta` record's encoder
//! step, rad), `ic = [theta0, omega0]` (the state at the record's first sample, where known).
//! Unknown keys, and keys a record's drive or kind does not take, are refused naming the line.

use super::error::{line_at, InputError, Refusal};
use super::record::{check_counts_per_rev, AmplitudeRecord, Record};
use crate::choice::Choice;
use crate::model::{Current, CurrentKind, ParamError, Params, TorqueModel};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The coil current of a record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveKind {
    /// No current: a free decay.
    Off,
    /// `i = I_m sin(2π f t)`.
    Sine,
    /// `i = I_m` during the first `duty` of each period (from t = 0), else 0.
    Square,
    /// `i = I_m` constant.
    Dc,
}

impl DriveKind {
    fn from_name(name: &str) -> Option<Self> {
        match name {
            "off" => Some(DriveKind::Off),
            "sine" => Some(DriveKind::Sine),
            "square" => Some(DriveKind::Square),
            "dc" => Some(DriveKind::Dc),
            _ => None,
        }
    }

    /// The name used in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            DriveKind::Off => "off",
            DriveKind::Sine => "sine",
            DriveKind::Square => "square",
            DriveKind::Dc => "dc",
        }
    }
}

/// The drive a record was measured under, on the record's clock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Drive {
    /// The current's shape.
    pub kind: DriveKind,
    /// Forcing frequency, Hz (sine and square; for dc, a stroboscopic sampling frequency if given).
    pub f: Option<f64>,
    /// Amplitude I_m (or I for dc), A; 0 for off.
    pub im: f64,
    /// Fraction of the period a square current is on (0.5 otherwise).
    pub duty: f64,
}

impl Drive {
    /// The engine's current for this drive (`model::Current`; off is a constant 0 A).
    pub fn current(&self) -> Current {
        let kind = match self.kind {
            DriveKind::Sine => CurrentKind::Sine,
            DriveKind::Square => CurrentKind::Square,
            DriveKind::Off | DriveKind::Dc => CurrentKind::Dc,
        };
        let amplitude = if self.kind == DriveKind::Off {
            0.0
        } else {
            self.im
        };
        Current {
            kind,
            amplitude,
            duty: self.duty,
        }
    }

    /// The current at time `t` (s, the record's clock) in the engine's conventions: sine
    /// `I_m sin(2π f t)`; square `I_m` while the phase `frac(f t)` is below the duty, else 0.
    pub fn at(&self, t: f64) -> f64 {
        let f = self.f.unwrap_or(0.0);
        match self.kind {
            DriveKind::Off => 0.0,
            DriveKind::Dc => self.im,
            DriveKind::Sine => self.im * (TAU * f * t).sin(),
            DriveKind::Square => {
                let phase = (f * t).rem_euclid(1.0);
                if phase < self.duty {
                    self.im
                } else {
                    0.0
                }
            }
        }
    }

    /// The same drive at amplitude `im` (the points of an amplitude record).
    pub fn with_im(&self, im: f64) -> Drive {
        Drive { im, ..*self }
    }
}

/// What a record's file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RecordKind {
    /// θ(t) (`t,theta` or `t,counts`): a [`Record`].
    Trajectory,
    /// θm against I_m at one frequency (`im,theta_m`): an [`AmplitudeRecord`].
    Amplitude,
}

/// One `[[record]]` of an experiment file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Entry {
    /// Its name in figures and output files.
    pub name: String,
    /// The record's file (relative paths resolved against the experiment file's folder).
    pub file: PathBuf,
    /// What the file holds.
    pub kind: RecordKind,
    /// The drive (for an amplitude record, `im` is each point's).
    pub drive: Drive,
    /// Encoder counts per revolution of a `t,counts` record.
    pub counts_per_rev: Option<f64>,
    /// The encoder step of a `t,theta` record, rad, where given.
    pub resolution: Option<f64>,
    /// The state (θ, ω) at the record's first sample, where known.
    pub ic: Option<[f64; 2]>,
    /// The experiment file's line of this entry's `file = ...`.
    pub line: usize,
}

/// A record's data as read.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// A trajectory record.
    Trajectory(Record),
    /// An amplitude record.
    Amplitude(AmplitudeRecord),
}

impl Entry {
    /// Reads the record's file (refusals name it and its line).
    pub fn load(&self) -> Result<Data, InputError> {
        match self.kind {
            RecordKind::Trajectory => {
                let mut r = Record::read(&self.file, self.counts_per_rev)?;
                if r.resolution.is_none() {
                    r.resolution = self.resolution;
                }
                Ok(Data::Trajectory(r))
            }
            RecordKind::Amplitude => Ok(Data::Amplitude(AmplitudeRecord::read(&self.file)?)),
        }
    }
}

/// An experiment: records and drives, the model and parameters to start from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Experiment {
    /// The experiment file.
    pub path: PathBuf,
    /// The model named by the file, if any.
    pub model: Option<TorqueModel>,
    /// The parameter file named by the file (resolved), if any.
    pub params: Option<PathBuf>,
    /// The records, in file order.
    pub records: Vec<Entry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    model: Option<Spanned<String>>,
    params: Option<Spanned<String>>,
    #[serde(default)]
    record: Vec<RawEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEntry {
    file: Option<Spanned<String>>,
    name: Option<Spanned<String>>,
    kind: Option<Spanned<String>>,
    current: Option<Spanned<String>>,
    f: Option<Spanned<f64>>,
    im: Option<Spanned<f64>>,
    duty: Option<Spanned<f64>>,
    counts_per_rev: Option<Spanned<f64>>,
    resolution: Option<Spanned<f64>>,
    ic: Option<Spanned<[f64; 2]>>,
}

/// Builds refusals of one experiment file.
struct Refuse<'a> {
    source: &'a str,
    text: &'a str,
}

impl Refuse<'_> {
    fn at<T>(
        &self,
        span: std::ops::Range<usize>,
        refusal: Refusal,
        msg: String,
    ) -> Result<T, InputError> {
        Err(InputError::new(
            self.source,
            Some(line_at(self.text, span.start)),
            refusal,
            msg,
        ))
    }
}

fn num(v: f64) -> String {
    crate::io::text::num(v)
}

impl Experiment {
    /// Reads and checks an experiment file (the records themselves are read by [`Entry::load`]).
    pub fn read(path: &Path) -> Result<Experiment, InputError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            InputError::new(
                path.display().to_string(),
                None,
                Refusal::Unreadable,
                format!("cannot read the experiment file: {e}"),
            )
        })?;
        Self::parse(&text, path)
    }

    /// Parses experiment-file `text` as if read from `path` (relative record paths resolve
    /// against its folder).
    pub fn parse(text: &str, path: &Path) -> Result<Experiment, InputError> {
        let source = path.display().to_string();
        let r = Refuse {
            source: &source,
            text,
        };
        let raw: RawFile = toml::from_str(text).map_err(|e| {
            let message = e.message().trim().to_string();
            let refusal = if message.starts_with("unknown field") {
                Refusal::UnknownKey
            } else {
                Refusal::Malformed
            };
            let line = e.span().map(|s| line_at(text, s.start));
            InputError::new(&source, line, refusal, message)
        })?;
        let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let model = match raw.model {
            None => None,
            Some(m) => Some(TorqueModel::from_name(m.get_ref()).map_or_else(
                || {
                    r.at(
                        m.span(),
                        Refusal::Malformed,
                        format!(
                            "model = \"{}\" is not a torque model: expected one of {}",
                            crate::io::text::truncate(m.get_ref(), 40),
                            TorqueModel::ALL.map(TorqueModel::name).join(", ")
                        ),
                    )
                },
                Ok,
            )?),
        };
        let params = raw.params.map(|p| dir.join(p.into_inner()));
        if raw.record.is_empty() {
            return Err(InputError::new(
                &source,
                None,
                Refusal::NoRecords,
                "no [[record]] entry: expected at least one record with its file and current",
            ));
        }
        let mut records: Vec<Entry> = Vec::with_capacity(raw.record.len());
        let headers: Vec<usize> = text
            .lines()
            .enumerate()
            .filter(|(_, l)| l.trim_start().starts_with("[[record]]"))
            .map(|(k, _)| k + 1)
            .collect();
        for (k, e) in raw.record.into_iter().enumerate() {
            let entry = entry(&r, &dir, e, headers.get(k).copied())?;
            if let Some(other) = records.iter().find(|o| o.name == entry.name) {
                return Err(InputError::new(
                    &source,
                    Some(entry.line),
                    Refusal::Conflict,
                    format!(
                        "a second record named '{}' (the first is at line {}): expected distinct names (set name = \"...\")",
                        entry.name, other.line
                    ),
                ));
            }
            records.push(entry);
        }
        Ok(Experiment {
            path: path.to_path_buf(),
            model,
            params,
            records,
        })
    }

    /// The parameter set the file names, else Table 1.
    pub fn load_params(&self) -> Result<Params, ParamError> {
        match &self.params {
            Some(p) => Params::from_file(p),
            None => Ok(Params::paper()),
        }
    }
}

/// Checks one `[[record]]` and resolves its paths.
/// `header` is the line of its `[[record]]`, where the file has one.
fn entry(
    r: &Refuse<'_>,
    dir: &Path,
    e: RawEntry,
    header: Option<usize>,
) -> Result<Entry, InputError> {
    let missing = |key: &str, what: &str| {
        Err(InputError::new(
            r.source,
            header,
            Refusal::Malformed,
            format!("this [[record]] has no {key}: expected {key} = {what}"),
        ))
    };
    let Some(file) = &e.file else {
        return missing("file", "\"RECORD.csv\" (relative to the experiment file)");
    };
    let Some(cur) = &e.current else {
        return missing("current", "\"off\", \"sine\", \"square\" or \"dc\"");
    };
    let line = line_at(r.text, file.span().start);
    let kind = match &e.kind {
        None => RecordKind::Trajectory,
        Some(k) => match k.get_ref().as_str() {
            "trajectory" => RecordKind::Trajectory,
            "amplitude" => RecordKind::Amplitude,
            other => {
                return r.at(
                    k.span(),
                    Refusal::Malformed,
                    format!(
                        "kind = \"{}\" is not a record kind: expected trajectory (t,theta or t,counts) or amplitude (im,theta_m)",
                        crate::io::text::truncate(other, 40)
                    ),
                )
            }
        },
    };
    let Some(drive_kind) = DriveKind::from_name(cur.get_ref()) else {
        return r.at(
            cur.span(),
            Refusal::Malformed,
            format!(
                "current = \"{}\" is not a drive: expected off, sine, square or dc",
                crate::io::text::truncate(cur.get_ref(), 40)
            ),
        );
    };
    let dk = drive_kind.name();
    let conflict = |span: std::ops::Range<usize>, key: &str, why: &str| {
        r.at::<()>(
            span,
            Refusal::Conflict,
            format!("{key} is not used with {why}: expected no {key} in this [[record]]"),
        )
    };
    let periodic = matches!(drive_kind, DriveKind::Sine | DriveKind::Square);
    let f = match (&e.f, drive_kind) {
        (Some(f), _) if !(f.get_ref().is_finite() && *f.get_ref() > 0.0) => {
            return r.at(
                f.span(),
                Refusal::OutOfRange,
                format!("f = {}: expected a frequency > 0 Hz", num(*f.get_ref())),
            )
        }
        (Some(f), DriveKind::Off) => {
            conflict(f.span(), "f", "current = \"off\" (a free decay)")?;
            None
        }
        (Some(f), _) => Some(*f.get_ref()),
        (None, _) if periodic => {
            return r.at(
                cur.span(),
                Refusal::NoFrequency,
                format!(
                    "current = \"{dk}\" without f: expected f = FREQUENCY (Hz) in this [[record]]"
                ),
            )
        }
        (None, _) => None,
    };
    if kind == RecordKind::Amplitude && !periodic {
        return r.at(
            cur.span(),
            Refusal::Conflict,
            format!("an amplitude record with current = \"{dk}\": expected sine or square (a swept amplitude at one frequency)"),
        );
    }
    let im = match (&e.im, drive_kind, kind) {
        (Some(i), _, _) if !i.get_ref().is_finite() => {
            return r.at(
                i.span(),
                Refusal::OutOfRange,
                format!("im = {}: expected a finite current (A)", num(*i.get_ref())),
            )
        }
        (Some(i), DriveKind::Off, _) => {
            conflict(i.span(), "im", "current = \"off\" (a free decay)")?;
            0.0
        }
        (Some(i), _, RecordKind::Amplitude) => {
            conflict(
                i.span(),
                "im",
                "kind = \"amplitude\" (its im column gives each point's)",
            )?;
            0.0
        }
        (Some(i), _, _) => *i.get_ref(),
        (None, DriveKind::Off, _) | (None, _, RecordKind::Amplitude) => 0.0,
        (None, _, _) => {
            return r.at(
                cur.span(),
                Refusal::NoAmplitude,
                format!(
                    "current = \"{dk}\" without im: expected im = AMPLITUDE (A) in this [[record]]"
                ),
            )
        }
    };
    let duty = match &e.duty {
        None => 0.5,
        Some(d) if drive_kind != DriveKind::Square => {
            conflict(
                d.span(),
                "duty",
                &format!("current = \"{dk}\" (square only)"),
            )?;
            0.5
        }
        Some(d) if !(*d.get_ref() > 0.0 && *d.get_ref() < 1.0) => {
            return r.at(
                d.span(),
                Refusal::OutOfRange,
                format!(
                    "duty = {}: expected a fraction in (0, 1)",
                    num(*d.get_ref())
                ),
            )
        }
        Some(d) => *d.get_ref(),
    };
    if let Some(c) = &e.counts_per_rev {
        if kind == RecordKind::Amplitude {
            conflict(c.span(), "counts_per_rev", "kind = \"amplitude\"")?;
        }
        if let Err(m) = check_counts_per_rev(*c.get_ref()) {
            return r.at(c.span(), Refusal::OutOfRange, m);
        }
        if let Some(s) = &e.resolution {
            conflict(
                s.span(),
                "resolution",
                "counts_per_rev (which gives the encoder's step)",
            )?;
        }
    }
    if let Some(s) = &e.resolution {
        if kind == RecordKind::Amplitude {
            conflict(s.span(), "resolution", "kind = \"amplitude\"")?;
        }
        if !(s.get_ref().is_finite() && *s.get_ref() > 0.0) {
            return r.at(
                s.span(),
                Refusal::OutOfRange,
                format!("resolution = {}: expected the encoder's step, rad > 0 (0.36 deg = 6.2832e-3 rad)", num(*s.get_ref())),
            );
        }
    }
    if let Some(ic) = &e.ic {
        if kind == RecordKind::Amplitude {
            conflict(ic.span(), "ic", "kind = \"amplitude\"")?;
        }
        if ic.get_ref().iter().any(|v| !v.is_finite()) {
            return r.at(
                ic.span(),
                Refusal::OutOfRange,
                "ic: expected [theta0, omega0], finite (rad, rad/s)".into(),
            );
        }
    }
    let path = dir.join(file.get_ref());
    let name = match &e.name {
        Some(n) => n.get_ref().clone(),
        None => Path::new(file.get_ref())
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    };
    let fine = |c: char| c.is_ascii_alphanumeric() || "-_.".contains(c);
    if name.is_empty() || !name.chars().all(fine) || name.starts_with('.') {
        let span = e.name.as_ref().map_or(file.span(), |n| n.span());
        return r.at(
            span,
            Refusal::OutOfRange,
            format!(
                "record name '{}' cannot name output files: expected letters, digits, '-', '_' or '.' (set name = \"...\")",
                crate::io::text::truncate(&name, 40)
            ),
        );
    }
    Ok(Entry {
        name,
        file: path,
        kind,
        drive: Drive {
            kind: drive_kind,
            f,
            im,
            duty,
        },
        counts_per_rev: e.counts_per_rev.map(Spanned::into_inner),
        resolution: e.resolution.map(Spanned::into_inner),
        ic: e.ic.map(Spanned::into_inner),
        line,
    })
}
