//! Python values to the library's: keyword arguments read by name, each refused with a one-line
//! `ArgumentError` naming the argument, through the library's own text parsers (`job::parse`) so
//! the bounds and the words are the CLI's; the plan; the engine; the palette and the choices.

use crate::errors;
use magpend::choice::Choice;
use magpend::job::parse;
use magpend::{AxisSpec, Backend, CurrentKind, EngineChoice, Plan, Precision, TorqueModel};
use magpend::{Tolerance, Transient};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The keyword arguments of one call, read by name.
pub struct Args<'a, 'py> {
    py: Python<'py>,
    dict: &'a Bound<'py, PyDict>,
    /// The object whose fields these are (`Plan`), named in refusals: `Plan(samples=0): ...`.
    owner: Option<&'static str>,
}

impl<'a, 'py> Args<'a, 'py> {
    /// The arguments in `dict`.
    pub fn new(dict: &'a Bound<'py, PyDict>) -> Self {
        Args {
            py: dict.py(),
            dict,
            owner: None,
        }
    }

    /// The fields of `owner` in `dict`.
    fn of(owner: &'static str, dict: &'a Bound<'py, PyDict>) -> Self {
        Args {
            owner: Some(owner),
            ..Args::new(dict)
        }
    }

    /// The argument `name`, `None` when absent or None.
    pub fn get(&self, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.dict.get_item(name)?.filter(|v| !v.is_none()))
    }

    /// A refusal of argument `name`.
    pub fn refuse(&self, name: &str, value: &Bound<'py, PyAny>, why: &str) -> PyErr {
        let text = match self.owner {
            Some(owner) => format!("{owner}({name}={})", repr(value)),
            None => format!("{name}={}", repr(value)),
        };
        errors::argument(self.py, format!("{text}: {why}"))
    }

    /// Argument `name` read from its text by `parse` (a `job::parse` function).
    pub fn parsed<T>(
        &self,
        name: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> PyResult<Option<T>> {
        let Some(v) = self.get(name)? else {
            return Ok(None);
        };
        if v.is_instance_of::<pyo3::types::PyBool>() {
            return Err(self.refuse(name, &v, "expected a number, not a bool"));
        }
        parse(&v.str()?.to_string())
            .map(Some)
            .map_err(|e| self.refuse(name, &v, &e))
    }

    /// Argument `name` read by `parse`, or `default`.
    pub fn parsed_or<T>(
        &self,
        name: &str,
        parse: impl Fn(&str) -> Result<T, String>,
        default: T,
    ) -> PyResult<T> {
        Ok(self.parsed(name, parse)?.unwrap_or(default))
    }

    /// A finite number, or `default`.
    pub fn finite(&self, name: &str, default: f64) -> PyResult<f64> {
        self.parsed_or(name, parse::finite, default)
    }

    /// A count >= 1, or `default`.
    pub fn count(&self, name: &str, default: u32) -> PyResult<u32> {
        self.parsed_or(name, parse::count, default)
    }

    /// A bool (default false).
    pub fn flag(&self, name: &str) -> PyResult<bool> {
        match self.get(name)? {
            None => Ok(false),
            Some(v) => v
                .extract::<bool>()
                .map_err(|_| self.refuse(name, &v, "expected True or False")),
        }
    }

    /// A text argument.
    pub fn text(&self, name: &str) -> PyResult<Option<String>> {
        match self.get(name)? {
            None => Ok(None),
            Some(v) => v
                .extract::<String>()
                .map(Some)
                .map_err(|_| self.refuse(name, &v, "expected a str")),
        }
    }

    /// A path argument (str or os.PathLike).
    pub fn path(&self, name: &str) -> PyResult<Option<PathBuf>> {
        match self.get(name)? {
            None => Ok(None),
            Some(v) => v
                .extract::<PathBuf>()
                .map(Some)
                .map_err(|_| self.refuse(name, &v, "expected a path (str or os.PathLike)")),
        }
    }

    /// A value of a named choice (`model="charges"`), or `default`.
    pub fn choice<T: Choice>(&self, name: &str, default: T) -> PyResult<T> {
        let Some(v) = self.get(name)? else {
            return Ok(default);
        };
        let names: Vec<&str> = T::ALL.iter().map(|c| c.name()).collect();
        let why = format!("expected one of {}", names.join(", "));
        let text: String = v.extract().map_err(|_| self.refuse(name, &v, &why))?;
        T::from_name(&text).ok_or_else(|| self.refuse(name, &v, &why))
    }

    /// The items of a sequence argument, each as text (`(0.2, 10, 256)` → `0.2:10:256`).
    fn items(&self, name: &str, v: &Bound<'py, PyAny>, len: usize, what: &str) -> PyResult<String> {
        let refuse = || self.refuse(name, v, &format!("expected {what}"));
        if v.is_instance_of::<pyo3::types::PyString>() {
            return Err(refuse());
        }
        let items: Vec<Bound<'py, PyAny>> = v
            .try_iter()
            .map_err(|_| refuse())?
            .collect::<PyResult<_>>()?;
        if items.len() != len {
            return Err(refuse());
        }
        let texts: Vec<String> = items
            .iter()
            .map(|i| i.str().map(|s| s.to_string()))
            .collect::<PyResult<_>>()?;
        Ok(texts.join(":"))
    }

    /// An axis of cells `(MIN, MAX, N)`, or `default`.
    pub fn axis(&self, name: &str, default: AxisSpec) -> PyResult<AxisSpec> {
        let Some(v) = self.get(name)? else {
            return Ok(default);
        };
        let text = self.items(name, &v, 3, "(MIN, MAX, N): MIN < MAX, N cells >= 1")?;
        parse::axis(&text).map_err(|e| self.refuse(name, &v, &e))
    }

    /// An initial condition `(THETA0, OMEGA0)`, rad and rad/s, or `default`.
    pub fn ic(&self, name: &str, default: [f64; 2]) -> PyResult<[f64; 2]> {
        let Some(v) = self.get(name)? else {
            return Ok(default);
        };
        let text = self.items(name, &v, 2, "(THETA0, OMEGA0), rad and rad/s")?;
        parse::ic(&text.replace(':', ",")).map_err(|e| self.refuse(name, &v, &e))
    }

    /// A list of finite numbers (`f=[3.0, 4.0]`, or one number).
    pub fn numbers(&self, name: &str) -> PyResult<Option<Vec<f64>>> {
        let Some(v) = self.get(name)? else {
            return Ok(None);
        };
        let items: Vec<Bound<'py, PyAny>> = match v.try_iter() {
            Ok(it) if !v.is_instance_of::<pyo3::types::PyString>() => {
                it.collect::<PyResult<_>>()?
            }
            _ => vec![v.clone()],
        };
        items
            .iter()
            .map(|i| parse::finite(&i.str()?.to_string()).map_err(|e| self.refuse(name, &v, &e)))
            .collect::<PyResult<Vec<f64>>>()
            .map(Some)
    }

    /// The parameter set (`params=`: a `Params`, or a TOML file's path; default Table 1).
    pub fn params(&self) -> PyResult<magpend::Params> {
        match self.get("params")? {
            None => Ok(magpend::Params::paper()),
            Some(v) => {
                if let Ok(p) = v.extract::<crate::params::Params>() {
                    return Ok(p.inner);
                }
                let path: PathBuf = v.extract().map_err(|_| {
                    self.refuse(
                        "params",
                        &v,
                        "expected a magpend.Params or a TOML file's path",
                    )
                })?;
                magpend::Params::from_file(&path)
                    .map_err(|e| errors::argument(self.py, errors::line(&e)))
            }
        }
    }

    /// Model, current and duty (`model=`, `current=`, `duty=`).
    pub fn dynamics(&self) -> PyResult<(TorqueModel, CurrentKind, f64)> {
        Ok((
            self.choice("model", TorqueModel::Charges)?,
            self.choice("current", CurrentKind::Sine)?,
            self.parsed_or("duty", parse::duty, 0.5)?,
        ))
    }

    /// The engine asked for (`backend=`, `precision=`, `threads=`, `adapter=`), refusing what the
    /// backend ignores.
    pub fn engine(&self) -> PyResult<EngineChoice> {
        let backend = self.choice("backend", Backend::Cpu)?;
        let precision = self.choice("precision", Precision::F64)?;
        let threads = self.parsed("threads", parse::count)?;
        let adapter = self.text("adapter")?;
        if let (Some(a), Backend::Cpu) = (&adapter, backend) {
            return Err(errors::argument(
                self.py,
                format!("adapter={a:?} names a GPU adapter, which backend=\"cpu\" does not use: expected backend=\"gpu\" or \"auto\" with it"),
            ));
        }
        if let (Some(t), Backend::Gpu) = (threads, backend) {
            return Err(errors::argument(
                self.py,
                format!("threads={t} sets the CPU engine's threads, which backend=\"gpu\" does not use: expected backend=\"cpu\" or \"auto\" with it"),
            ));
        }
        Ok(EngineChoice {
            backend,
            precision,
            threads: threads.map(|t| t as usize),
            adapter,
        })
    }

    /// The plan (`plan=`: a `magpend.Plan`, default `Plan()`), its values read by the CLI's
    /// parsers and named `Plan(NAME=...)` when refused.
    pub fn plan(&self) -> PyResult<Plan> {
        let Some(p) = self.get("plan")? else {
            return Ok(Plan::default());
        };
        let fields = PyDict::new(self.py);
        for name in PLAN_FIELDS {
            let value = p
                .getattr(*name)
                .map_err(|_| self.refuse("plan", &p, "expected a magpend.Plan"))?;
            fields.set_item(*name, value)?;
        }
        let f = Args::of("Plan", &fields);
        let d = Plan::default();
        let Transient::Adaptive {
            min_periods,
            max_periods,
            max_time,
            check_every,
        } = d.transient
        else {
            unreachable!("the default transient is adaptive")
        };
        let transient = match f.parsed("transient", parse::periods)? {
            Some(periods) => Transient::Fixed {
                periods: u32::try_from(periods).map_err(|_| {
                    errors::argument(
                        self.py,
                        format!(
                            "Plan(transient={periods}): too large: expected at most {}",
                            u32::MAX
                        ),
                    )
                })?,
            },
            None => Transient::Adaptive {
                min_periods: f.count("min_periods", min_periods)?,
                max_periods: f.count("max_periods", max_periods)?,
                max_time: f.parsed_or("max_time", parse::positive, max_time)?,
                check_every: f.count("check_every", check_every)?,
            },
        };
        Ok(Plan {
            dt_max: f.parsed_or("dt_max", parse::positive, d.dt_max)?,
            min_steps: f.count("min_steps", d.min_steps)?,
            transient,
            samples: f.count("samples", d.samples)?,
            tol: Tolerance {
                theta: f.parsed_or("tol_theta", parse::positive, d.tol.theta)?,
                omega: f.parsed_or("tol_omega", parse::positive, d.tol.omega)?,
            },
            lyapunov: f.flag("lyapunov")?,
        })
    }

    /// The most instance-steps the run may cost (`max_steps=`).
    pub fn max_steps(&self) -> PyResult<u64> {
        self.parsed_or(
            "max_steps",
            parse::big_count,
            magpend::job::cost::DEFAULT_MAX_STEPS,
        )
    }
}

