//! The endpoints: each request is answered from the server's state with a [`Reply`]; bad
//! parameters get HTTP 400 with a one-line reason, refused paths and hosts 403, requests too large
//! for the server's limits 400 naming the limit.
//!
//! Submodules: [`guard`] (which hosts and origins are served), [`views`] (the map in view and its
//! job: info, map, job, tiles, cancel), [`cell`] (a clicked cell: trajectory, basins), [`files`]
//! (a view's files).

pub mod cell;
pub mod files;
pub mod guard;
pub mod views;

use super::http::{Method, Reply, Request};
use super::query::Query;
use super::server::State;

const INDEX_HTML: &str = include_str!("../../../assets/explore/index.html");
const EXPLORE_JS: &str = include_str!("../../../assets/explore/explore.js");
const EXPLORE_CSS: &str = include_str!("../../../assets/explore/explore.css");

pub use cell::{BASINS_OMEGA, BASINS_THETA, TRAJECTORY_PERIODS, TRAJECTORY_POINTS};

/// A refusal on its way to becoming a [`Reply`].
pub struct Refusal(pub u16, pub String);

impl From<String> for Refusal {
    fn from(reason: String) -> Self {
        Refusal(400, reason)
    }
}

/// An endpoint's answer.
pub type Answer = Result<Reply, Refusal>;

/// Answers one request.
pub fn handle(state: &State, req: &Request) -> Reply {
    if let Err(Refusal(s, why)) = guard::check_host(state, req) {
        return Reply::refuse(s, why);
    }
    let (path, query) = req.url.split_once('?').unwrap_or((&req.url, ""));
    let (post, route) = match path {
        "/" | "/index.html" => (false, Route::Asset(INDEX_HTML, "text/html; charset=utf-8")),
        "/explore.js" => (
            false,
            Route::Asset(EXPLORE_JS, "text/javascript; charset=utf-8"),
        ),
        "/explore.css" => (false, Route::Asset(EXPLORE_CSS, "text/css; charset=utf-8")),
        "/api/info" => (false, Route::Info),
        "/api/map" => (true, Route::Map),
        "/api/job" => (false, Route::Job),
        "/api/tiles" => (false, Route::Tiles),
        "/api/cancel" => (true, Route::Cancel),
        "/api/trajectory" => (false, Route::Trajectory),
        "/api/basins" => (false, Route::Basins),
        p if p.starts_with("/files/") => (false, Route::Files(&p["/files/".len()..])),
        _ => return Reply::refuse(404, format!("no page or endpoint '{path}'")),
    };
    let (wanted, allow) = if post {
        (Method::Post, "POST")
    } else {
        (Method::Get, "GET")
    };
    if req.method != wanted {
        let mut r = Reply::refuse(405, format!("{path} answers {allow} only"));
        r.allow = Some(allow);
        return r;
    }
    if post {
        if let Err(Refusal(s, why)) = guard::check_origin(req) {
            return Reply::refuse(s, why);
        }
    }
    let answer = match route {
        Route::Asset(text, content_type) => asset(text, content_type, query),
        Route::Info => views::info(state, query),
        Route::Map => views::map(state, query),
        Route::Job => views::job(state, query),
        Route::Tiles => views::tiles(state, query),
        Route::Cancel => views::cancel(state, query),
        Route::Trajectory => cell::trajectory(state, query),
        Route::Basins => cell::basins(state, query),
        Route::Files(rest) => files::files(state, rest, query),
    };
    answer.unwrap_or_else(|Refusal(s, why)| Reply::refuse(s, why))
}

/// What a path names.
enum Route<'a> {
    Asset(&'static str, &'static str),
    Info,
    Map,
    Job,
    Tiles,
    Cancel,
    Trajectory,
    Basins,
    Files(&'a str),
}

/// Refuses any parameter.
fn no_parameters(query: &str) -> Result<(), Refusal> {
    Query::parse(query, &[])?;
    Ok(())
}

fn asset(text: &str, content_type: &'static str, query: &str) -> Answer {
    no_parameters(query)?;
    Ok(Reply::bytes(200, content_type, text))
}
