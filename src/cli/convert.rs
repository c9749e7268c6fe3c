//! `magpend convert`: between the constants of the two torque models (eq. 8 and the text after
//! Table 1), and from (σ, ε) to the geometry (r, Q) of eq. (3).

use super::common::ParamArgs;
use super::parse;
use crate::analysis::conversion::{self, Charges, Fitted, Geometry};
use crate::text::num;
use anyhow::{bail, Result};
use clap::Args;

/// Arguments of `magpend convert`.
#[derive(Args, Debug)]
pub struct ConvertCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// Fitted-torque amplitude a, N·m (with --b): convert (a, b) to (σ, ε).
    #[arg(long, value_name = "NM", value_parser = parse::finite, allow_negative_numbers = true)]
    a: Option<f64>,
    /// Fitted-torque width b, rad (with --a).
    #[arg(long, value_name = "RAD", value_parser = parse::positive, allow_negative_numbers = true)]
    b: Option<f64>,
    /// σ of eq. (3), N·m/A (with --epsilon): convert (σ, ε) to (a, b).
    #[arg(long, value_name = "NM_PER_A", value_parser = parse::finite, allow_negative_numbers = true)]
    sigma: Option<f64>,
    /// ε of eq. (3), dimensionless (with --sigma).
    #[arg(long, value_name = "EPS", value_parser = parse::positive, allow_negative_numbers = true)]
    epsilon: Option<f64>,
    /// Pendulum length ℓ, m, for (r, Q); default: the parameter set's (Table 1: 1.2 m).
    #[arg(long, value_name = "M", value_parser = parse::positive, allow_negative_numbers = true)]
    l: Option<f64>,
    /// Coil charge per ampere k, m, for (r, Q); default: the parameter set's (Table 1: 1425 m).
    #[arg(long, value_name = "M", value_parser = parse::positive, allow_negative_numbers = true)]
    k: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

impl ConvertCmd {
    /// Converts and prints. Without --a/--b or --sigma/--epsilon, converts the parameter set's
    /// (a, b) and (σ, ε) both ways.
    pub fn run(&self) -> Result<()> {
        let p = self.params.load()?;
        let (l, k) = match (self.l, self.k, &p.charges) {
            (Some(l), Some(k), _) => (l, k),
            (l, k, crate::model::params::ChargeGeometry::Physical { k: pk, l: pl, .. }) => {
                (l.unwrap_or(*pl), k.unwrap_or(*pk))
            }
            _ => bail!("the parameter set gives sigma and epsilon directly: pass --l METRES and --k METRES for (r, Q)"),
        };
        if self
            .b
            .is_some_and(|b| (b / 2.0).sqrt() >= std::f64::consts::FRAC_PI_2)
        {
            bail!(
                "--b {} puts the peak θ2 = √(b/2) beyond π/2: expected b < π²/2",
                self.b.unwrap_or(0.0)
            );
        }
        let fitted_in = match (self.a, self.b) {
            (Some(a), Some(b)) => Some(Fitted { a, b }),
            (None, None) => None,
            _ => bail!("--a and --b go together: give both a (N·m) and b (rad)"),
        };
        let charges_in = match (self.sigma, self.epsilon) {
            (Some(sigma), Some(epsilon)) => Some(Charges { sigma, epsilon }),
            (None, None) => None,
            _ => bail!("--sigma and --epsilon go together: give both sigma (N·m/A) and epsilon"),
        };
        let (fitted_in, charges_in) = match (fitted_in, charges_in) {
            (None, None) => (
                Some(Fitted { a: p.a, b: p.b }),
                Some(Charges {
                    sigma: p.sigma(),
                    epsilon: p.epsilon(),
                }),
            ),
            other => other,
        };
        let mut out = serde_json::Map::new();
        if let Some(f) = fitted_in {
            let ch = conversion::charges_from_fitted(f);
            let g = conversion::geometry(ch, l, k);
            let from = format!("a = {} N·m, b = {} rad", num(f.a), num(f.b));
            finite(&from, &[("sigma", ch.sigma), ("epsilon", ch.epsilon)], g)?;
            if !self.json {
                println!(
                    "from a = {:.6e} N·m, b = {:.6e} rad (θ2 = θ1, Γ2m = Γ1m, eq. 8):",
                    f.a, f.b
                );
                println!("  sigma   = {:.6e} N·m/A", ch.sigma);
                println!("  epsilon = {:.6e}", ch.epsilon);
                println!(
                    "  r = {:.6e} m, Q = {:.6e} A·m (eq. 3 with l = {l} m, k = {k} m)",
                    g.r, g.q
                );
            }
            out.insert(
                "from_fitted".into(),
                serde_json::json!({"input": f, "charges": ch, "geometry": g}),
            );
        }
        if let Some(ch) = charges_in {
            let f = conversion::fitted_from_charges(ch);
            let g = conversion::geometry(ch, l, k);
            let from = format!(
                "sigma = {} N·m/A, epsilon = {}",
                num(ch.sigma),
                num(ch.epsilon)
            );
            finite(&from, &[("a", f.a), ("b", f.b)], g)?;
            if !self.json {
                println!(
                    "from sigma = {:.6e} N·m/A, epsilon = {:.6e} (eq. 8 inverted):",
                    ch.sigma, ch.epsilon
                );
                println!("  a = {:.6e} N·m", f.a);
                println!("  b = {:.6e} rad", f.b);
                println!(
                    "  r = {:.6e} m, Q = {:.6e} A·m (eq. 3 with l = {l} m, k = {k} m)",
                    g.r, g.q
                );
            }
            out.insert(
                "from_charges".into(),
                serde_json::json!({"input": ch, "fitted": f, "geometry": g}),
            );
        }
        if self.json {
            out.insert("l_m".into(), l.into());
            out.insert("k_m".into(), k.into());
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Ok(())
    }
}

/// Refuses a conversion whose result overflows (or underflows into 0/0): the inputs are out of
/// any physical range.
fn finite(from: &str, results: &[(&str, f64)], g: Geometry) -> Result<()> {
    let all = results.iter().copied().chain([("r", g.r), ("Q", g.q)]);
    for (name, value) in all {
        if !value.is_finite() {
            bail!(
                "converting {from} gives {name} = {}: expected inputs whose conversion is finite",
                num(value)
            );
        }
    }
    Ok(())
}
