//! Every refusal of a record or an experiment file: one line naming the file and the line to
//! blame, and what was expected.

use magpend::experiment::{AmplitudeRecord, Experiment, InputError, Record, Refusal};
use std::path::Path;

/// Parses `text` as a trajectory record named `r.csv`.
fn record(text: &str, counts_per_rev: Option<f64>) -> Result<Record, InputError> {
    Record::parse(text, "r.csv", counts_per_rev)
}

/// Parses `text` as the experiment file `dir/exp.toml`.
fn experiment(text: &str) -> Result<Experiment, InputError> {
    Experiment::parse(text, Path::new("dir/exp.toml"))
}

/// Asserts `e` is `refusal` at `file` line `line`, on one line containing `needle`.
fn refused(e: InputError, refusal: Refusal, file: &str, line: Option<usize>, needle: &str) {
    let text = e.to_string();
    assert_eq!(e.refusal, refusal, "{text}");
    assert_eq!(e.line, line, "{text}");
    let at = match line {
        Some(l) => format!("{file} line {l}: "),
        None => format!("{file}: "),
    };
    assert!(text.starts_with(&at), "'{at}' does not start: {text}");
    assert!(text.contains(needle), "'{needle}' not in: {text}");
    assert!(!text.contains('\n'), "more than one line: {text}");
}

const GOOD: &str = "# a record\nt,theta\n0.0,0.1\n0.01,0.09\n0.02,0.08\n";

#[test]
fn a_good_record_reads_with_its_comments_and_lines() {
    let r = record(GOOD, None).unwrap();
    assert_eq!(r.t, vec![0.0, 0.01, 0.02]);
    assert_eq!(r.lines, vec![3, 4, 5]);
    assert_eq!(r.comments, vec!["a record"]);
    assert!(!r.is_synthetic());
    let c = record(
        "# synthetic: made\nt,counts,i\n0,10,0.5\n1,20,0.4\n",
        Some(1000.0),
    )
    .unwrap();
    assert!(c.is_synthetic());
    assert!((c.theta[1] - 20.0 * std::f64::consts::TAU / 1000.0).abs() < 1e-15);
    assert_eq!(c.current, Some(vec![0.5, 0.4]));
    assert_eq!(c.resolution, Some(std::f64::consts::TAU / 1000.0));
}

#[test]
fn unsorted_time_is_refused_at_its_line() {
    let e = record("t,theta\n0.0,0.1\n0.02,0.09\n0.01,0.08\n", None).unwrap_err();
    refused(e, Refusal::Unsorted, "r.csv", Some(4), "t = 0.01 is below");
}

#[test]
fn repeated_time_is_refused_at_its_line() {
    let e = record("t,theta\n0.0,0.1\n0.01,0.09\n# c\n0.01,0.08\n", None).unwrap_err();
    refused(e, Refusal::Repeated, "r.csv", Some(5), "t = 0.01 repeats");
}

#[test]
fn nan_is_refused_at_its_line() {
    let e = record("t,theta\n0.0,0.1\n0.01,NaN\n", None).unwrap_err();
    refused(
        e,
        Refusal::NotFinite,
        "r.csv",
        Some(3),
        "theta = NaN: expected a finite number",
    );
}

#[test]
fn a_field_that_is_not_a_number_is_refused() {
    let e = record("t,theta\n0.0,0.1\n0.01,abc\n", None).unwrap_err();
    refused(
        e,
        Refusal::NotANumber,
        "r.csv",
        Some(3),
        "theta = 'abc' is not a number",
    );
}

#[test]
fn a_line_with_another_number_of_fields_is_refused() {
    let e = record("t,theta\n0.0,0.1\n0.01,0.2,3\n", None).unwrap_err();
    refused(
        e,
        Refusal::FieldCount,
        "r.csv",
        Some(3),
        "3 fields: expected 2 (t,theta)",
    );
}

