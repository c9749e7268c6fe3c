//! The parameter file's keys: each value of a set by its name, the set's values in any precision
//! (so that dual numbers carry derivatives in any key through the vector field: the fit's
//! sensitivities), and a set written back as a file the loader accepts.

use super::laws::TorqueModel;
use super::params::{ChargeGeometry, Params, MU0};
use crate::integrate::Real;
use std::collections::BTreeMap;
use std::fmt::Write;

/// A key of the parameter file (Table 1's symbols and the charges constants either way).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Key {
    /// Moment of inertia J.
    J,
    /// Viscous damping β.
    Beta,
    /// Joint stiffness C.
    C,
    /// Gravity term γ.
    Gamma,
    /// Coulomb friction Mc.
    Mc,
    /// Static friction Ms.
    Ms,
    /// Stribeck velocity parameter v_s.
    Vs,
    /// tanh sharpness χ.
    Chi,
    /// Fitted-torque amplitude a.
    A,
    /// Fitted-torque width b.
    B,
    /// Coil charge per ampere k.
    K,
    /// Magnet charge Q.
    Q,
    /// Coil offset r.
    R,
    /// Pendulum length ℓ.
    L,
    /// σ of eq. (3), given directly.
    Sigma,
    /// ε of eq. (3), given directly.
    Epsilon,
}

impl Key {
    /// Every key, in the order of the parameter file.
    pub const ALL: [Key; 16] = [
        Key::J,
        Key::Beta,
        Key::C,
        Key::Gamma,
        Key::Mc,
        Key::Ms,
        Key::Vs,
        Key::Chi,
        Key::A,
        Key::B,
        Key::K,
        Key::Q,
        Key::R,
        Key::L,
        Key::Sigma,
        Key::Epsilon,
    ];

    /// The key as the parameter file spells it.
    pub fn name(self) -> &'static str {
        match self {
            Key::J => "J",
            Key::Beta => "beta",
            Key::C => "C",
            Key::Gamma => "gamma",
            Key::Mc => "Mc",
            Key::Ms => "Ms",
            Key::Vs => "vs",
            Key::Chi => "chi",
            Key::A => "a",
            Key::B => "b",
            Key::K => "k",
            Key::Q => "Q",
            Key::R => "r",
            Key::L => "l",
            Key::Sigma => "sigma",
            Key::Epsilon => "epsilon",
        }
    }

    /// The key's unit (as in Table 1).
    pub fn unit(self) -> &'static str {
        match self {
            Key::J => "kg m^2",
            Key::Beta => "N m s/rad",
            Key::C => "N m/rad",
            Key::Gamma | Key::Mc | Key::Ms | Key::A => "N m",
            Key::Vs => "rad/s",
            Key::Chi => "s/rad",
            Key::B => "rad",
            Key::K | Key::R | Key::L => "m",
            Key::Q => "A m",
            Key::Sigma => "N m/A",
            Key::Epsilon => "1",
        }
    }

    /// The key named `name`, ignoring case (the file's keys differ in more than case).
    pub fn from_name(name: &str) -> Option<Key> {
        Key::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(name.trim()))
    }

    /// Whether the key is one of the physical charges constants k, Q, r, ℓ.
    pub fn is_physical_charge(self) -> bool {
        matches!(self, Key::K | Key::Q | Key::R | Key::L)
    }

    /// Whether the key is σ or ε given directly.
    pub fn is_direct_charge(self) -> bool {
        matches!(self, Key::Sigma | Key::Epsilon)
    }
}

/// σ of eq. (3) from k, Q, r, ℓ: `k μ0 Q / (8π √(2ℓ(ℓ + r)))`, N·m/A.
#[inline]
pub fn sigma_of<R: Real>(k: R, q: R, r: R, l: R) -> R {
    let two = R::from_f64(2.0);
    k * R::from_f64(MU0) * q
        / (R::from_f64(8.0 * std::f64::consts::PI) * (two * l * (l + r)).sqrt())
}

/// ε of eq. (3) from r, ℓ: `r² / (2ℓ(ℓ + r))`.
#[inline]
pub fn epsilon_of<R: Real>(r: R, l: R) -> R {
    r * r / (R::from_f64(2.0) * l * (l + r))
}

