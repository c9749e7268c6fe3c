//! Parameter sets: Table 1 of the paper built in, any other set from TOML, and validation.

use super::laws::TorqueModel;
use crate::choice::Choice;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// Vacuum permeability μ0, H/m (the paper's value, 4π·10⁻⁷).
pub const MU0: f64 = 4.0e-7 * std::f64::consts::PI;

/// The paper's Table 1 as shipped in `assets/params/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../../assets/params/paper.toml");

/// A problem with a parameter set or a setting, phrased so the user can fix it.
#[derive(Debug, Error)]
pub enum ParamError {
    /// The file could not be read.
    #[error("cannot read parameter file {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML is malformed or has unknown/mistyped keys.
    #[error("malformed parameter file {path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (names the key or line).
        message: String,
    },
    /// A value is out of its physical range.
    #[error("parameter {name} = {value} is invalid: expected {expected}")]
    Invalid {
        /// The parameter's name as in the TOML file.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// A `[laws.NAME]` table names no torque law.
    #[error("parameter table [laws.{name}] names no torque law: expected one of {expected}")]
    UnknownLaw {
        /// The name given.
        name: String,
        /// The laws there are.
        expected: String,
    },
    /// A `[laws.NAME]` table gives a constant its law does not have.
    #[error(
        "parameter laws.{law}.{key} is not a constant of law {law}: expected one of {expected}"
    )]
    UnknownLawConstant {
        /// The law.
        law: String,
        /// The key given.
        key: String,
        /// The keys it has.
        expected: String,
    },
    /// Neither (k, Q, r, l) nor (sigma, epsilon) given completely.
    #[error("parameter file {path}: give either all of k, Q, r, l or both sigma and epsilon for model `charges` (missing: {missing})")]
    Incomplete {
        /// The file.
        path: String,
        /// The missing keys.
        missing: String,
    },
    /// Both ways of giving the charges constants at once: neither is taken over the other.
    #[error("parameter file {path} gives both {physical} and {direct}: expected either all of k, Q, r, l or both sigma and epsilon, not both sets (remove one)")]
    BothChargeSets {
        /// The file.
        path: String,
        /// The physical constants given (some of k, Q, r, l).
        physical: String,
        /// The direct constants given (sigma and/or epsilon).
        direct: String,
    },
    /// A quantity derived from the set (σ, ε, (C + γ)/J) is not finite.
    #[error("parameter set gives {derived} = {value}: expected a finite value (check {keys})")]
    DerivedNotFinite {
        /// The derived quantity.
        derived: &'static str,
        /// Its value.
        value: f64,
        /// The keys it is computed from.
        keys: &'static str,
    },
}

/// How the magnetic-charges torque constants are given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ChargeGeometry {
    /// Physical constants: σ and ε derived by eq. (3).
    Physical {
        /// Proportionality constant of the coil's charge to its current, m.
        k: f64,
        /// Magnet's magnetic charge, A·m.
        #[serde(rename = "Q")]
        q: f64,
        /// Clearance pivot-to-coil minus length, m (OB = r in Fig 1).
        r: f64,
        /// Pendulum length, m.
        l: f64,
    },
    /// σ (N·m/A) and ε (dimensionless) given directly.
    Direct {
        /// σ of eq. (3), N·m/A.
        sigma: f64,
        /// ε of eq. (3).
        epsilon: f64,
    },
}