#[test]
fn a_record_shorter_than_the_command_needs_is_refused_at_its_last_line() {
    let r = record(GOOD, None).unwrap();
    let e = r
        .require(6.25, 10, "classify at f = 3.2 Hz (21 strobe points)")
        .unwrap_err();
    refused(
        e,
        Refusal::TooShort,
        "r.csv",
        Some(5),
        "classify at f = 3.2 Hz (21 strobe points) needs at least 6.25 s",
    );
    let e = record("t,theta\n0.0,0.1\n", None).unwrap_err();
    refused(
        e,
        Refusal::TooShort,
        "r.csv",
        Some(2),
        "1 sample(s) after the header: expected at least 2",
    );
}

#[test]
fn a_missing_theta_or_t_column_is_refused_at_the_header() {
    let e = record("# c\nt,i\n0.0,0.1\n", None).unwrap_err();
    refused(
        e,
        Refusal::MissingColumn,
        "r.csv",
        Some(2),
        "neither theta nor counts",
    );
    let e = record("theta\n0.1\n", None).unwrap_err();
    refused(
        e,
        Refusal::MissingColumn,
        "r.csv",
        Some(1),
        "has no column t",
    );
    let e = AmplitudeRecord::parse("im\n0.5\n", "a.csv").unwrap_err();
    refused(
        e,
        Refusal::MissingColumn,
        "a.csv",
        Some(1),
        "no column theta_m",
    );
}

#[test]
fn an_unknown_or_repeated_column_is_refused_at_the_header() {
    let e = record("t,theta,omega\n0,0,0\n", None).unwrap_err();
    refused(
        e,
        Refusal::UnknownColumn,
        "r.csv",
        Some(1),
        "column 'omega' is not one of the record's",
    );
    let e = record("0.0,0.1\n0.01,0.2\n", None).unwrap_err();
    refused(
        e,
        Refusal::UnknownColumn,
        "r.csv",
        Some(1),
        "the header line is missing",
    );
    let e = record("t,theta,t\n0,0,0\n", None).unwrap_err();
    refused(
        e,
        Refusal::UnknownColumn,
        "r.csv",
        Some(1),
        "column 't' appears twice",
    );
    let e = record("t,theta,counts\n0,0,0\n", None).unwrap_err();
    refused(
        e,
        Refusal::UnknownColumn,
        "r.csv",
        Some(1),
        "both theta and counts",
    );
}

#[test]
fn a_file_with_no_header_is_refused() {
    let e = record("# only a comment\n\n", None).unwrap_err();
    refused(e, Refusal::NoHeader, "r.csv", None, "no header line");
}

#[test]
fn counts_without_counts_per_rev_are_refused() {
    let e = record("t,counts\n0,1\n1,2\n", None).unwrap_err();
    refused(
        e,
        Refusal::NoCountsPerRev,
        "r.csv",
        Some(1),
        "expected counts_per_rev",
    );
    let e = record("t,counts\n0,1\n1,2\n", Some(-4.0)).unwrap_err();
    refused(
        e,
        Refusal::OutOfRange,
        "r.csv",
        Some(1),
        "counts_per_rev = -4",
    );
}

#[test]
fn an_unreadable_record_names_the_file() {
    let e = Record::read(Path::new("/nonexistent/r.csv"), None).unwrap_err();
    refused(
        e,
        Refusal::Unreadable,
        "/nonexistent/r.csv",
        None,
        "cannot read the record",
    );
}

#[test]
fn an_amplitude_record_refuses_unsorted_im_and_negative_amplitudes() {
    let ok = AmplitudeRecord::parse("# synthetic\nim,theta_m\n0,0.1\n0.5,0.2\n", "a.csv").unwrap();
    assert_eq!(ok.im, vec![0.0, 0.5]);
    assert!(ok.is_synthetic());
    let e = AmplitudeRecord::parse("im,theta_m\n0.5,0.1\n0.2,0.2\n", "a.csv").unwrap_err();
    refused(e, Refusal::Unsorted, "a.csv", Some(3), "im = 0.2 is below");
    let e = AmplitudeRecord::parse("theta_m,im\n0.1,0\n-0.2,0.5\n", "a.csv").unwrap_err();
    refused(
        e,
        Refusal::OutOfRange,
        "a.csv",
        Some(3),
        "theta_m = -0.2 is negative",
    );
}

const EXP: &str = r#"model = "charges"
params = "rig.toml"

[[record]]
file = "decay.csv"
current = "off"

[[record]]
file = "forced.csv"
current = "sine"
f = 3.2
im = 0.4

