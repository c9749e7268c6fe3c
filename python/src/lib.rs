//! `magpend._magpend`: the native half of the `magpend` Python package. Each function builds the
//! library's spec, plan and engine from Python values, runs the product's one `run` call into a
//! folder with the GIL released, and returns its report; the Python half (`magpend/__init__.py`)
//! gives the keyword API, the temporary folders and the result objects that read the outputs.

mod convert;
mod errors;
mod observer;
mod params;
mod products;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _magpend(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<params::Params>()?;
    m.add_function(wrap_pyfunction!(products::run_map, m)?)?;
    m.add_function(wrap_pyfunction!(products::run_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(products::run_basins, m)?)?;
    m.add_function(wrap_pyfunction!(products::run_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(convert::plan_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(convert::choices, m)?)?;
    m.add_function(wrap_pyfunction!(convert::palette, m)?)?;
    m.add("DEFAULT_MAX_STEPS", magpend::job::cost::DEFAULT_MAX_STEPS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
