//! The products' one call each, from Python keyword arguments: the arguments become the library's
//! spec, plan, engine and destination (refusals before any work), the engine is built and the
//! product runs with the GIL released, and the report comes back as a dict. The outputs are the
//! folder's files, read by the Python half.

use crate::convert::Args;
use crate::errors;
use crate::observer::{detached, PyObserver};
use magpend::analysis::basin_metrics::DEFAULT_BOX;
use magpend::classify::attractor::{self, IdentityTolerance};
use magpend::engine::select;
use magpend::job::parse;
use magpend::job::{DEFAULT_F, DEFAULT_F_AXIS, DEFAULT_IC, DEFAULT_IM, DEFAULT_IM_AXIS};
use magpend::products::basin_metrics::MetricsSpec;
use magpend::products::driver::{Dest, ProductError};
use magpend::products::map::{self, Ensemble, MapReport, MapRun, MapSpec, MapSummary, RunReport};
use magpend::products::{basins, sweep, trajectory};
use magpend::{Counter, Engine, EngineChoice, Shard};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Why a run did not deliver: the product's refusal or failure, or the engine not built.
enum Failure {
    Product(ProductError),
    Engine(anyhow::Error),
}

impl From<ProductError> for Failure {
    fn from(e: ProductError) -> Self {
        Failure::Product(e)
    }
}

impl Failure {
    fn into_py(self, py: Python<'_>) -> PyErr {
        match self {
            Failure::Product(e) => errors::product(py, &e),
            Failure::Engine(e) => errors::failure(py, &e),
        }
    }
}

/// Where the product writes and what it may cost (`out=`, `force=`, `resume=`, `max_steps=`).
struct Place {
    dir: PathBuf,
    force: bool,
    resume: bool,
    max_steps: u64,
}

impl Place {
    fn read(a: &Args<'_, '_>) -> PyResult<Self> {
        Ok(Place {
            dir: a.path("out")?.ok_or_else(|| {
                pyo3::exceptions::PyTypeError::new_err("out= is required by the native call")
            })?,
            force: a.flag("force")?,
            resume: a.flag("resume")?,
            max_steps: a.max_steps()?,
        })
    }

    fn dest(&self) -> Dest<'_> {
        Dest {
            force: self.force,
            resume: self.resume,
            max_steps: self.max_steps,
            ..Dest::new(&self.dir)
        }
    }
}

/// Builds the engine of `choice` (what `auto` decided is not reported).
fn engine(choice: &EngineChoice) -> Result<Box<dyn Engine>, Failure> {
    select::build(choice, &Counter::default()).map_err(Failure::Engine)
}

/// The progress callback (`progress=`: a callable, or None).
fn callback(a: &Args<'_, '_>) -> PyResult<Option<Py<PyAny>>> {
    match a.get("progress")? {
        None => Ok(None),
        Some(v) if v.is_callable() => Ok(Some(v.unbind())),
        Some(v) => Err(a.refuse("progress", &v, "expected a callable progress(done, total)")),
    }
}

/// A dict of `items`.
fn dict<'py>(
    py: Python<'py>,
    items: Vec<(&str, Bound<'py, PyAny>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(k, v)?;
    }
    Ok(d)
}

fn run_items<'py>(
    py: Python<'py>,
    run: &RunReport,
) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
    Ok(vec![
        ("tiles", run.tiles.into_pyobject(py)?.into_any()),
        ("resumed_tiles", run.resumed.into_pyobject(py)?.into_any()),
        (
            "computed_steps",
            run.computed_steps.into_pyobject(py)?.into_any(),
        ),
        ("wall_s", run.wall_s.into_pyobject(py)?.into_any()),
    ])
}

fn summary_items<'py>(
    py: Python<'py>,
    s: &MapSummary,
) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
    let counts = PyDict::new(py);
    for &(label, n) in &s.counts {
        counts.set_item(label, n)?;
    }
    Ok(vec![
        (
            "instance_steps",
            s.instance_steps.into_pyobject(py)?.into_any(),
        ),
        (
            "computed_steps",
            s.computed_steps.into_pyobject(py)?.into_any(),
        ),
        ("wall_s", s.wall_s.into_pyobject(py)?.into_any()),
        ("rate", s.rate().into_pyobject(py)?.into_any()),
        ("engine", s.engine.clone().into_pyobject(py)?.into_any()),
        ("counts", counts.into_any()),
    ])
}

