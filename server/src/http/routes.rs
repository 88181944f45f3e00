//! The route table: the one list of (method, path, handler) that both the router and the
//! `api.yaml` agreement test read.

use super::{artifacts, health, materials, simulations, AppState};
use axum::handler::Handler;
use axum::http::Method;
use axum::routing::{on, MethodFilter, MethodRouter};

/// The HTTP methods the API uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verb {
    Get,
    Post,
    Delete,
}

impl Verb {
    /// The HTTP method.
    pub fn method(self) -> Method {
        match self {
            Self::Get => Method::GET,
            Self::Post => Method::POST,
            Self::Delete => Method::DELETE,
        }
    }

    fn filter(self) -> MethodFilter {
        match self {
            Self::Get => MethodFilter::GET,
            Self::Post => MethodFilter::POST,
            Self::Delete => MethodFilter::DELETE,
        }
    }
}

/// One route. Paths use axum's `{name}` captures, which is also OpenAPI's syntax.
pub struct Route {
    pub verb: Verb,
    pub path: &'static str,
    pub handler: MethodRouter<AppState>,
}

fn route<H, T>(verb: Verb, path: &'static str, handler: H) -> Route
where
    H: Handler<T, AppState>,
    T: 'static,
{
    Route { verb, path, handler: on(verb.filter(), handler) }
}

/// Every route the API serves.
pub fn route_table() -> Vec<Route> {
    vec![
        route(Verb::Get, "/healthz", health::healthz),
        route(Verb::Post, "/v1/materials", materials::submit),
        route(Verb::Get, "/v1/materials", materials::list),
        route(Verb::Get, "/v1/materials/{id}", materials::show),
        route(Verb::Delete, "/v1/materials/{id}", materials::delete),
        route(Verb::Get, "/v1/materials/{id}/spec", materials::spec),
        route(Verb::Get, "/v1/materials/{id}/boundaries/{space}", artifacts::boundary),
        route(Verb::Get, "/v1/materials/{id}/limits", artifacts::limits),
        route(Verb::Get, "/v1/materials/{id}/limits.svg", artifacts::limits_svg),
        route(Verb::Post, "/v1/simulations", simulations::submit),
        route(Verb::Get, "/v1/simulations", simulations::list),
        route(Verb::Get, "/v1/simulations/{id}", simulations::show),
        route(Verb::Get, "/v1/simulations/{id}/files/{name}", simulations::file),
    ]
}
