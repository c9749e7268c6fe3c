//! The server: checks the map it starts on against the limits, binds, builds the engine, opens or
//! plans the base view, creates the cache, then answers requests (see [`super::http`]: a thread
//! per connection, timeouts, download slots, panics answered 500) while one job thread computes
//! the map in view.

use super::command::{self, EngineFlags};
use super::compute;
use super::http;
use super::jobs::Jobs;
use super::limits::Limits;
use super::routes;
use super::view::{View, ViewContext};
use crate::engine::select::EngineChoice;
use crate::engine::Engine;
use crate::job::Plan;
use crate::products::map::MapSpec;
use anyhow::{anyhow, bail, Context, Result};
use std::net::{SocketAddr, TcpListener};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

/// The map the server starts on.
#[derive(Clone, Debug)]
pub enum Base {
    /// A map directory written by `magpend map` (or `merge`, or this server), read-only.
    Open(PathBuf),
    /// A map to compute into the cache.
    Compute {
        /// Physics, axes, initial condition.
        spec: Box<MapSpec>,
        /// The plan (zooms inherit it).
        plan: Plan,
    },
}

/// How to run a server.
#[derive(Clone, Debug)]
pub struct Config {
    /// Address to listen on (port 0: any free port).
    pub bind: SocketAddr,
    /// Cache of computed views (run directories), created if missing; `None`: the per-user
    /// [`default_cache`].
    pub cache: Option<PathBuf>,
    /// The base map.
    pub base: Base,
    /// The engine zooms and basins are computed on.
    pub engine: EngineChoice,
    /// Per-request limits.
    pub limits: Limits,
}

/// What the request handlers share.
pub struct State<'a> {
    /// Engine, cache and command context of views.
    pub ctx: ViewContext<'a>,
    /// The base view.
    pub base: Arc<View>,
    /// The background job slot.
    pub jobs: Jobs,
    /// Limits.
    pub limits: Limits,
    /// Trajectories and basins are computed one at a time.
    pub compute: Mutex<()>,
    /// Whether the server listens on a loopback address (then only loopback Host names are served).
    pub loopback: bool,
}

