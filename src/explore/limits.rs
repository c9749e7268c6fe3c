//! What one request may cost: the server's [`Limits`] and the checks of a map, a trajectory and a
//! basin picture against them, made before anything is allocated or integrated (by the endpoints,
//! and by [`super::start`] for the map it starts on). A refusal is one line naming the value, the
//! limit and the flag of `magpend explore` that raises it.

use super::compute::{self, BasinsRequest};
use crate::job::Plan;
use crate::products::map::MapSpec;
use std::time::Duration;

/// Per-request limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Most cells of a map view.
    pub max_cells: u64,
    /// Most instance-steps a map or basin request may take (every cell running to its last
    /// period).
    pub max_steps: u64,
    /// Most RK4 steps of a trajectory (transient and recorded).
    pub max_trajectory_steps: u64,
    /// Most recorded steps of a trajectory (its memory).
    pub max_trajectory_samples: u64,
    /// Most cells of a basin grid.
    pub max_basin_cells: u64,
    /// Time a client has to send its request, and to take an answer on top of the time the
    /// answer's size takes at `min_download_rate`; a client slower than that is disconnected.
    pub io_timeout: Duration,
    /// Slowest rate a client may take an answer at, bytes/s (a 20 MB file at the default 256 KiB/s
    /// may take 80 s on top of `io_timeout`).
    pub min_download_rate: u64,
    /// Most large answers (files, long tile lists) sent at once; more get 503 until one ends.
    pub max_downloads: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_cells: 512 * 512,
            max_steps: 1_000_000_000_000,
            max_trajectory_steps: 100_000_000,
            max_trajectory_samples: 4_000_000,
            max_basin_cells: 128 * 128,
            io_timeout: Duration::from_secs(10),
            min_download_rate: 256 * 1024,
            max_downloads: 8,
        }
    }
}

impl Limits {
    /// Refuses a map that is not one ([`MapSpec::check`]) or over the cells or instance-steps
    /// allowed.
    pub fn check_map(&self, spec: &MapSpec, plan: &Plan) -> Result<(), String> {
        spec.check().map_err(|e| e.to_string())?;
        let (f, im) = (spec.f, spec.im);
        let cells = (f.n as u64).saturating_mul(im.n as u64);
        if cells > self.max_cells {
            return Err(format!(
                "a {}x{} map is {cells} cells: this server allows at most {} per request (magpend explore --max-cells)",
                f.n, im.n, self.max_cells
            ));
        }
        let steps = compute::map_steps_bound(spec, plan);
        if steps > self.max_steps {
            return Err(format!(
                "a {}x{} map may take up to {steps:.2e} instance-steps under this plan: this server allows at most {:.2e} per request (--max-request-steps); lower the resolution",
                f.n, im.n, self.max_steps as f64
            ));
        }
        Ok(())
    }

    /// Refuses a trajectory of `n` steps per period over `transient` + `periods` periods when
    /// it integrates or records more steps than allowed.
    pub fn check_trajectory(&self, n: u64, transient: u64, periods: u64) -> Result<(), String> {
        let steps = n.saturating_mul(transient.saturating_add(periods));
        if steps > self.max_trajectory_steps {
            return Err(format!(
                "this trajectory is {steps} steps ({n} per period): this server allows at most {} per request (--max-trajectory-steps); lower transient or periods",
                self.max_trajectory_steps
            ));
        }
        let recorded = n.saturating_mul(periods);
        if recorded > self.max_trajectory_samples {
            return Err(format!(
                "recording {periods} periods is {recorded} samples ({n} per period): this server allows at most {}; lower periods",
                self.max_trajectory_samples
            ));
        }
        Ok(())
    }

    /// Refuses a basin picture over the cells or instance-steps allowed.
    pub fn check_basins(&self, plan: &Plan, req: &BasinsRequest) -> Result<(), String> {
        let (theta, omega) = (req.theta, req.omega);
        let cells = (theta.n as u64).saturating_mul(omega.n as u64);
        if cells > self.max_basin_cells {
            return Err(format!(
                "a {}x{} basin grid is {cells} cells: this server allows at most {} per request (--max-basin-cells)",
                theta.n, omega.n, self.max_basin_cells
            ));
        }
        let steps = compute::basins_steps_bound(plan, req);
        if steps > self.max_steps {
            return Err(format!(
                "these basins may take up to {steps:.2e} instance-steps under this plan: this server allows at most {:.2e} per request (--max-request-steps)",
                self.max_steps as f64
            ));
        }
        Ok(())
    }
}
