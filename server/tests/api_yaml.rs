//! `api.yaml` agrees with the server: it documents the router's (method, path) pairs, every
//! operation lists its error statuses with the shared error schema, and every error status
//! the handlers are driven to answer below is documented for its route.

mod support;

use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use support::fake::{FakePipeline, TestDb};
use support::{post_json, send, serve, Reply};
use worker::{PoolConfig, WorkerPool};

const METHODS: [&str; 7] = ["get", "post", "put", "patch", "delete", "head", "options"];

/// One documented operation: its response statuses and, for each, what the line refers to
/// (`#/components/responses/X` for a shared response, empty for an inline one).
type Operations = BTreeMap<(String, String), BTreeMap<u16, String>>;

/// The operations under `paths:`: paths are the keys indented by two spaces, operations the
/// method keys indented by four beneath them, response statuses the quoted keys indented by
/// eight beneath an operation's `responses:`.
fn documented_operations(yaml: &str) -> Operations {
    let mut operations = Operations::new();
    let mut in_paths = false;
    let mut path: Option<String> = None;
    let mut operation: Option<(String, String)> = None;
    let mut in_responses = false;
    for line in yaml.lines() {
        if !line.starts_with(' ') && !line.trim().is_empty() {
            in_paths = line.trim_end() == "paths:";
            continue;
        }
        if !in_paths || line.trim().is_empty() {
            continue;
        }
        let indent = line.len() - line.trim_start().len();
        let (key, value) = line.trim().split_once(':').unwrap_or((line.trim(), ""));
        let key = key.trim_matches('"');
        match indent {
            2 if line.trim_end().ends_with(':') => (path, operation) = (Some(key.to_owned()), None),
            4 => {
                operation = METHODS.contains(&key).then(|| {
                    let op = (key.to_ascii_uppercase(), path.clone().expect("an operation outside a path"));
                    operations.entry(op.clone()).or_default();
                    op
                });
                in_responses = false;
            }
            6 => in_responses = key == "responses",
            8 if in_responses => {
                if let (Some(op), Ok(status)) = (&operation, key.parse::<u16>()) {
                    let target = value.split('"').nth(1).unwrap_or("").to_owned();
                    operations.get_mut(op).unwrap().insert(status, target);
                }
            }
            _ => {}
        }
    }
    operations
}

/// The names of the shared responses whose content is the `Error` schema.
fn error_responses(yaml: &str) -> BTreeSet<String> {
    let section = yaml.split("\n  responses:\n").nth(1).expect("components.responses");
    let mut names = BTreeSet::new();
    let mut current: Option<String> = None;
    for line in section.lines().take_while(|l| l.is_empty() || l.starts_with("  ")) {
        let indent = line.len() - line.trim_start().len();
        if indent == 4 {
            current = Some(line.trim().trim_end_matches(':').to_owned());
        } else if line.contains("#/components/schemas/Error") {
            names.extend(current.clone());
        }
    }
    names
}

fn api_yaml() -> String {
    let yaml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../api.yaml")).unwrap();
    assert!(yaml.starts_with("openapi: 3.1."));
    yaml
}

#[test]
fn api_yaml_matches_the_route_table() {
    let documented: BTreeSet<(String, String)> = documented_operations(&api_yaml()).into_keys().collect();
    let served: BTreeSet<(String, String)> = server::http::routes::route_table()
        .iter()
        .map(|route| (route.verb.method().to_string(), route.path.to_owned()))
        .collect();
    assert_eq!(documented, served, "api.yaml and the router disagree");
}

#[test]
fn every_operation_documents_its_server_errors_with_the_error_schema() {
    let yaml = api_yaml();
    let shared = error_responses(&yaml);
    for (operation, responses) in documented_operations(&yaml) {
        // Every handler reads the database: busy (503) or broken (500).
        assert!(responses.contains_key(&500) && responses.contains_key(&503), "{operation:?}: {responses:?}");
        for (status, target) in responses.iter().filter(|(status, _)| **status >= 400) {
            let name = target.strip_prefix("#/components/responses/").unwrap_or("");
            assert!(shared.contains(name), "{operation:?} {status}: {target:?} is not a shared error response");
        }
    }
}