/// A running server.
pub struct Running {
    addr: SocketAddr,
    engine: String,
    base: String,
    cache: PathBuf,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Running {
    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL (`127.0.0.1` when listening on all addresses).
    pub fn url(&self) -> String {
        let mut a = self.addr;
        if a.ip().is_unspecified() {
            a.set_ip(std::net::Ipv4Addr::LOCALHOST.into());
        }
        format!("http://{a}/")
    }

    /// The engine's description.
    pub fn engine(&self) -> &str {
        &self.engine
    }

    /// What the base view is: the map directory, or the size of the map computed.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The cache directory (absolute).
    pub fn cache(&self) -> &Path {
        &self.cache
    }

    /// Whether the server has stopped by itself (it only does on a fatal error).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Stops serving, cancels the job (after its tile in flight) and waits for the threads.
    pub fn shutdown(mut self) {
        self.stop_and_join();
    }

    fn stop_and_join(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.stop_and_join();
    }
}

/// The cache of computed views when none is given: `$XDG_CACHE_HOME/magpend/explore`, else
/// `$HOME/.cache/magpend/explore`. It is the user's, not the working directory's or the map
/// folder's (which stays read-only); views are named by a hash of their settings, so servers
/// started anywhere share it and reopen each other's views.
pub fn default_cache() -> Result<PathBuf> {
    let absolute = |var: &str| {
        std::env::var_os(var)
            .map(PathBuf::from)
            .filter(|p| p.is_absolute())
    };
    if let Some(xdg) = absolute("XDG_CACHE_HOME") {
        return Ok(xdg.join("magpend").join("explore"));
    }
    match absolute("HOME") {
        Some(home) => Ok(home.join(".cache").join("magpend").join("explore")),
        None => bail!(
            "no cache directory for computed views: neither XDG_CACHE_HOME nor HOME is an absolute path; give --cache DIR"
        ),
    }
}

/// Starts a server: checks the map it is to compute against `config.limits` (a map over them is
/// refused here, before anything is created), listens on `config.bind`, builds the engine, opens
/// or plans the base view, creates the cache and queues the base view's job; returns once it
/// answers requests.
pub fn start(config: Config) -> Result<Running> {
    if let Base::Compute { spec, plan } = &config.base {
        config
            .limits
            .check_map(spec, plan)
            .map_err(|e| anyhow!("{e}"))?;
    }
    let cache = match &config.cache {
        Some(c) => c.clone(),
        None => default_cache()?,
    };
    let listener = TcpListener::bind(config.bind)
        .map_err(|e| anyhow!("cannot listen on {}: {e}", config.bind))?;
    let addr = listener
        .local_addr()
        .with_context(|| format!("cannot listen on {}", config.bind))?;
    let stop = Arc::new(AtomicBool::new(false));
    let (ready, started) = mpsc::channel::<Result<(String, String, PathBuf)>>();
    let thread = {
        let stop = stop.clone();
        std::thread::Builder::new()
            .name("magpend-explore".into())
            .spawn(move || serve(config, cache, listener, &stop, ready))
            .context("cannot start the server thread")?
    };
    match started.recv() {
        Ok(Ok((engine, base, cache))) => Ok(Running {
            addr,
            engine,
            base,
            cache,
            stop,
            thread: Some(thread),
        }),
        Ok(Err(e)) => {
            let _ = thread.join();
            Err(e)
        }
        Err(_) => {
            let _ = thread.join();
            Err(anyhow!("the server thread ended before it started serving"))
        }
    }
}

/// Creates the cache directory `cache`; answers its absolute path.
fn create_cache(cache: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(cache).with_context(|| {
        format!(
            "cannot create the cache directory {} (give another with --cache DIR)",
            cache.display()
        )
    })?;
    cache
        .canonicalize()
        .with_context(|| format!("cannot open the cache directory {}", cache.display()))
}

/// The base view and the context of all views (the map directory is read before the cache is
/// created, so a directory that is not a map leaves nothing behind).
fn prepare<'a>(
    config: &Config,
    cache: &Path,
    engine: &'a dyn Engine,
) -> Result<(ViewContext<'a>, View)> {
    let opened = match &config.base {
        Base::Open(dir) => Some(compute::load_map(dir)?),
        Base::Compute { .. } => None,
    };
    let params = match (&opened, &config.base) {
        (Some(m), _) => m.spec.params.clone(),
        (None, Base::Compute { spec, .. }) => spec.params.clone(),
        (None, Base::Open(_)) => unreachable!("an opened base is loaded above"),
    };
    let cache = create_cache(cache)?;
    let params_file = command::params_path(&cache, &params);
    if let Some(p) = &params_file {
        crate::io::atomic::write_atomic(p, command::params_toml(&params).as_bytes())?;
    }
    let ctx = ViewContext {
        engine,
        flags: EngineFlags::from_identity(&engine.identity(), config.engine.adapter.clone()),
        cache,
        params_file,
    };
    let base = match (&config.base, opened) {
        (Base::Open(dir), Some(map)) => ctx.loaded(dir, map),
        (Base::Compute { spec, plan }, _) => ctx.computed((**spec).clone(), *plan),
        (Base::Open(_), None) => unreachable!("an opened base is loaded above"),
    };
    Ok((ctx, base))
}

fn serve(
    config: Config,
    cache: PathBuf,
    listener: TcpListener,
    stop: &AtomicBool,
    ready: mpsc::Sender<Result<(String, String, PathBuf)>>,
) {
    let engine = match compute::build_engine(&config.engine) {
        Ok(e) => e,
        Err(e) => {
            let _ = ready.send(Err(e));
            return;
        }
    };
    let (ctx, base) = match prepare(&config, &cache, engine.as_ref()) {
        Ok(v) => v,
        Err(e) => {
            let _ = ready.send(Err(e));
            return;
        }
    };
    let described = match &config.base {
        Base::Open(dir) => dir.display().to_string(),
        Base::Compute { spec, .. } => format!("a {}x{} map", spec.f.n, spec.im.n),
    };
    let state = State {
        loopback: listener.local_addr().is_ok_and(|a| a.ip().is_loopback()),
        ctx,
        base: Arc::new(base),
        jobs: Jobs::default(),
        limits: config.limits,
        compute: Mutex::new(()),
    };
    state.jobs.submit(state.base.clone());
    let _ = ready.send(Ok((engine.describe(), described, state.ctx.cache.clone())));
    let settings = http::Settings {
        timeout: config.limits.io_timeout,
        min_rate: config.limits.min_download_rate,
        max_downloads: config.limits.max_downloads,
    };
    std::thread::scope(|s| {
        s.spawn(|| state.jobs.work(state.ctx.engine));
        http::serve(&listener, settings, stop, &|req: &http::Request| {
            routes::handle(&state, req)
        });
        state.jobs.close();
    });
}
