use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Interrupts stop cleanly in every phase (see `cli::signal`).
    magpend::cli::signal::install();
    let cli = match magpend::cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            // One line: clap's first line names the value and what was expected.
            let text = e.to_string();
            let mut lines = text.lines();
            let mut first = lines.next().unwrap_or("invalid arguments").to_string();
            // "the following required arguments were not provided:" lists them on the next lines.
            if first.ends_with(':') {
                let listed: Vec<&str> = lines
                    .take_while(|l| !l.trim().is_empty())
                    .map(str::trim)
                    .collect();
                first = format!("{first} {}", listed.join(", "));
            }
            let first = magpend::io::text::shorten_words(first.trim_start_matches("error: "));
            // `--f -1:5:8`: clap takes a leading '-' for a flag; say how to write such a value.
            let negative = first.starts_with("unexpected argument '-")
                && first[22..].starts_with(|c: char| c.is_ascii_digit() || c == '.');
            let first = if negative {
                format!("{first} (a value starting with '-' is written with '=', e.g. --f=-1:5:8)")
            } else {
                first
            };
            // clap lists the accepted values on a later line; keep them on this one.
            match e.get(clap::error::ContextKind::ValidValue) {
                Some(clap::error::ContextValue::Strings(valid)) => {
                    eprintln!("Error: {first}: expected one of {}", valid.join(", "))
                }
                _ => eprintln!("Error: {first}"),
            }
            return ExitCode::from(2);
        }
        Err(e) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!(
                "Error: {}",
                magpend::io::text::shorten_words(&magpend::io::text::error_chain(e.chain()))
            );
            ExitCode::FAILURE
        }
    }
}
