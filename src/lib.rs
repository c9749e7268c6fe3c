//! # magpend
//!
//! Nonlinear dynamics of the coil-driven magnetic pendulum of Nana, Polczyński, Woafo, Awrejcewicz
//! and Wasilewski (Mechanical Systems and Signal Processing, 2024): periodicity maps, basins,
//! sweeps, trajectories and the paper's analysis, on a CPU reference path and on GPUs.
//!
//! One path, whatever the product: a **spec** (what to compute: [`MapSpec`], [`TrajectorySpec`],
//! ...) becomes a [`Job`] of instances, run under a [`Plan`] by an [`Engine`] ([`CpuEngine`], f64
//! reference or f32; [`GpuEngine`], f32 WGSL through wgpu), which returns one [`Record`] per
//! instance; a **product** assembles the records and writes its outputs. Engines and drivers
//! report progress and events to an [`Observer`], which may also ask a run to stop.
//!
//! ## Module map
//! - [`record`]: the per-instance [`Record`], label values and tolerances (the bottom layer);
//! - [`model`]: parameter sets (Table 1, TOML), the torque laws (one type each, [`model::laws`]),
//!   friction, currents, the vector field, a driven stepper;
//! - [`integrate`]: fixed-step RK4 generic over `f32`/`f64` and SIMD lanes, the integer clock;
//! - [`classify`]: period detection, the sliding window that makes a record, Lyapunov
//!   renormalisation, attractor identity;
//! - [`job`]: grid specs → instances, the plan, tiles, shards, tile stores;
//! - [`engine`]: the [`Engine`] trait, the CPU engine, the GPU engine (`engine::gpu`), backend
//!   selection;
//! - [`trajectory`]: one trajectory recorded step by step, stroboscopic points re-integrated from
//!   a record (cycle recovery);
//! - [`products`]: what each command delivers, drivers included: [`products::map`] (resumable,
//!   sharded, merged), [`products::basins`], [`products::sweep`], [`products::multistability`],
//!   [`products::trajectory`], [`products::hb`], [`products::statics`], [`products::paper`];
//! - [`orbit`]: periodic orbits by Newton–shooting on the stroboscopic map, Floquet multipliers,
//!   pseudo-arclength continuation in I_m or f with fold / period-doubling / Neimark–Sacker
//!   detection, branch switching, the jumps of a sweep explained (`magpend orbit`, `continue`,
//!   `map --floquet`, `hb --exact`);
//! - [`analysis`]: equilibria and stability, potentials, torque shapes, harmonic balance, model
//!   conversion, spectra;
//! - [`verify`]: the GPU-vs-CPU cross-check;
//! - [`roofline`]: operations per RK4 step counted from the code, and the engines' peaks;
//! - [`observe`]: the observer, its events and the stop request;
//! - [`explore`]: the browser view of the parameter plane (`magpend explore`: server, page, jobs);
//! - [`choice`]: names and descriptions of the domain enums;
//! - [`render`]: palette, raw images, annotated figures; [`io`]: atomic files, `.npy`, CSV, JSON
//!   sidecars, run directories; [`text`]: numbers and long values as messages write them.
//!
//! (The command line, `magpend::cli`, is the binary's and not part of this API.)
//!
//! ## Step size
//! N steps per forcing period, `N = max(400, ⌈T / dt_max⌉)` rounded up to even, with
//! `dt_max = 2.5e-4 s` by default: see the README's convergence study.
//!
//! ## Examples
//!
//! A trajectory (Fig 6A: period 2, the response at f/2), a small map on the CPU engine kept in
//! memory and drawn tile by tile from the observer's events, and the same map on the GPU when an
//! adapter can be opened:
//!
//! ```
//! use magpend::analysis::spectrum::{amplitude_spectrum, dominant_peaks};
//! use magpend::observe::{Event, Observer};
//! use magpend::{
//!     AdapterChoice, CpuEngine, Current, CurrentKind, GpuEngine, MapSpec, MemoryStore, Params,
//!     Plan, Precision, Shard, StepsPerPeriod, TorqueModel, TrajectorySpec, Transient,
//! };
//! use std::sync::Mutex;
//!
//! // One trajectory on the CPU f64 reference path.
//! let spec = TrajectorySpec {
//!     model: TorqueModel::Charges,
//!     current: Current { kind: CurrentKind::Sine, amplitude: 0.2, duty: 0.5 },
//!     f: 3.2,
//!     ic: [0.1, 0.0],
//!     transient_periods: 300,
//!     periods: 20,
//!     n: StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400),
//! };
//! let tr = magpend::simulate(&Params::paper(), &spec);
//! let peaks = dominant_peaks(&amplitude_spectrum(&tr.theta, tr.dt), 0.05, 3);
//! assert!((peaks[0].freq - 1.6).abs() < 0.05, "{peaks:?}");
//!
//! // A 4 x 3 map of the paper plane with a short fixed transient.
//! let map = MapSpec::builder().f(1.0, 5.0, 4).im(0.5, 2.0, 3).build()?;
//! let plan = Plan { transient: Transient::Fixed { periods: 20 }, samples: 20, ..Plan::default() };
//!
//! /// Keeps every finished tile's cells and labels, as an interactive viewer would.
//! #[derive(Default)]
//! struct Tiles(Mutex<Vec<(usize, i8)>>);
//! impl Observer for Tiles {
//!     fn done(&self, _instances: u64, _steps: u64) {}
//!     fn event(&self, event: &Event<'_>) {
//!         if let Event::TileDone { cells, records, .. } = event {
//!             let mut seen = self.0.lock().unwrap();
//!             seen.extend(cells.iter().zip(records.iter()).map(|(&c, r)| (c, r.label)));
//!         }
//!     }
//! }
//!
//! let cpu = CpuEngine::new(Precision::F64, None)?;
//! let tiling = map.tiling(6); // tiles of about 6 cells: blocks of 3 rows x 2 columns
//! let store = MemoryStore::new(tiling);
//! let tiles = Tiles::default();
//! let report = magpend::products::map::run_tiles(&map, &plan, &cpu, &store, Shard::ALL, &tiles)?;
//! assert_eq!((report.tiles, report.resumed), (2, 0));
//! let mut labels = tiles.0.into_inner().unwrap();
//! labels.sort();
//! assert_eq!(labels.len(), map.cells());
//!
//! // The same map on the GPU (f32), if this machine has an adapter (lavapipe counts).
//! if let Ok(gpu) = GpuEngine::new(AdapterChoice::Any) {
//!     let store = MemoryStore::new(tiling);
//!     let quiet = magpend::Counter::default();
//!     let report = magpend::products::map::run_tiles(&map, &plan, &gpu, &store, Shard::ALL, &quiet)?;
//!     assert_eq!(report.tiles, 2);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod choice;
pub mod classify;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub mod engine;
pub mod experiment;
#[cfg(feature = "cli")]
pub mod explore;
pub mod integrate;
pub mod io;
pub mod job;
pub mod model;
pub mod observe;
pub mod orbit;
pub mod products;
pub mod record;
pub mod render;
pub mod roofline;
pub mod text;
pub mod trajectory;
pub mod verify;

pub use choice::Choice;
pub use engine::cpu::{CpuEngine, Precision};
pub use engine::gpu::{AdapterChoice, GpuEngine, GpuError};
pub use engine::select::{Backend, EngineChoice};
pub use engine::{run_job, Engine};
pub use integrate::StepsPerPeriod;
pub use job::{AxisSpec, Instance, Job, MemoryStore, Plan, Shard, TileStore, Tiling, Transient};
pub use model::{Current, CurrentKind, ParamError, Params, TorqueModel};
pub use observe::{Counter, Event, Observer};
pub use products::map::{MapError, MapSpec};
pub use record::{Record, Tolerance};
pub use trajectory::{simulate, Trajectory, TrajectorySpec};