/// How a set gives the charges constants, in precision `R`.
#[derive(Clone, Copy, Debug)]
pub enum Geometry<R> {
    /// k, Q, r, ℓ (σ and ε derived by eq. 3).
    Physical {
        /// k, m.
        k: R,
        /// Q, A·m.
        q: R,
        /// r, m.
        r: R,
        /// ℓ, m.
        l: R,
    },
    /// σ and ε given.
    Direct {
        /// σ, N·m/A.
        sigma: R,
        /// ε.
        epsilon: R,
    },
}

/// A parameter set's values in precision `R`: what the vector field's constants are built from
/// ([`crate::model::Coeffs::from_values`]).
#[derive(Clone, Debug)]
pub struct Values<R> {
    /// J.
    pub j: R,
    /// β.
    pub beta: R,
    /// C.
    pub c: R,
    /// γ.
    pub gamma: R,
    /// Mc.
    pub mc: R,
    /// Ms.
    pub ms: R,
    /// v_s.
    pub vs: R,
    /// χ.
    pub chi: R,
    /// a.
    pub a: R,
    /// b.
    pub b: R,
    /// The charges constants.
    pub charges: Geometry<R>,
    /// The `[laws.NAME]` tables' constants.
    pub laws: BTreeMap<String, BTreeMap<String, R>>,
}

impl<R: Real> Values<R> {
    /// The values of `p` (constants in `R`).
    pub fn of(p: &Params) -> Self {
        let r = R::from_f64;
        Values {
            j: r(p.j),
            beta: r(p.beta),
            c: r(p.c),
            gamma: r(p.gamma),
            mc: r(p.mc),
            ms: r(p.ms),
            vs: r(p.vs),
            chi: r(p.chi),
            a: r(p.a),
            b: r(p.b),
            charges: match p.charges {
                ChargeGeometry::Physical { k, q, r: rr, l } => Geometry::Physical {
                    k: r(k),
                    q: r(q),
                    r: r(rr),
                    l: r(l),
                },
                ChargeGeometry::Direct { sigma, epsilon } => Geometry::Direct {
                    sigma: r(sigma),
                    epsilon: r(epsilon),
                },
            },
            laws: p
                .laws
                .iter()
                .map(|(law, t)| {
                    (
                        law.clone(),
                        t.iter().map(|(k, v)| (k.clone(), r(*v))).collect(),
                    )
                })
                .collect(),
        }
    }

    /// The value of `key`, if the set has it (k, Q, r, ℓ or σ, ε: only the way the set gives
    /// them).
    pub fn get_mut(&mut self, key: Key) -> Option<&mut R> {
        Some(match (key, &mut self.charges) {
            (Key::J, _) => &mut self.j,
            (Key::Beta, _) => &mut self.beta,
            (Key::C, _) => &mut self.c,
            (Key::Gamma, _) => &mut self.gamma,
            (Key::Mc, _) => &mut self.mc,
            (Key::Ms, _) => &mut self.ms,
            (Key::Vs, _) => &mut self.vs,
            (Key::Chi, _) => &mut self.chi,
            (Key::A, _) => &mut self.a,
            (Key::B, _) => &mut self.b,
            (Key::K, Geometry::Physical { k, .. }) => k,
            (Key::Q, Geometry::Physical { q, .. }) => q,
            (Key::R, Geometry::Physical { r, .. }) => r,
            (Key::L, Geometry::Physical { l, .. }) => l,
            (Key::Sigma, Geometry::Direct { sigma, .. }) => sigma,
            (Key::Epsilon, Geometry::Direct { epsilon, .. }) => epsilon,
            _ => return None,
        })
    }

    /// σ of eq. (3).
    pub fn sigma(&self) -> R {
        match self.charges {
            Geometry::Physical { k, q, r, l } => sigma_of(k, q, r, l),
            Geometry::Direct { sigma, .. } => sigma,
        }
    }

    /// ε of eq. (3).
    pub fn epsilon(&self) -> R {
        match self.charges {
            Geometry::Physical { r, l, .. } => epsilon_of(r, l),
            Geometry::Direct { epsilon, .. } => epsilon,
        }
    }

    /// Constant `key` of law `law`: the `[laws.NAME]` table's value, else the law's declared
    /// default (NaN for a key the law does not declare), as [`Params::law_constant`].
    pub fn law_constant(&self, law: TorqueModel, key: &str) -> R {
        self.laws
            .get(law.name())
            .and_then(|t| t.get(key))
            .copied()
            .unwrap_or_else(|| {
                R::from_f64(
                    law.constants_declared()
                        .iter()
                        .find(|c| c.key == key)
                        .map_or(f64::NAN, |c| c.default),
                )
            })
    }
}