#[test]
fn the_scanner_reads_paths_methods_and_statuses() {
    let yaml = "paths:\n  /a/{id}:\n    parameters: []\n    get:\n      responses:\n        \"200\":\n          \
                description: x\n        \"404\": { $ref: \"#/components/responses/NotFound\" }\n    delete:\n  \
                /b:\n    post:\ncomponents:\n  responses:\n    NotFound:\n      content: { application/json: \
                { schema: { $ref: \"#/components/schemas/Error\" } } }\n    Plain:\n      description: y\n";
    let operations = documented_operations(yaml);
    let keys: Vec<_> = operations.keys().cloned().collect();
    let expect = |m: &str, p: &str| (m.to_owned(), p.to_owned());
    assert_eq!(keys, [expect("DELETE", "/a/{id}"), expect("GET", "/a/{id}"), expect("POST", "/b")]);
    let get = &operations[&expect("GET", "/a/{id}")];
    assert_eq!(get.keys().copied().collect::<Vec<_>>(), [200, 404]);
    assert_eq!(get[&404], "#/components/responses/NotFound");
    assert_eq!(error_responses(yaml).into_iter().collect::<Vec<_>>(), ["NotFound"]);
}

const TOKEN: &str = "secret";

/// A request sent with the bearer token and, when there is a body, as JSON.
async fn authorized(addr: SocketAddr, method: &str, path: &str, body: Option<&[u8]>) -> Reply {
    let auth = format!("Bearer {TOKEN}");
    let headers = [("Authorization", auth.as_str()), ("Content-Type", "application/json")];
    send(addr, method, path, &headers, body).await
}