/// A full parameter set (units as in Table 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// A label for the set (the file's `name`, else its path).
    pub name: String,
    /// Moment of inertia J, kg·m².
    #[serde(rename = "J")]
    pub j: f64,
    /// Viscous damping β, N·m·s/rad.
    pub beta: f64,
    /// Joint stiffness C, N·m/rad.
    #[serde(rename = "C")]
    pub c: f64,
    /// Gravity term γ = m g ℓ1, N·m.
    pub gamma: f64,
    /// Coulomb friction Mc, N·m.
    #[serde(rename = "Mc")]
    pub mc: f64,
    /// Static friction Ms, N·m.
    #[serde(rename = "Ms")]
    pub ms: f64,
    /// Stribeck velocity parameter v_s (enters as exp(−ω²/v_s)), rad/s as in Table 1.
    pub vs: f64,
    /// tanh sharpness χ, s/rad.
    pub chi: f64,
    /// Fitted-torque amplitude a, N·m (eq. 6).
    pub a: f64,
    /// Fitted-torque width b, rad (eq. 6).
    pub b: f64,
    /// Magnetic-charges geometry (eq. 3).
    pub charges: ChargeGeometry,
    /// Constants of torque laws beyond Table 1, from the file's `[laws.NAME]` tables (none for
    /// the paper's two laws; see [`Params::law_constant`]).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub laws: BTreeMap<String, BTreeMap<String, f64>>,
}

/// The TOML layout: flat keys, the charges constants given either way.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamFile {
    #[serde(rename = "J")]
    j: f64,
    beta: f64,
    #[serde(rename = "C")]
    c: f64,
    gamma: f64,
    #[serde(rename = "Mc")]
    mc: f64,
    #[serde(rename = "Ms")]
    ms: f64,
    vs: f64,
    chi: f64,
    a: f64,
    b: f64,
    k: Option<f64>,
    #[serde(rename = "Q")]
    q: Option<f64>,
    r: Option<f64>,
    l: Option<f64>,
    sigma: Option<f64>,
    epsilon: Option<f64>,
    name: Option<String>,
    #[serde(default)]
    laws: BTreeMap<String, BTreeMap<String, f64>>,
}

