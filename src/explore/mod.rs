//! `magpend explore`: a local HTTP server with a browser view of the (f, I_m) plane. The page (plain
//! HTML, JavaScript and canvas, embedded in the binary) shows a map in the paper's palette with
//! switchable layers; a click on a cell computes its trajectory (θ(t), phase portrait with Poincaré
//! points, spectrum) and, on request, its basins; a dragged box is computed as a new map in the
//! background, tile by tile into a run directory of the cache, and streamed into the view.
//!
//! Modules: [`server`] (start, state, the cache), [`http`] (connections, limits on requests,
//! timeouts), [`routes`] (the endpoints), [`limits`] (what a request may cost), [`jobs`] (the one
//! background job), [`view`] (views and their run directories), [`command`] (the CLI commands that
//! reproduce a view), [`query`] (request parameters), [`compute`] (every call into the compute
//! layers).

pub mod command;
pub mod compute;
pub mod http;
pub mod jobs;
pub mod limits;
pub mod query;
pub mod routes;
pub mod server;
pub mod view;

pub use limits::Limits;
pub use server::{default_cache, start, Base, Config, Running};
