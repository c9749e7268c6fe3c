//! `magpend explore`: serve the browser view of the parameter plane (see [`crate::explore`]).

use super::common::{DynamicsArgs, EngineArgs, ParamArgs, PlanArgs, PlaneArgs};
use super::parse;
use super::signal;
use crate::explore::{self, Base, Config, Limits};
use crate::products::driver::ProductError;
use crate::products::map::MapSpec;
use anyhow::{bail, Result};
use clap::Args;
use std::io::Write;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// The flags a map directory decides (its physics and plan): `explore MAPDIR` cannot honour them.
const MAP_FLAGS: [&str; 15] = [
    "params",
    "model",
    "current",
    "duty",
    "dt_max",
    "min_steps",
    "min_periods",
    "max_periods",
    "max_time",
    "check_every",
    "transient",
    "samples",
    "tol_theta",
    "tol_omega",
    "lyapunov",
];

/// Arguments of `magpend explore` (`--f` and `--im` are the plane of the map computed without
/// MAPDIR: given with MAPDIR, they are refused).
#[derive(Args, Debug)]
#[command(mut_arg("f", |a| a.conflicts_with("mapdir")), mut_arg("im", |a| a.conflicts_with("mapdir")))]
pub struct ExploreCmd {
    /// A map directory written by `magpend map` or `merge` to open (read-only). Without it, the map
    /// given by --f, --im, --ic and the physics and plan flags is computed into the cache.
    /// The flags of the physics and the plan belong to the map and are refused with it.
    #[arg(value_name = "MAPDIR", conflicts_with_all = MAP_FLAGS)]
    mapdir: Option<PathBuf>,
    /// TCP port to listen on (0: any free port).
    #[arg(long, value_name = "PORT", default_value_t = 8765)]
    port: u16,
    /// Address to listen on; the default serves this machine only (use `ssh -L` from elsewhere).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Directory of computed views (one run directory per box and resolution; reopening is
    /// instant) [default: $XDG_CACHE_HOME/magpend/explore, else ~/.cache/magpend/explore].
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Most cells of a map request.
    #[arg(long, value_name = "CELLS", default_value_t = Limits::default().max_cells)]
    max_cells: u64,
    /// Most instance-steps a map or basins request may take (every cell running to its last period).
    #[arg(long, value_name = "STEPS", default_value_t = Limits::default().max_steps)]
    max_request_steps: u64,
    /// Most RK4 steps of a clicked cell's trajectory.
    #[arg(long, value_name = "STEPS", default_value_t = Limits::default().max_trajectory_steps)]
    max_trajectory_steps: u64,
    /// Most cells of a basins request.
    #[arg(long, value_name = "CELLS", default_value_t = Limits::default().max_basin_cells)]
    max_basin_cells: u64,
    /// The plane of the map computed without MAPDIR.
    #[command(flatten)]
    plane: PlaneArgs,
    /// Initial condition THETA0,OMEGA0 of every cell, rad and rad/s [default: 0.1,0].
    #[arg(long, value_name = "THETA0,OMEGA0", value_parser = parse::ic, allow_hyphen_values = true, conflicts_with = "mapdir")]
    ic: Option<[f64; 2]>,
    #[command(flatten)]
    params: ParamArgs,
    #[command(flatten)]
    dynamics: DynamicsArgs,
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    engine: EngineArgs,
}

impl ExploreCmd {
    /// Starts the server, prints its URL and serves until Ctrl-C.
    pub fn run(&self) -> Result<()> {
        let base = match &self.mapdir {
            Some(dir) => Base::Open(dir.clone()),
            None => {
                let spec = MapSpec {
                    params: self.params.load()?,
                    model: self.dynamics.model,
                    current: self.dynamics.current,
                    duty: self.dynamics.duty,
                    f: self.plane.f,
                    im: self.plane.im,
                    ic: self.ic.unwrap_or(crate::job::DEFAULT_IC),
                    ensemble: Default::default(),
                };
                spec.check().map_err(ProductError::from)?;
                self.dynamics.check()?;
                Base::Compute {
                    spec: Box::new(spec),
                    plan: self.plan.plan(&self.dynamics)?,
                }
            }
        };
        let running = explore::start(Config {
            bind: SocketAddr::new(self.bind, self.port),
            cache: self.cache.clone(),
            base,
            engine: self.engine.choice(),
            limits: Limits {
                max_cells: self.max_cells,
                max_steps: self.max_request_steps,
                max_trajectory_steps: self.max_trajectory_steps,
                max_basin_cells: self.max_basin_cells,
                ..Limits::default()
            },
        })?;
        let port = running.addr().port();
        println!(
            "magpend explore: {} on {}, cache {}",
            running.base(),
            running.engine(),
            running.cache().display()
        );
        println!("open {}", running.url());
        if !self.engine.quiet {
            println!(
                "from another machine: ssh -L {port}:127.0.0.1:{port} USER@THIS_HOST, then open http://localhost:{port}/ (Ctrl-C stops)"
            );
        }
        std::io::stdout().flush()?;
        let stop = signal::stop_flag();
        while !stop.load(Ordering::SeqCst) && !running.is_finished() {
            std::thread::sleep(Duration::from_millis(100));
        }
        let died = running.is_finished();
        running.shutdown();
        if died {
            bail!("the server stopped unexpectedly");
        }
        Ok(())
    }
}