impl Params {
    /// The value of `key`, if the set has it (k, Q, r, ℓ or σ, ε: only the way the set gives
    /// them).
    pub fn get(&self, key: Key) -> Option<f64> {
        let mut v = Values::<f64>::of(self);
        v.get_mut(key).copied()
    }

    /// Sets `key` to `value` (the set must have the key, see [`Params::get`]); not validated.
    pub fn set(&mut self, key: Key, value: f64) -> Option<()> {
        let slot = match (key, &mut self.charges) {
            (Key::J, _) => &mut self.j,
            (Key::Beta, _) => &mut self.beta,
            (Key::C, _) => &mut self.c,
            (Key::Gamma, _) => &mut self.gamma,
            (Key::Mc, _) => &mut self.mc,
            (Key::Ms, _) => &mut self.ms,
            (Key::Vs, _) => &mut self.vs,
            (Key::Chi, _) => &mut self.chi,
            (Key::A, _) => &mut self.a,
            (Key::B, _) => &mut self.b,
            (Key::K, ChargeGeometry::Physical { k, .. }) => k,
            (Key::Q, ChargeGeometry::Physical { q, .. }) => q,
            (Key::R, ChargeGeometry::Physical { r, .. }) => r,
            (Key::L, ChargeGeometry::Physical { l, .. }) => l,
            (Key::Sigma, ChargeGeometry::Direct { sigma, .. }) => sigma,
            (Key::Epsilon, ChargeGeometry::Direct { epsilon, .. }) => epsilon,
            _ => return None,
        };
        *slot = value;
        Some(())
    }

    /// The same set with σ and ε given directly (their values derived from k, Q, r, ℓ if the set
    /// gives those).
    pub fn with_direct_charges(&self) -> Params {
        Params {
            charges: ChargeGeometry::Direct {
                sigma: self.sigma(),
                epsilon: self.epsilon(),
            },
            ..self.clone()
        }
    }

    /// The set as a parameter file (flat keys, `[laws.NAME]` tables) that
    /// [`Params::from_toml_str`] reads back to the same set; `comment` lines head it.
    pub fn to_toml(&self, comment: &str) -> String {
        let mut out = String::new();
        for line in comment.lines() {
            let _ = writeln!(out, "# {line}");
        }
        let name = toml::Value::String(self.name.clone());
        let _ = writeln!(out, "name = {name}\n");
        let keys: Vec<Key> = Key::ALL
            .into_iter()
            .filter(|&k| self.get(k).is_some())
            .collect();
        for k in keys {
            let v = self.get(k).expect("filtered on presence");
            // `{:?}` prints the shortest text that reads back to the same f64.
            let _ = writeln!(out, "{:<8}= {:<24?}# {}", k.name(), v, k.unit());
        }
        for (law, table) in &self.laws {
            let _ = writeln!(out, "\n[laws.{law}]");
            for (key, v) in table {
                let _ = writeln!(out, "{key} = {v:?}");
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_written_as_a_file_reads_back_the_same() {
        let p = Params::paper();
        let back = Params::from_toml_str(&p.to_toml("test"), "t").unwrap();
        assert_eq!(back, p);
        let mut d = p.with_direct_charges();
        d.set(Key::Sigma, 1.7e-3).unwrap();
        let back = Params::from_toml_str(&d.to_toml(""), "t").unwrap();
        assert_eq!(back, d);
        assert_eq!(back.sigma(), 1.7e-3);
        assert!(d.get(Key::K).is_none() && p.get(Key::Sigma).is_none());
    }

    #[test]
    fn keys_are_found_ignoring_case_and_derived_values_match_params() {
        assert_eq!(Key::from_name("mc"), Some(Key::Mc));
        assert_eq!(Key::from_name("SIGMA"), Some(Key::Sigma));
        assert_eq!(Key::from_name("q"), Some(Key::Q));
        assert_eq!(Key::from_name("bogus"), None);
        let p = Params::paper();
        let v = Values::<f64>::of(&p);
        assert_eq!(v.sigma(), p.sigma());
        assert_eq!(v.epsilon(), p.epsilon());
    }
}
