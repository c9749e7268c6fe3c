//! What the system *has* rather than what one initial condition does: periodic orbits of the
//! stroboscopic map P by Newton–shooting, their Floquet multipliers, and their continuation in one
//! parameter (folds, period doublings, Neimark–Sacker points, branch switching at period doublings)
//! and in two. Numerics only: the products built on them (`orbit`, `continue`, `curves`: their
//! drivers, readers and writers) are in the products layer (`src/products/`).
//!
//! - [`strobe`]: the map P at one parameter point (the same RK4, step rule and current stages as
//!   every other product);
//! - [`monodromy`]: ∂P^p/∂x and ∂P^p/∂(I_m, f) from the variational equations on the same RK4
//!   (the exact derivative of the discrete map);
//! - [`shooting`]: Newton on P^p(x) − x, the least-period check, guesses from a transient;
//! - [`floquet`]: multipliers, stability, Lyapunov exponents, bifurcation test functions;
//! - [`continuation`]: the generic pseudo-arclength driver (a residual G(u) = 0 with u one longer
//!   than G: a branch in one parameter, or a curve in two with an extended residual), with its
//!   [`settings`];
//! - [`locate`]: event location by bisection of a test function's sign change;
//! - [`branch`]: periodic-orbit branches in I_m or f and their bifurcation points;
//! - [`switching`]: onto the period-2p branch at a period doubling, and cascades;
//! - [`jumps`]: which bifurcation (or basin escape) explains each jump of a brute-force sweep;
//! - [`curve`]: curves of folds, period doublings and Neimark–Sacker points in the (f, I_m)
//!   plane (two-parameter continuation), seeded from a one-parameter run or a map's boundaries;
//! - [`cells`]: Floquet multipliers of a map's periodic cells; [`exact`]: exact amplitude curves
//!   for the harmonic-balance figures.

pub mod branch;
pub mod cells;
pub mod continuation;
pub mod curve;
pub mod error;
pub mod exact;
pub mod floquet;
pub mod jumps;
pub mod locate;
pub mod monodromy;
pub mod settings;
pub mod shooting;
pub mod strobe;
pub mod switching;

pub use branch::{continue_orbit, Bifurcation, BifurcationKind, Branch, BranchPoint, Direction};
pub use error::OrbitError;
pub use floquet::{Floquet, Multiplier, MultiplierKind};
pub use monodromy::{flow, Flow};
pub use settings::ContinuationSettings;
pub use shooting::{shoot, shoot_least, NewtonSettings, Orbit};
pub use strobe::{Parameter, Strobe};
