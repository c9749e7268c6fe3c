//! The `magpend` command lines that reproduce what the page shows (its "copy command" buttons):
//! `map` for a view, `simulate` for a clicked cell's trajectory, `basins` for its basins. Every
//! setting that decides the result is spelled out, so the command does not depend on defaults;
//! the physics and plan flags are those the CLI parses ([`crate::job::flags`]).

use super::compute::{BasinsRequest, TrajectoryRequest};
use crate::job::tiles::Tiling;
use crate::job::{flags, AxisSpec, Plan};
use crate::model::Params;
use crate::products::map::MapSpec;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The engine flags of a command: the engine that computed (or computes) the records.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EngineFlags {
    /// `cpu` or `gpu`.
    pub backend: String,
    /// `f64` or `f32` (CPU engine).
    pub precision: String,
    /// The `--adapter` the server was given, if any.
    pub adapter: Option<String>,
}

impl EngineFlags {
    /// The flags of an engine identity `{"backend", "precision"}`.
    pub fn from_identity(identity: &Value, adapter: Option<String>) -> Self {
        EngineFlags {
            backend: identity["backend"].as_str().unwrap_or("cpu").to_string(),
            precision: identity["precision"].as_str().unwrap_or("f64").to_string(),
            adapter,
        }
    }

    fn push(&self, c: &mut Command) {
        c.flag("--backend", &self.backend);
        if self.backend == "cpu" {
            c.flag("--precision", &self.precision);
        }
        if let (Some(a), false) = (&self.adapter, self.backend == "cpu") {
            c.flag("--adapter", a);
        }
    }
}

/// A command line being built.
struct Command(Vec<String>);

impl Command {
    fn new(sub: &str) -> Self {
        Command(vec!["magpend".into(), sub.into()])
    }

    /// `--name value`, or `--name=value` when the value starts with `-`.
    fn flag(&mut self, name: &str, value: impl std::fmt::Display) {
        let value = value.to_string();
        if value.starts_with('-') {
            self.0.push(format!("{name}={}", quote(&value)));
        } else {
            self.0.push(name.to_string());
            self.0.push(quote(&value));
        }
    }

    fn switch(&mut self, name: &str) {
        self.0.push(name.to_string());
    }

    /// The flags of [`crate::job::flags`], in order.
    fn flags(&mut self, list: Vec<flags::Flag>) {
        for (name, value) in list {
            let name = format!("--{name}");
            match value {
                Some(v) => self.flag(&name, v),
                None => self.switch(&name),
            }
        }
    }

    fn finish(self) -> String {
        self.0.join(" ")
    }
}

