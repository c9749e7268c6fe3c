//! `magpend.Params`: a parameter set (the paper's Table 1, or a TOML file), read-only, edited by
//! `replace` through the same TOML reader as the CLI's `--params` (so an edit is checked, and
//! refused, as an edited file would be).

use crate::errors;
use magpend::model::params::ChargeGeometry;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A parameter set of the pendulum (units as in Table 1 of the paper: SI).
#[pyclass(module = "magpend", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub struct Params {
    pub inner: magpend::Params,
}

/// A TOML value of the parameter file.
enum Value {
    Number(f64),
    Text(String),
}

/// `v` as a TOML float that reads back to the same value.
fn toml_number(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

/// `s` as a TOML basic string (JSON's escapes are TOML's).
fn toml_string(s: &str) -> String {
    serde_json::to_string(s).expect("a string serialises")
}

impl Params {
    /// The flat keys of the set's TOML file, in the file's order.
    fn keys(&self) -> Vec<(String, Value)> {
        let p = &self.inner;
        let mut keys: Vec<(String, Value)> = vec![("name".into(), Value::Text(p.name.clone()))];
        let numbers = [
            ("J", p.j),
            ("beta", p.beta),
            ("C", p.c),
            ("gamma", p.gamma),
            ("Mc", p.mc),
            ("Ms", p.ms),
            ("vs", p.vs),
            ("chi", p.chi),
            ("a", p.a),
            ("b", p.b),
        ];
        let charges: Vec<(&str, f64)> = match p.charges {
            ChargeGeometry::Physical { k, q, r, l } => vec![("k", k), ("Q", q), ("r", r), ("l", l)],
            ChargeGeometry::Direct { sigma, epsilon } => {
                vec![("sigma", sigma), ("epsilon", epsilon)]
            }
        };
        keys.extend(
            numbers
                .into_iter()
                .chain(charges)
                .map(|(k, v)| (k.to_string(), Value::Number(v))),
        );
        keys
    }

    /// The TOML file of `keys` and the set's `[laws.NAME]` tables.
    fn toml(keys: &[(String, Value)], laws: &BTreeMap<String, BTreeMap<String, f64>>) -> String {
        let mut text = String::new();
        for (key, value) in keys {
            let value = match value {
                Value::Number(v) => toml_number(*v),
                Value::Text(s) => toml_string(s),
            };
            text += &format!("{} = {value}\n", toml_string(key));
        }
        for (law, constants) in laws {
            text += &format!("\n[laws.{}]\n", toml_string(law));
            for (key, v) in constants {
                text += &format!("{} = {}\n", toml_string(key), toml_number(*v));
            }
        }
        text
    }
}

#[pymethods]
impl Params {
    /// The paper's Table 1 (Nana et al., MSSP 2024).
    #[staticmethod]
    fn paper() -> Self {
        Params {
            inner: magpend::Params::paper(),
        }
    }

    /// Loads and checks a TOML parameter file (the layout of assets/params/paper.toml).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        magpend::Params::from_file(&path)
            .map(|inner| Params { inner })
            .map_err(|e| errors::argument(py, errors::line(&e)))
    }

    /// Parses and checks TOML text (the layout of assets/params/paper.toml).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        magpend::Params::from_toml_str(text, "TOML text")
            .map(|inner| Params { inner })
            .map_err(|e| errors::argument(py, errors::line(&e)))
    }

    /// A copy with the given keys of the TOML file changed (`beta=2.5e-4`; `None` removes a key,
    /// e.g. `k=None, Q=None, r=None, l=None, sigma=..., epsilon=...` to give σ and ε directly),
    /// checked as an edited file is.
    #[pyo3(signature = (**changes))]
    fn replace(&self, py: Python<'_>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut keys = self.keys();
        for (key, value) in changes.into_iter().flatten() {
            let key: String = key.extract()?;
            keys.retain(|(k, _)| *k != key);
            if value.is_none() {
                continue;
            }
            let value = if value.is_instance_of::<PyString>() {
                Value::Text(value.extract()?)
            } else {
                Value::Number(value.extract().map_err(|_| {
                    errors::argument(
                        py,
                        format!(
                            "replace({key}={}): expected a number",
                            value.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                        ),
                    )
                })?)
            };
            keys.push((key, value));
        }
        let text = Self::toml(&keys, &self.inner.laws);
        magpend::Params::from_toml_str(&text, "Params.replace")
            .map(|inner| Params { inner })
            .map_err(|e| errors::argument(py, errors::line(&e)))
    }

    /// The set as the text of a TOML parameter file (what `magpend --params FILE` reads).
    fn to_toml(&self) -> String {
        Self::toml(&self.keys(), &self.inner.laws)
    }

    /// The set's keys and values, as in its TOML file.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (key, value) in self.keys() {
            match value {
                Value::Number(v) => d.set_item(key, v)?,
                Value::Text(s) => d.set_item(key, s)?,
            }
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        format!(
            "Params(name={}, J={:?}, beta={:?}, C={:?}, gamma={:?}, Mc={:?}, Ms={:?}, vs={:?}, chi={:?}, a={:?}, b={:?}, sigma={:?}, epsilon={:?})",
            toml_string(&p.name),
            p.j, p.beta, p.c, p.gamma, p.mc, p.ms, p.vs, p.chi, p.a, p.b,
            p.sigma(),
            p.epsilon()
        )
    }

    /// A label for the set (the file's `name`, else its path).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Moment of inertia J, kg·m².
    #[getter(J)]
    fn j(&self) -> f64 {
        self.inner.j
    }
    /// Viscous damping β, N·m·s/rad.
    #[getter]
    fn beta(&self) -> f64 {
        self.inner.beta
    }
    /// Joint stiffness C, N·m/rad.
    #[getter(C)]
    fn c(&self) -> f64 {
        self.inner.c
    }
    /// Gravity term γ = m g ℓ1, N·m.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma
    }
    /// Coulomb friction Mc, N·m.
    #[getter(Mc)]
    fn mc(&self) -> f64 {
        self.inner.mc
    }
    /// Static friction Ms, N·m.
    #[getter(Ms)]
    fn ms(&self) -> f64 {
        self.inner.ms
    }
    /// Stribeck velocity parameter v_s, rad/s (enters as exp(−ω²/v_s)).
    #[getter]
    fn vs(&self) -> f64 {
        self.inner.vs
    }
    /// tanh sharpness χ, s/rad.
    #[getter]
    fn chi(&self) -> f64 {
        self.inner.chi
    }
    /// Fitted-torque amplitude a, N·m (eq. 6).
    #[getter]
    fn a(&self) -> f64 {
        self.inner.a
    }
    /// Fitted-torque width b, rad (eq. 6).
    #[getter]
    fn b(&self) -> f64 {
        self.inner.b
    }
    /// Coil charge per ampere k, m (None when σ and ε are given directly).
    #[getter]
    fn k(&self) -> Option<f64> {
        self.physical().map(|g| g[0])
    }
    /// Magnet's magnetic charge Q, A·m (None when σ and ε are given directly).
    #[getter(Q)]
    fn q(&self) -> Option<f64> {
        self.physical().map(|g| g[1])
    }
    /// Clearance r (pivot to coil minus length), m (None when σ and ε are given directly).
    #[getter]
    fn r(&self) -> Option<f64> {
        self.physical().map(|g| g[2])
    }
    /// Pendulum length l, m (None when σ and ε are given directly).
    #[getter]
    fn l(&self) -> Option<f64> {
        self.physical().map(|g| g[3])
    }
    /// σ of eq. (3), N·m/A (derived from k, Q, r, l, or given).
    #[getter]
    fn sigma(&self) -> f64 {
        self.inner.sigma()
    }
    /// ε of eq. (3), dimensionless (derived from k, Q, r, l, or given).
    #[getter]
    fn epsilon(&self) -> f64 {
        self.inner.epsilon()
    }
    /// Natural frequency of small oscillations about θ = 0, Hz.
    #[getter]
    fn natural_frequency(&self) -> f64 {
        self.inner.natural_frequency()
    }
}

impl Params {
    /// k, Q, r, l of a set given by its physical constants.
    fn physical(&self) -> Option<[f64; 4]> {
        match self.inner.charges {
            ChargeGeometry::Physical { k, q, r, l } => Some([k, q, r, l]),
            ChargeGeometry::Direct { .. } => None,
        }
    }
}