[[record]]
file = "sq.csv"
name = "square-1"
current = "square"
f = 1.3
im = 0.3
duty = 0.25
counts_per_rev = 1000
ic = [0.1, -0.5]

[[record]]
file = "up.csv"
kind = "amplitude"
current = "sine"
f = 1.1
"#;

#[test]
fn a_good_experiment_reads_with_its_drives_and_resolved_paths() {
    use magpend::experiment::{DriveKind, RecordKind};
    let x = experiment(EXP).unwrap();
    assert_eq!(x.model, Some(magpend::TorqueModel::Charges));
    assert_eq!(x.params.as_deref(), Some(Path::new("dir/rig.toml")));
    let names: Vec<&str> = x.records.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["decay", "forced", "square-1", "up"]);
    let sq = &x.records[2];
    assert_eq!(sq.file, Path::new("dir/sq.csv"));
    assert_eq!(
        (sq.drive.kind, sq.drive.f, sq.drive.im, sq.drive.duty),
        (DriveKind::Square, Some(1.3), 0.3, 0.25)
    );
    assert_eq!(
        (sq.counts_per_rev, sq.ic, sq.line),
        (Some(1000.0), Some([0.1, -0.5]), 15)
    );
    assert_eq!(x.records[3].kind, RecordKind::Amplitude);
    // The engine's conventions: the square current is on during the first quarter from t = 0.
    assert_eq!(sq.drive.at(0.1 / 1.3), 0.3);
    assert_eq!(sq.drive.at(0.3 / 1.3), 0.0);
    assert_eq!(sq.drive.current().on_steps(400), 100);
    assert_eq!(x.records[0].drive.current().amplitude, 0.0);
    let forced = x.records[1].drive;
    assert!((forced.at(0.25 / 3.2) - 0.4).abs() < 1e-15);
}

#[test]
fn an_unknown_key_is_refused_at_its_line() {
    let e = experiment(&EXP.replace("im = 0.4", "im = 0.4\nfreq = 3")).unwrap_err();
    refused(
        e,
        Refusal::UnknownKey,
        "dir/exp.toml",
        Some(13),
        "unknown field `freq`",
    );
    let e = experiment(&format!("title = \"x\"\n{EXP}")).unwrap_err();
    refused(
        e,
        Refusal::UnknownKey,
        "dir/exp.toml",
        Some(1),
        "unknown field `title`",
    );
}

#[test]
fn a_drive_without_f_is_refused_at_its_current() {
    let e = experiment(&EXP.replace("f = 3.2\n", "")).unwrap_err();
    refused(
        e,
        Refusal::NoFrequency,
        "dir/exp.toml",
        Some(10),
        "current = \"sine\" without f",
    );
    let e = experiment(&EXP.replace("f = 1.1\n", "")).unwrap_err();
    refused(
        e,
        Refusal::NoFrequency,
        "dir/exp.toml",
        Some(27),
        "current = \"sine\" without f",
    );
    let e = experiment(&EXP.replace("f = 3.2", "f = -3.2")).unwrap_err();
    refused(
        e,
        Refusal::OutOfRange,
        "dir/exp.toml",
        Some(11),
        "f = -3.2: expected a frequency > 0 Hz",
    );
}

#[test]
fn a_driven_record_without_im_is_refused() {
    let e = experiment(&EXP.replace("im = 0.4\n", "")).unwrap_err();
    refused(
        e,
        Refusal::NoAmplitude,
        "dir/exp.toml",
        Some(10),
        "current = \"sine\" without im",
    );
}

