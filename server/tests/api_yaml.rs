//! `api.yaml` and the router's route table describe the same (method, path) pairs.

use std::collections::BTreeSet;

const METHODS: [&str; 7] = ["get", "post", "put", "patch", "delete", "head", "options"];

/// (METHOD, path) pairs under `paths:`: paths are the keys indented by two spaces, operations
/// the method keys indented by four beneath them.
fn documented_routes(yaml: &str) -> BTreeSet<(String, String)> {
    let mut routes = BTreeSet::new();
    let mut in_paths = false;
    let mut path: Option<String> = None;
    for line in yaml.lines() {
        if !line.starts_with(' ') && !line.trim().is_empty() {
            in_paths = line.trim_end() == "paths:";
            continue;
        }
        if !in_paths {
            continue;
        }
        let indent = line.len() - line.trim_start().len();
        let key = line.trim().split(':').next().unwrap_or("").trim_matches('"');
        match indent {
            2 if line.trim_end().ends_with(':') => path = Some(key.to_owned()),
            4 if METHODS.contains(&key) => {
                let path = path.clone().expect("an operation outside a path");
                routes.insert((key.to_ascii_uppercase(), path));
            }
            _ => {}
        }
    }
    routes
}

#[test]
fn api_yaml_matches_the_route_table() {
    let yaml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../api.yaml")).unwrap();
    assert!(yaml.starts_with("openapi: 3.1."));
    let documented = documented_routes(&yaml);
    let served: BTreeSet<(String, String)> = server::api::routes::route_table()
        .iter()
        .map(|route| (route.verb.method().to_string(), route.path.to_owned()))
        .collect();
    assert_eq!(documented, served, "api.yaml and the router disagree");
}

#[test]
fn the_scanner_reads_paths_and_methods() {
    let yaml = "paths:\n  /a/{id}:\n    parameters: []\n    get:\n      x: 1\n    delete:\n  /b:\n    post:\ncomponents:\n  /c:\n    get:\n";
    let routes: Vec<_> = documented_routes(yaml).into_iter().collect();
    let expect = |m: &str, p: &str| (m.to_owned(), p.to_owned());
    assert_eq!(routes, [expect("DELETE", "/a/{id}"), expect("GET", "/a/{id}"), expect("POST", "/b")]);
}
