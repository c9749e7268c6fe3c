//! `magpend params`: print the parameter set in use with its derived values.

use super::common::ParamArgs;
use anyhow::Result;
use clap::Args;

/// Arguments of `magpend params`.
#[derive(Args, Debug)]
pub struct ParamsCmd {
    #[command(flatten)]
    params: ParamArgs,
    /// Print as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

impl ParamsCmd {
    /// Prints the set.
    pub fn run(&self) -> Result<()> {
        let p = self.params.load()?;
        if self.json {
            println!(
                "{}",
                serde_json::to_string_pretty(&crate::io::sidecar::provenance(&p))?
            );
            return Ok(());
        }
        println!("parameter set: {}", p.name);
        let rows = [
            ("J", p.j, "kg m^2", "moment of inertia"),
            ("beta", p.beta, "N m s/rad", "viscous damping"),
            ("C", p.c, "N m/rad", "joint stiffness"),
            ("gamma", p.gamma, "N m", "m g l1"),
            ("Mc", p.mc, "N m", "Coulomb friction"),
            ("Ms", p.ms, "N m", "static friction"),
            ("vs", p.vs, "rad/s", "Stribeck velocity"),
            ("chi", p.chi, "s/rad", "tanh sharpness"),
            ("a", p.a, "N m", "fitted torque amplitude (eq. 6)"),
            ("b", p.b, "rad", "fitted torque width (eq. 6)"),
        ];
        for (name, value, unit, what) in rows {
            println!("  {name:<8} {value:>12.5e} {unit:<10} {what}");
        }
        match p.charges {
            crate::model::params::ChargeGeometry::Physical { k, q, r, l } => {
                println!("  {:<8} {k:>12.5e} {:<10} coil charge per ampere", "k", "m");
                println!("  {:<8} {q:>12.5e} {:<10} magnet charge", "Q", "A m");
                println!("  {:<8} {r:>12.5e} {:<10} coil offset", "r", "m");
                println!("  {:<8} {l:>12.5e} {:<10} pendulum length", "l", "m");
            }
            crate::model::params::ChargeGeometry::Direct { .. } => {
                println!("  (sigma and epsilon given directly)");
            }
        }
        println!("derived:");
        println!(
            "  {:<8} {:>12.5e} {:<10} eq. (3)",
            "sigma",
            p.sigma(),
            "N m/A"
        );
        println!(
            "  {:<8} {:>12.5e} {:<10} eq. (3)",
            "epsilon",
            p.epsilon(),
            ""
        );
        println!(
            "  {:<8} {:>12.5} {:<10} sqrt((C+gamma)/J)/2pi, linear natural frequency",
            "f0",
            p.natural_frequency(),
            "Hz"
        );
        Ok(())
    }
}
