//! The library's refusals and failures as the Python package's exceptions (defined in
//! `magpend/_errors.py`): a refusal of a value, a cost or a folder is an `ArgumentError` (a
//! `ValueError`), anything else a `RunError` (a `RuntimeError`), each with the library's one line.

use magpend::products::driver::ProductError;
use pyo3::prelude::*;

/// The exception class `name` of `magpend._errors`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("magpend._errors")?.getattr(name)
}

/// An `ArgumentError` carrying `message`.
pub fn argument(py: Python<'_>, message: impl Into<String>) -> PyErr {
    raise(py, "ArgumentError", message.into())
}

/// A `RunError` carrying `message`.
pub fn run(py: Python<'_>, message: impl Into<String>) -> PyErr {
    raise(py, "RunError", message.into())
}

fn raise(py: Python<'_>, name: &str, message: String) -> PyErr {
    match class(py, name).and_then(|c| c.call1((message,))) {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// The one line the CLI prints after `Error: ` for `e` (its causes joined).
pub fn line(e: &(dyn std::error::Error + 'static)) -> String {
    magpend::text::shorten_words(&magpend::text::error_chain(std::iter::successors(
        Some(e),
        |e| e.source(),
    )))
}

/// `e` as the Python exception of its kind (an interruption is handled by the caller, which knows
/// why the run was asked to stop).
pub fn product(py: Python<'_>, e: &ProductError) -> PyErr {
    if e.is_input() {
        argument(py, line(e))
    } else {
        run(py, line(e))
    }
}

/// An `anyhow` failure (building an engine, reading a file) as a `RunError`.
pub fn failure(py: Python<'_>, e: &anyhow::Error) -> PyErr {
    run(
        py,
        magpend::text::shorten_words(&magpend::text::error_chain(e.chain())),
    )
}