/// `magpend map` (see `magpend.map`): returns the report and the axes' cell centres.
#[pyfunction]
pub fn run_map<'py>(py: Python<'py>, kwargs: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    let a = Args::new(kwargs);
    let (model, current, duty) = a.dynamics()?;
    let map = MapSpec {
        params: a.params()?,
        model,
        current,
        duty,
        f: a.axis("f", DEFAULT_F_AXIS)?,
        im: a.axis("im", DEFAULT_IM_AXIS)?,
        ic: a.ic("ic", DEFAULT_IC)?,
        ensemble: Ensemble::default(),
    };
    let shard = match a.text("shard")? {
        None => Shard::ALL,
        Some(s) => {
            Shard::parse(&s).map_err(|e| errors::argument(py, format!("shard={s:?}: {e}")))?
        }
    };
    let choice = a.engine()?;
    let spec = MapRun {
        map,
        ensemble: a.parsed("ensemble", parse::count)?.map(|k| k as usize),
        perturb: a.finite("perturb", map::DEFAULT_PERTURB)?,
        min_confidence: a.finite("min_confidence", map::DEFAULT_MIN_CONFIDENCE)?,
        ics: a.count("ics", 1)? as usize,
        floquet: a.flag("floquet")?,
        overlay: a.path("overlay")?,
        shard,
        tile: a.parsed("tile", parse::count)?.map(|t| t as usize),
        engine_choice: Some(choice.clone()),
    };
    let plan = a.plan()?;
    let place = Place::read(&a)?;
    // Refused before an engine is opened.
    let checked = spec.spec().map_err(|e| errors::product(py, &e))?;
    let observer = PyObserver::new(callback(&a)?, 0, spec.ics == 1);
    let report = detached(py, &observer, || {
        let engine = engine(&choice)?;
        // The total is the engine's tiles' (known once the engine is built).
        observer.set_total(spec.progress(engine.as_ref())?.0);
        Ok::<_, Failure>(map::run(
            &spec,
            &plan,
            engine.as_ref(),
            &place.dest(),
            &observer,
        )?)
    })?
    .map_err(|e| e.into_py(py))?;
    observer.finish()?;
    let axes = vec![
        ("f", checked.f.centres().into_pyobject(py)?.into_any()),
        ("im", checked.im.centres().into_pyobject(py)?.into_any()),
    ];
    let items = match report {
        MapReport::Shard(run) => {
            let mut items = run_items(py, &run)?;
            items.push(("kind", "shard".into_pyobject(py)?.into_any()));
            items
        }
        MapReport::Map { run, summary, .. } => {
            let mut items = run_items(py, &run)?;
            items.extend(summary_items(py, &summary)?);
            items.push(("kind", "map".into_pyobject(py)?.into_any()));
            items
        }
        MapReport::Multistability(summary) => {
            let mut items = summary_items(py, &summary)?;
            items.push(("kind", "multistability".into_pyobject(py)?.into_any()));
            items
        }
    };
    dict(py, axes.into_iter().chain(items).collect())
}

/// `magpend simulate` (see `magpend.simulate`).
#[pyfunction]
pub fn run_simulate<'py>(
    py: Python<'py>,
    kwargs: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = Args::new(kwargs);
    let (model, current, duty) = a.dynamics()?;
    let d = trajectory::SimulateSpec::new(DEFAULT_F, DEFAULT_IM);
    let spec = trajectory::SimulateSpec {
        params: a.params()?,
        model,
        current,
        duty,
        f: a.parsed_or("f", parse::positive, DEFAULT_F)?,
        im: a.finite("im", DEFAULT_IM)?,
        ic: a.ic("ic", DEFAULT_IC)?,
        transient_periods: a.parsed("transient", parse::periods)?,
        periods: a.parsed_or("periods", parse::periods, d.periods)?,
        dt_max: a.parsed_or("dt_max", parse::positive, d.dt_max)?,
        min_steps: a.count("min_steps", d.min_steps)?,
        csv_rows_per_period: a.count("csv_rows_per_period", d.csv_rows_per_period)?,
    };
    let place = Place::read(&a)?;
    let observer = PyObserver::new(callback(&a)?, 1, false);
    let res = detached(py, &observer, || {
        trajectory::run(&spec, &place.dest(), &observer)
    })?
    .map_err(|e| errors::product(py, &e))?;
    observer.finish()?;
    let tr = &res.trajectory;
    dict(
        py,
        vec![
            ("dt", tr.dt.into_pyobject(py)?.into_any()),
            ("wall_s", res.wall_s.into_pyobject(py)?.into_any()),
            (
                "peaks",
                res.peaks
                    .iter()
                    .map(|p| (p.freq, p.amplitude))
                    .collect::<Vec<_>>()
                    .into_pyobject(py)?
                    .into_any(),
            ),
            ("t", numpy::PyArray1::from_slice(py, &tr.t).into_any()),
            (
                "theta",
                numpy::PyArray1::from_slice(py, &tr.theta).into_any(),
            ),
            (
                "omega",
                numpy::PyArray1::from_slice(py, &tr.omega).into_any(),
            ),
            (
                "current",
                numpy::PyArray1::from_slice(py, &tr.current).into_any(),
            ),
        ],
    )
}