#[test]
fn keys_the_drive_or_kind_does_not_take_are_refused() {
    let e = experiment(&EXP.replace("current = \"off\"", "current = \"off\"\nf = 2")).unwrap_err();
    refused(
        e,
        Refusal::Conflict,
        "dir/exp.toml",
        Some(7),
        "f is not used with current = \"off\"",
    );
    let e = experiment(&EXP.replace("im = 0.4", "im = 0.4\nduty = 0.3")).unwrap_err();
    refused(
        e,
        Refusal::Conflict,
        "dir/exp.toml",
        Some(13),
        "duty is not used with current = \"sine\"",
    );
    let e = experiment(&EXP.replace("f = 1.1", "f = 1.1\nim = 2")).unwrap_err();
    refused(
        e,
        Refusal::Conflict,
        "dir/exp.toml",
        Some(29),
        "im is not used with kind = \"amplitude\"",
    );
    let e = experiment(&EXP.replace(
        "counts_per_rev = 1000",
        "counts_per_rev = 1000\nresolution = 0.006",
    ))
    .unwrap_err();
    refused(
        e,
        Refusal::Conflict,
        "dir/exp.toml",
        Some(22),
        "resolution is not used with counts_per_rev",
    );
    let e = experiment(&EXP.replace("name = \"square-1\"", "name = \"forced\"")).unwrap_err();
    refused(
        e,
        Refusal::Conflict,
        "dir/exp.toml",
        Some(15),
        "a second record named 'forced' (the first is at line 9)",
    );
}

#[test]
fn out_of_range_values_are_refused_at_their_line() {
    let e = experiment(&EXP.replace("duty = 0.25", "duty = 1.5")).unwrap_err();
    refused(
        e,
        Refusal::OutOfRange,
        "dir/exp.toml",
        Some(20),
        "duty = 1.5: expected a fraction in (0, 1)",
    );
    let e = experiment(&EXP.replace("counts_per_rev = 1000", "counts_per_rev = 0")).unwrap_err();
    refused(
        e,
        Refusal::OutOfRange,
        "dir/exp.toml",
        Some(21),
        "counts_per_rev = 0",
    );
    let e = experiment(&EXP.replace("name = \"square-1\"", "name = \"a/b\"")).unwrap_err();
    refused(
        e,
        Refusal::OutOfRange,
        "dir/exp.toml",
        Some(16),
        "record name 'a/b' cannot name output files",
    );
}

#[test]
fn an_unknown_current_kind_or_model_is_refused_at_its_line() {
    let e = experiment(&EXP.replace("current = \"off\"", "current = \"saw\"")).unwrap_err();
    refused(
        e,
        Refusal::Malformed,
        "dir/exp.toml",
        Some(6),
        "current = \"saw\" is not a drive",
    );
    let e = experiment(&EXP.replace("kind = \"amplitude\"", "kind = \"sweep\"")).unwrap_err();
    refused(
        e,
        Refusal::Malformed,
        "dir/exp.toml",
        Some(26),
        "kind = \"sweep\" is not a record kind",
    );
    let e = experiment(&EXP.replace("model = \"charges\"", "model = \"dipole\"")).unwrap_err();
    refused(
        e,
        Refusal::Malformed,
        "dir/exp.toml",
        Some(1),
        "model = \"dipole\" is not a torque model",
    );
}

#[test]
fn malformed_toml_is_refused_at_its_line() {
    let e = experiment(&EXP.replace("f = 3.2", "f = \"fast\"")).unwrap_err();
    refused(
        e,
        Refusal::Malformed,
        "dir/exp.toml",
        Some(11),
        "invalid type",
    );
    let e = experiment(&EXP.replace("file = \"forced.csv\"\n", "")).unwrap_err();
    refused(
        e,
        Refusal::Malformed,
        "dir/exp.toml",
        Some(8),
        "this [[record]] has no file",
    );
    let e = experiment(&EXP.replace("current = \"off\"\n", "")).unwrap_err();
    refused(
        e,
        Refusal::Malformed,
        "dir/exp.toml",
        Some(4),
        "this [[record]] has no current",
    );
    let e = experiment(&EXP.replace("f = 3.2", "f = 3.2.1")).unwrap_err();
    refused(e, Refusal::Malformed, "dir/exp.toml", Some(11), "");
}

#[test]
fn an_experiment_without_records_is_refused() {
    let e = experiment("model = \"fitted\"\n").unwrap_err();
    refused(
        e,
        Refusal::NoRecords,
        "dir/exp.toml",
        None,
        "no [[record]] entry",
    );
}

#[test]
fn an_unreadable_record_of_an_experiment_names_the_record_file() {
    let x = experiment(EXP).unwrap();
    let e = x.records[0].load().unwrap_err();
    refused(
        e,
        Refusal::Unreadable,
        "dir/decay.csv",
        None,
        "cannot read the record",
    );
}