/// `s` as one shell word: unchanged when it has only safe characters, else single-quoted.
pub fn quote(s: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "_./:,=+-@%".contains(c);
    if !s.is_empty() && s.chars().all(safe) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

fn axis(a: &AxisSpec) -> String {
    format!("{}:{}:{}", a.min, a.max, a.n)
}

/// Model, current and step flags of the physics of `spec` under `plan`'s step rule.
fn dynamics(c: &mut Command, spec: &MapSpec, plan: &Plan, params: Option<&Path>) {
    if let Some(p) = params {
        c.flag("--params", p.display());
    }
    c.flags(flags::physics(spec.model, spec.current, spec.duty));
    c.flags(flags::steps(plan));
}

/// The plan flags (transient, window, tolerances; `--lyapunov` when `lyapunov`).
fn plan_flags(c: &mut Command, plan: &Plan, lyapunov: bool) {
    c.flags(flags::plan(&Plan { lyapunov, ..*plan }));
}

/// `magpend map` reproducing the map of `spec` under `plan` with `tiling`, into `out`.
pub fn map(
    spec: &MapSpec,
    plan: &Plan,
    tiling: Option<Tiling>,
    engine: &EngineFlags,
    params: Option<&Path>,
    out: &str,
) -> String {
    let mut c = Command::new("map");
    c.flag("--f", axis(&spec.f));
    c.flag("--im", axis(&spec.im));
    c.flag("--ic", format!("{},{}", spec.ic[0], spec.ic[1]));
    dynamics(&mut c, spec, plan, params);
    plan_flags(&mut c, plan, plan.lyapunov);
    engine.push(&mut c);
    if let Some(Tiling::Blocks {
        block_rows,
        block_cols,
        ..
    }) = tiling
    {
        c.flag("--tile", block_rows * block_cols);
    }
    c.flag("--out", out);
    c.finish()
}

/// `magpend simulate` reproducing the trajectory `req` with the physics of `spec`.
pub fn simulate(
    spec: &MapSpec,
    plan: &Plan,
    req: &TrajectoryRequest,
    params: Option<&Path>,
    out: &str,
) -> String {
    let mut c = Command::new("simulate");
    c.flag("--f", req.f);
    c.flag("--im", req.im);
    c.flag("--ic", format!("{},{}", req.ic[0], req.ic[1]));
    dynamics(&mut c, spec, plan, params);
    c.flag("--transient", req.transient);
    c.flag("--periods", req.periods);
    c.flag("--out", out);
    c.finish()
}

/// `magpend basins` reproducing the basins `req` with the physics and plan of the view.
pub fn basins(
    spec: &MapSpec,
    plan: &Plan,
    req: &BasinsRequest,
    engine: &EngineFlags,
    params: Option<&Path>,
    out: &str,
) -> String {
    let mut c = Command::new("basins");
    c.flag("--f", req.f);
    c.flag("--im", req.im);
    c.flag("--theta", axis(&req.theta));
    c.flag("--omega", axis(&req.omega));
    dynamics(&mut c, spec, plan, params);
    plan_flags(&mut c, plan, false);
    engine.push(&mut c);
    c.flag("--out", out);
    c.finish()
}

/// The parameter set as a TOML file that `--params` reads back to the same set (name included).
pub fn params_toml(p: &Params) -> String {
    use crate::model::params::ChargeGeometry;
    let mut t = toml::Table::new();
    t.insert("name".into(), p.name.clone().into());
    for (k, v) in [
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
    ] {
        t.insert(k.into(), v.into());
    }
    match p.charges {
        ChargeGeometry::Physical { k, q, r, l } => {
            for (name, v) in [("k", k), ("Q", q), ("r", r), ("l", l)] {
                t.insert(name.into(), v.into());
            }
        }
        ChargeGeometry::Direct { sigma, epsilon } => {
            t.insert("sigma".into(), sigma.into());
            t.insert("epsilon".into(), epsilon.into());
        }
    }
    format!(
        "# Parameter set of a `magpend explore` view ({}).\n{t}",
        p.name
    )
}

/// Where a command's `--params` file for `params` lives in the cache (`None` for Table 1, which
/// needs no `--params`): `params-<hash>.toml`, written by the caller.
pub fn params_path(cache: &Path, params: &Params) -> Option<PathBuf> {
    if *params == Params::paper() {
        return None;
    }
    let text = params_toml(params);
    Some(cache.join(format!(
        "params-{:016x}.toml",
        super::view::fnv1a(text.as_bytes())
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_quoted_only_when_needed() {
        assert_eq!(quote("0.2:10:48"), "0.2:10:48");
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), r"'it'\''s'");
        assert_eq!(quote(""), "''");
    }

    #[test]
    fn params_file_reads_back_to_the_same_set() {
        let mut p = Params::paper();
        p.name = "my set \"quoted\"".into();
        p.beta = 3.125e-4;
        let back = Params::from_toml_str(&params_toml(&p), "t").unwrap();
        assert_eq!(back, p);
        assert!(params_path(Path::new("c"), &Params::paper()).is_none());
        assert!(params_path(Path::new("c"), &p).is_some());
    }

    #[test]
    fn negative_values_are_attached_to_their_flag() {
        let mut c = Command::new("map");
        c.flag("--ic", "-0.3,0.5");
        c.flag("--f", "1:2:3");
        assert_eq!(c.finish(), "magpend map --ic=-0.3,0.5 --f 1:2:3");
    }
}
