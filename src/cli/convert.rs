//! `magpend convert`: between the constants of the two torque models (eq. 8 and the text after
//! Table 1), and from (σ, ε) to the geometry (r, Q) of eq. (3).

use super::common::ParamArgs;
use super::parse;
use crate::products::convert::{self, ConvertSpec};
use anyhow::Result;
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
        let spec = ConvertSpec {
            params: self.params.load()?,
            a: self.a,
            b: self.b,
            sigma: self.sigma,
            epsilon: self.epsilon,
            l: self.l,
            k: self.k,
        };
        let rep = convert::run(&spec)?;
        let (l, k) = (rep.l, rep.k);
        let mut out = serde_json::Map::new();
        if let Some(c) = rep.from_fitted {
            let (f, ch, g) = (c.input, c.charges, c.geometry);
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
            out.insert("from_fitted".into(), serde_json::to_value(c)?);
        }
        if let Some(c) = rep.from_charges {
            let (ch, f, g) = (c.input, c.fitted, c.geometry);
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
            out.insert("from_charges".into(), serde_json::to_value(c)?);
        }
        if self.json {
            out.insert("l_m".into(), l.into());
            out.insert("k_m".into(), k.into());
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Ok(())
    }
}