/// The fields of `magpend.Plan`, named as the CLI's plan flags.
const PLAN_FIELDS: &[&str] = &[
    "transient",
    "min_periods",
    "max_periods",
    "max_time",
    "check_every",
    "samples",
    "tol_theta",
    "tol_omega",
    "lyapunov",
    "dt_max",
    "min_steps",
];

/// `repr(v)`, shortened.
fn repr(v: &Bound<'_, PyAny>) -> String {
    let text = v.repr().map_or_else(|_| "?".into(), |r| r.to_string());
    magpend::text::truncate(&text, 60).to_string()
}

/// The defaults of `magpend.Plan` (the CLI's plan flags' defaults).
#[pyfunction]
pub fn plan_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = Plan::default();
    let out = PyDict::new(py);
    if let Transient::Adaptive {
        min_periods,
        max_periods,
        max_time,
        check_every,
    } = d.transient
    {
        out.set_item("min_periods", min_periods)?;
        out.set_item("max_periods", max_periods)?;
        out.set_item("max_time", max_time)?;
        out.set_item("check_every", check_every)?;
    }
    out.set_item("transient", py.None())?;
    out.set_item("samples", d.samples)?;
    out.set_item("tol_theta", d.tol.theta)?;
    out.set_item("tol_omega", d.tol.omega)?;
    out.set_item("lyapunov", d.lyapunov)?;
    out.set_item("dt_max", d.dt_max)?;
    out.set_item("min_steps", d.min_steps)?;
    Ok(out)
}

/// The names of each choice: `{"model": [...], "current": [...], ...}`.
#[pyfunction]
pub fn choices(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    fn names<T: Choice>() -> Vec<&'static str> {
        T::ALL.iter().map(|c| c.name()).collect()
    }
    let out = PyDict::new(py);
    out.set_item("model", names::<TorqueModel>())?;
    out.set_item("current", names::<CurrentKind>())?;
    out.set_item("backend", names::<Backend>())?;
    out.set_item("precision", names::<Precision>())?;
    out.set_item("direction", names::<magpend::products::sweep::Direction>())?;
    Ok(out)
}

/// The map palette: label (−1 diverged, 0 chaotic, 1..=10 period) → (r, g, b) in 0..=255.
#[pyfunction]
pub fn palette(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for label in -1i8..=10 {
        let [r, g, b] = magpend::render::palette::label_color(label);
        out.set_item(label, (r, g, b))?;
    }
    Ok(out)
}