/// Drives every route into the errors its handler can answer for a client's request (503
/// and 500 need a failing database, checked above by rule) and checks that api.yaml lists
/// each status answered for that route.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_error_a_route_answers_is_documented_for_it() {
    let db = TestDb::sqlite("api-yaml-errors");
    let pipeline = Arc::new(FakePipeline::default());
    let server = serve(&db.url(), 0, pipeline.clone(), Some(TOKEN)).await;
    let addr = server.addr;
    let submit = |name: &str| json!({ "spec": { "size": 1.0, "name": name }, "sampling": { "jobs": 1, "stages": 1 } });
    let queued = authorized(addr, "POST", "/v1/materials", Some(submit("queued").to_string().as_bytes())).await;
    let queued = queued.json()["id"].as_str().unwrap().to_owned();
    let done = authorized(addr, "POST", "/v1/materials", Some(submit("done").to_string().as_bytes())).await;
    let done = done.json()["id"].as_str().unwrap().to_owned();
    let config = PoolConfig { poll_interval: Duration::from_millis(5), ..PoolConfig::new(1) };
    let pool = WorkerPool::start(server.queue.only_material(&done), pipeline, config);
    let start = std::time::Instant::now();
    while server.queue.status(&done).await.unwrap() != Some(worker::queue::MaterialState::Done) {
        assert!(start.elapsed() < Duration::from_secs(20), "the material never finished");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    pool.shutdown().await;
    let scenario = |material: &str| -> Value {
        json!({
            "sheet": {"disk": {"radius": 0.01, "rings": 3}},
            "material": {"stored": {"id": material}},
            "clamps": ["boundary"],
            "solve": {"static": {"max_iterations": 400}}
        })
    };
    let simulation = post_json(addr, "/v1/simulations", &scenario(&done), Some(TOKEN)).await;
    assert_eq!(simulation.status, 202, "{}", simulation.text());
    let simulation = simulation.json()["id"].as_str().unwrap().to_owned();

    let too_large = vec![b' '; server::http::BODY_LIMIT_BYTES + 1];
    let materials = "/v1/materials";
    let material = "/v1/materials/{id}";
    let boundary = "/v1/materials/{id}/boundaries/{space}";
    let simulations = "/v1/simulations";
    let files = "/v1/simulations/{id}/files/{name}";
    let mut answered: Vec<(&str, &str, Reply)> = Vec::new();
    for (path, body) in [(materials, submit("x")), (simulations, scenario(&done))] {
        let body = body.to_string();
        answered.push(("POST", path, send(addr, "POST", path, &[], Some(body.as_bytes())).await));
        answered.push(("POST", path, authorized(addr, "POST", path, Some(b"{")).await));
        answered.push(("POST", path, authorized(addr, "POST", path, Some(&too_large)).await));
        let auth = format!("Bearer {TOKEN}");
        let plain = [("Authorization", auth.as_str()), ("Content-Type", "text/plain")];
        answered.push(("POST", path, send(addr, "POST", path, &plain, Some(body.as_bytes())).await));
    }
    let bad_spec = json!({ "spec": { "size": -1.0 } }).to_string();
    answered.push(("POST", materials, authorized(addr, "POST", materials, Some(bad_spec.as_bytes())).await));
    let unknown_material = scenario("feedface").to_string();
    answered.push((
        "POST",
        simulations,
        authorized(addr, "POST", simulations, Some(unknown_material.as_bytes())).await,
    ));
    let not_done = scenario(&queued).to_string();
    answered.push(("POST", simulations, authorized(addr, "POST", simulations, Some(not_done.as_bytes())).await));
    answered.push(("GET", materials, authorized(addr, "GET", "/v1/materials?limit=0", None).await));
    answered.push(("GET", material, authorized(addr, "GET", "/v1/materials/feedface", None).await));
    let spec = "/v1/materials/{id}/spec";
    answered.push(("GET", spec, authorized(addr, "GET", "/v1/materials/feedface/spec", None).await));
    answered.push(("GET", simulations, authorized(addr, "GET", "/v1/simulations?limit=0", None).await));
    answered.push(("DELETE", material, send(addr, "DELETE", &format!("/v1/materials/{queued}"), &[], None).await));
    answered.push(("DELETE", material, authorized(addr, "DELETE", "/v1/materials/feedface", None).await));
    for url in [
        "/v1/materials/feedface/boundaries/bend".to_owned(),
        format!("/v1/materials/{done}/boundaries/twist"),
        format!("/v1/materials/{queued}/boundaries/bend"),
    ] {
        answered.push(("GET", boundary, authorized(addr, "GET", &url, None).await));
    }
    let png = [("Accept", "image/png")];
    let url = format!("/v1/materials/{done}/boundaries/bend");
    answered.push(("GET", boundary, send(addr, "GET", &url, &png, None).await));
    for (route, suffix) in [("/v1/materials/{id}/limits", "limits"), ("/v1/materials/{id}/limits.svg", "limits.svg")] {
        for id in ["feedface", queued.as_str()] {
            answered.push(("GET", route, authorized(addr, "GET", &format!("/v1/materials/{id}/{suffix}"), None).await));
        }
    }
    answered.push(("GET", "/v1/simulations/{id}", authorized(addr, "GET", "/v1/simulations/feedface", None).await));
    for url in
        ["/v1/simulations/feedface/files/final.obj".to_owned(), format!("/v1/simulations/{simulation}/files/final.obj")]
    {
        answered.push(("GET", files, authorized(addr, "GET", &url, None).await));
    }
    // Last, since it removes the done material the requests above use.
    let removed = authorized(addr, "DELETE", &format!("/v1/materials/{done}"), None).await;
    server.stop().await.unwrap();
    assert_eq!(removed.status, 204, "{}", removed.text());
    assert!(documented_operations(&api_yaml())[&("DELETE".to_owned(), material.to_owned())].contains_key(&204));

    let documented = documented_operations(&api_yaml());
    let mut seen = BTreeSet::new();
    for (method, route, reply) in &answered {
        assert!(reply.status >= 400, "{method} {route} answered {}: {}", reply.status, reply.text());
        reply.error();
        let statuses = &documented[&(method.to_string(), route.to_string())];
        assert!(
            statuses.contains_key(&reply.status),
            "{method} {route} answers {} but api.yaml lists {statuses:?}",
            reply.status
        );
        seen.insert(reply.status);
    }
    // The drive reached every client error status the API uses.
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), [400, 401, 404, 406, 409, 413, 415, 422]);
}
