//! `GET /files/VIEW/NAME`: a file of a view's directory, and nothing outside it.

use super::{no_parameters, Answer, Refusal};
use crate::explore::http::{Body, Reply};
use crate::explore::query;
use crate::explore::server::State;
use crate::explore::view::is_view_id;
use std::path::Path;

/// A file of a view's directory (`base` is the opened map directory). Exactly one plain file
/// name below the view; anything else is refused.
pub fn files(state: &State, rest: &str, query: &str) -> Answer {
    no_parameters(query)?;
    let refused = |why: &str| Refusal(403, format!("path '/files/{rest}' is refused: {why}"));
    let parts: Vec<&str> = rest.split('/').collect();
    let [view, name] = parts[..] else {
        return Err(refused(
            "expected /files/VIEW/NAME with one plain file name",
        ));
    };
    let decode =
        |s: &str| query::percent_decode(s, false).ok_or_else(|| refused("bad percent-encoding"));
    let (view, name) = (decode(view)?, decode(name)?);
    for part in [&view, &name] {
        if part.is_empty() || part.starts_with('.') || part.contains(['/', '\\', '\0']) {
            return Err(refused(
                "names may not be empty, start with '.' or hold '/', '\\' or NUL",
            ));
        }
    }
    let root = if view == "base" {
        state.base.dir().to_path_buf()
    } else if is_view_id(&view) {
        state.ctx.cache.join(&view)
    } else {
        return Err(Refusal(
            404,
            format!("no view '{view}': expected base or view-<16 hex digits>"),
        ));
    };
    if !root.is_dir() {
        return Err(Refusal(404, format!("no view '{view}' on this server")));
    }
    let path = root.join(&name);
    let inside = |p: &Path| -> Option<bool> {
        Some(
            p.canonicalize()
                .ok()?
                .starts_with(root.canonicalize().ok()?),
        )
    };
    match inside(&path) {
        None => Err(Refusal(404, format!("no file '{name}' in view {view}"))),
        Some(false) => Err(refused("it leads outside the view's directory")),
        Some(true) if !path.is_file() => Err(Refusal(
            404,
            format!("'{name}' in view {view} is not a file"),
        )),
        Some(true) => Ok(Reply {
            status: 200,
            content_type: content_type(&name),
            body: Body::File(path),
            allow: None,
        }),
    }
}

fn content_type(name: &str) -> &'static str {
    match name.rsplit_once('.').map(|(_, e)| e) {
        Some("png") => "image/png",
        Some("json") => "application/json",
        Some("csv") => "text/csv; charset=utf-8",
        Some("toml") | Some("txt") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}
