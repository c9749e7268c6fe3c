//! Value parsers for the command line: the library's ([`crate::job::parse`]) and the clap parser of
//! a domain enum.

use crate::choice::Choice;
pub use crate::job::parse::*;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};

/// The value parser of a domain enum: its names with their descriptions (listed by `--help`, and
/// by an error naming the accepted values).
pub fn choice<T: Choice + Clone>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(
        T::ALL
            .iter()
            .map(|c| PossibleValue::new(c.name()).help(c.description())),
    )
    .map(|name| T::from_name(&name).expect("the parser accepts listed names only"))
}