impl Params {
    /// The paper's Table 1.
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_TOML, "built-in paper.toml").expect("built-in Table 1 is valid")
    }

    /// Loads and validates a TOML parameter file.
    pub fn from_file(path: &Path) -> Result<Self, ParamError> {
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates TOML text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamError> {
        let file: ParamFile = toml::from_str(text).map_err(|e| ParamError::Parse {
            path: origin.to_string(),
            message: e.message().trim().replace('\n', "; ")
                + &e.span()
                    // A missing key has the whole document as its span: no line to show.
                    .filter(|_| !e.message().starts_with("missing field"))
                    .map(|s| {
                        // The line of the span, or the last non-blank one before it: a string
                        // left open at the end of a line is reported at the start of the next.
                        let before = &text.as_bytes()[..s.start.min(text.len())];
                        let before = before.strip_suffix(b"\n").unwrap_or(before);
                        let at = before.iter().filter(|&&b| b == b'\n').count();
                        let lines: Vec<&str> = text.lines().collect();
                        let line = (0..=at.min(lines.len().saturating_sub(1)))
                            .rev()
                            .find(|&i| !lines[i].trim().is_empty())
                            .unwrap_or(at);
                        let content = lines.get(line).map_or("", |l| l.trim());
                        format!(" (line {}: `{content}`)", line + 1)
                    })
                    .unwrap_or_default(),
        })?;
        let given = |keys: &[(&str, Option<f64>)]| {
            keys.iter()
                .filter(|(_, v)| v.is_some())
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let physical = given(&[("k", file.k), ("Q", file.q), ("r", file.r), ("l", file.l)]);
        let direct = given(&[("sigma", file.sigma), ("epsilon", file.epsilon)]);
        if !physical.is_empty() && !direct.is_empty() {
            return Err(ParamError::BothChargeSets {
                path: origin.to_string(),
                physical,
                direct,
            });
        }
        let charges = match (file.k, file.q, file.r, file.l, file.sigma, file.epsilon) {
            (_, _, _, _, Some(sigma), Some(epsilon)) => ChargeGeometry::Direct { sigma, epsilon },
            (Some(k), Some(q), Some(r), Some(l), None, None) => {
                ChargeGeometry::Physical { k, q, r, l }
            }
            _ => {
                let missing: Vec<&str> =
                    [("k", file.k), ("Q", file.q), ("r", file.r), ("l", file.l)]
                        .iter()
                        .filter(|(_, v)| v.is_none())
                        .map(|(n, _)| *n)
                        .collect();
                let missing = if file.sigma.is_some() || file.epsilon.is_some() {
                    if file.sigma.is_none() {
                        "sigma"
                    } else {
                        "epsilon"
                    }
                    .to_string()
                } else {
                    missing.join(", ")
                };
                return Err(ParamError::Incomplete {
                    path: origin.to_string(),
                    missing,
                });
            }
        };
        let p = Params {
            name: file.name.unwrap_or_else(|| origin.to_string()),
            j: file.j,
            beta: file.beta,
            c: file.c,
            gamma: file.gamma,
            mc: file.mc,
            ms: file.ms,
            vs: file.vs,
            chi: file.chi,
            a: file.a,
            b: file.b,
            charges,
            laws: file.laws,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every value is finite and physical.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = "a finite value > 0";
        let non_negative = "a finite value >= 0";
        let finite = "a finite value";
        let mut checks: Vec<(&'static str, f64, bool, &'static str)> = vec![
            ("J", self.j, self.j > 0.0, positive),
            ("beta", self.beta, self.beta >= 0.0, non_negative),
            ("C", self.c, self.c >= 0.0, non_negative),
            ("gamma", self.gamma, true, finite),
            ("Mc", self.mc, self.mc >= 0.0, non_negative),
            ("Ms", self.ms, self.ms >= 0.0, non_negative),
            ("vs", self.vs, self.vs > 0.0, positive),
            ("chi", self.chi, self.chi >= 0.0, non_negative),
            ("a", self.a, true, finite),
            ("b", self.b, self.b > 0.0, positive),
        ];
        match self.charges {
            ChargeGeometry::Physical { k, q, r, l } => {
                checks.push(("k", k, true, finite));
                checks.push(("Q", q, true, finite));
                checks.push(("r", r, r > 0.0, positive));
                checks.push(("l", l, l > 0.0, positive));
            }
            ChargeGeometry::Direct { sigma, epsilon } => {
                checks.push(("sigma", sigma, true, finite));
                checks.push(("epsilon", epsilon, epsilon > 0.0, positive));
            }
        }
        for (name, value, ok, expected) in checks {
            if !value.is_finite() || !ok {
                return Err(ParamError::Invalid {
                    name,
                    value,
                    expected,
                });
            }
        }
        let derived = [
            ("sigma", self.sigma(), "k, Q, r, l or sigma"),
            ("epsilon", self.epsilon(), "r, l or epsilon"),
            (
                "(C + gamma) / J",
                (self.c + self.gamma) / self.j,
                "C, gamma, J",
            ),
        ];
        for (derived, value, keys) in derived {
            if !value.is_finite() {
                return Err(ParamError::DerivedNotFinite {
                    derived,
                    value,
                    keys,
                });
            }
        }
        for (name, table) in &self.laws {
            let law = TorqueModel::from_name(name).ok_or_else(|| ParamError::UnknownLaw {
                name: name.clone(),
                expected: TorqueModel::ALL.map(TorqueModel::name).join(", "),
            })?;
            let declared = law.constants_declared();
            for (key, &value) in table {
                if !declared.iter().any(|c| c.key == key) {
                    return Err(ParamError::UnknownLawConstant {
                        law: name.clone(),
                        key: key.clone(),
                        expected: declared
                            .iter()
                            .map(|c| c.key)
                            .collect::<Vec<_>>()
                            .join(", "),
                    });
                }
                if !value.is_finite() {
                    return Err(ParamError::Invalid {
                        name: "laws",
                        value,
                        expected: finite,
                    });
                }
            }
        }
        Ok(())
    }

    /// Constant `key` of torque law `law`: the parameter file's `[laws.NAME]` value, else the
    /// default the law declares (NaN for a key the law does not declare).
    pub fn law_constant(&self, law: TorqueModel, key: &str) -> f64 {
        self.laws
            .get(law.name())
            .and_then(|t| t.get(key))
            .copied()
            .or_else(|| {
                law.constants_declared()
                    .iter()
                    .find(|c| c.key == key)
                    .map(|c| c.default)
            })
            .unwrap_or(f64::NAN)
    }

    /// σ of eq. (3), N·m/A.
    pub fn sigma(&self) -> f64 {
        match self.charges {
            ChargeGeometry::Physical { k, q, r, l } => super::keys::sigma_of(k, q, r, l),
            ChargeGeometry::Direct { sigma, .. } => sigma,
        }
    }

    /// ε of eq. (3).
    pub fn epsilon(&self) -> f64 {
        match self.charges {
            ChargeGeometry::Physical { r, l, .. } => super::keys::epsilon_of(r, l),
            ChargeGeometry::Direct { epsilon, .. } => epsilon,
        }
    }

    /// Linear natural frequency √((C + γ)/J) / 2π, Hz (no current, no friction).
    pub fn natural_frequency(&self) -> f64 {
        ((self.c + self.gamma) / self.j).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_derived_values() {
        let p = Params::paper();
        assert!((p.sigma() - 1.6135e-3).abs() < 5e-8, "sigma {}", p.sigma());
        assert!(
            (p.epsilon() - 3.2051e-3).abs() < 5e-8,
            "eps {}",
            p.epsilon()
        );
        assert!((p.natural_frequency() - 1.68).abs() < 5e-3);
    }

    #[test]
    fn direct_sigma_epsilon_accepted() {
        let text = PAPER_TOML
            .lines()
            .filter(|l| {
                !l.starts_with("k ")
                    && !l.starts_with("Q ")
                    && !l.starts_with("r ")
                    && !l.starts_with("l ")
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\nsigma = 1.0e-3\nepsilon = 2.0e-3\n";
        let p = Params::from_toml_str(&text, "t").unwrap();
        assert_eq!(p.sigma(), 1.0e-3);
        assert_eq!(p.epsilon(), 2.0e-3);
    }

    #[test]
    fn law_tables_name_registered_laws_and_their_constants() {
        let text = format!("{PAPER_TOML}\n[laws.charges]\nbogus = 1.0\n");
        let e = Params::from_toml_str(&text, "t").unwrap_err().to_string();
        assert!(e.contains("laws.charges.bogus"), "{e}");
        let text = format!("{PAPER_TOML}\n[laws.nonesuch]\nm = 1.0\n");
        let e = Params::from_toml_str(&text, "t").unwrap_err().to_string();
        assert!(e.contains("[laws.nonesuch] names no torque law"), "{e}");
        assert!(Params::paper()
            .law_constant(TorqueModel::Charges, "x")
            .is_nan());
    }

    #[test]
    fn both_charge_sets_are_refused_and_derived_overflow_is_named() {
        let text = format!("{PAPER_TOML}\nsigma = 1e-3\nepsilon = 2e-3\n");
        let e = Params::from_toml_str(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("gives both k, Q, r, l and sigma, epsilon"),
            "{e}"
        );
        let text = PAPER_TOML.replace("k = 1425.0", "k = 1e308");
        let text = text.replace("Q = 40.0", "Q = 1e308");
        let e = Params::from_toml_str(&text, "t").unwrap_err().to_string();
        assert!(e.contains("sigma = inf") && e.contains("check k, Q"), "{e}");
    }

    #[test]
    fn a_missing_key_is_named_without_a_line() {
        let text = PAPER_TOML.replace("beta = ", "# beta = ");
        let e = Params::from_toml_str(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("missing field `beta`") && !e.contains("line"),
            "{e}"
        );
    }

    #[test]
    fn bad_values_are_named() {
        let text = PAPER_TOML.replace("J = 6.787e-4", "J = -1.0");
        let e = Params::from_toml_str(&text, "t").unwrap_err().to_string();
        assert!(e.contains("J = -1"), "{e}");
        let e = Params::from_toml_str("J = 1.0\nbogus = 2", "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("malformed"), "{e}");
        // A string left open is named on its own line, not the next.
        let e = Params::from_toml_str("J = 1.0\nname = \"\\\nbeta = 2.0", "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("(line 2: `name = \"\\`)"), "{e}");
    }
}