/// `magpend basins` (see `magpend.basins`).
#[pyfunction]
pub fn run_basins<'py>(
    py: Python<'py>,
    kwargs: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = Args::new(kwargs);
    let (model, current, duty) = a.dynamics()?;
    let choice = a.engine()?;
    let probes = match a.get("probes")? {
        None => Vec::new(),
        Some(v) => {
            let mut out = Vec::new();
            for item in v.try_iter()? {
                let item = item?;
                let one = PyDict::new(py);
                one.set_item("probe", item)?;
                out.push(Args::new(&one).ic("probe", DEFAULT_IC)?);
            }
            out
        }
    };
    let spec = basins::BasinSpec {
        params: a.params()?,
        model,
        current,
        duty,
        grid: basins::BasinGrid {
            theta: a.axis("theta", basin_axis(0.5, 64))?,
            omega: a.axis("omega", basin_axis(1.0, 64))?,
            f: a.parsed_or("f", parse::positive, DEFAULT_F)?,
            im: a.finite("im", 0.17)?,
            probes,
        },
        tol: IdentityTolerance {
            theta: a.parsed_or("id_theta", parse::positive, attractor::DEFAULT_THETA)?,
            omega: a.parsed_or("id_omega", parse::positive, attractor::DEFAULT_OMEGA)?,
            side: a.parsed_or("side", parse::positive, attractor::DEFAULT_SIDE)?,
        },
        metrics: Some(MetricsSpec {
            box_side: a.count("box", DEFAULT_BOX as u32)? as usize,
            samples: a.parsed("alpha_samples", parse::count)?.map(|m| m as usize),
            ..MetricsSpec::default()
        }),
        images: !a.flag("metrics_only")?,
        engine_choice: Some(choice.clone()),
        shard: None,
        tile: None,
    };
    let plan = a.plan()?;
    let place = Place::read(&a)?;
    let observer = PyObserver::new(callback(&a)?, spec.instances(), false);
    let res = detached(py, &observer, || {
        let engine = engine(&choice)?;
        Ok::<_, Failure>(basins::run(
            &spec,
            &plan,
            engine.as_ref(),
            &place.dest(),
            &observer,
        )?)
    })?
    .map_err(|e| e.into_py(py))?;
    observer.finish()?;
    let basins::BasinReport::Picture(res) = res else {
        unreachable!("a run without a shard writes the whole picture")
    };
    dict(
        py,
        vec![
            (
                "attractors",
                res.clustering
                    .attractors
                    .len()
                    .into_pyobject(py)?
                    .into_any(),
            ),
            ("engine", res.engine.clone().into_pyobject(py)?.into_any()),
        ],
    )
}

/// The CLI's default basin axis −HALF:HALF:N.
fn basin_axis(half: f64, n: usize) -> magpend::AxisSpec {
    magpend::AxisSpec {
        min: -half,
        max: half,
        n,
    }
}

/// `magpend sweep` (see `magpend.sweep`).
#[pyfunction]
pub fn run_sweep<'py>(
    py: Python<'py>,
    kwargs: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = Args::new(kwargs);
    let (model, current, duty) = a.dynamics()?;
    let choice = a.engine()?;
    let axis = match a.text("axis")? {
        Some(text) => sweep::SweepRange::parse(&text)
            .map_err(|e| errors::argument(py, format!("axis={text:?}: {e}")))?,
        None => {
            return Err(errors::argument(
                py,
                "axis= is required: expected \"im:MIN:MAX:N\" or \"f:MIN:MAX:N\"",
            ))
        }
    };
    let spec = sweep::SweepRun {
        params: a.params()?,
        model,
        current,
        duty,
        axis,
        f: a.numbers("f")?,
        im: a.numbers("im")?,
        direction: a.choice("direction", sweep::Direction::Both)?,
        ic: a.ic("ic", DEFAULT_IC)?,
        engine_choice: Some(choice.clone()),
    };
    let plan = a.plan()?;
    let place = Place::read(&a)?;
    let total = spec.steps().map_err(|e| errors::product(py, &e))?;
    let observer = PyObserver::new(callback(&a)?, total, false);
    let res = detached(py, &observer, || {
        let engine = engine(&choice)?;
        Ok::<_, Failure>(sweep::run(
            &spec,
            &plan,
            engine.as_ref(),
            &place.dest(),
            &observer,
        )?)
    })?
    .map_err(|e| e.into_py(py))?;
    observer.finish()?;
    dict(
        py,
        vec![
            ("branches", res.branches.len().into_pyobject(py)?.into_any()),
            (
                "instance_steps",
                res.instance_steps.into_pyobject(py)?.into_any(),
            ),
            ("wall_s", res.engine_s.into_pyobject(py)?.into_any()),
            ("engine", res.engine.clone().into_pyobject(py)?.into_any()),
        ],
    )
}
